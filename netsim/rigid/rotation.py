"""Rotation direction from accelerations, (4.3)-(4.5), and the alternative a . omega = 0.

The pair method
---------------
With ``a_b = 0`` and ``dOmega/dt = 0`` every acceleration ``a = (Omega . rho) Omega -
|Omega|^2 rho`` (4.3) is perpendicular to ``omega = Omega / |Omega|``, so two
accelerations of one point, ``a1 = (v2 - v1) / dt`` and ``a2 = (v3 - v2) / dt`` from
three frames, give ``omega = a1 x a2 / |a1 x a2|`` (:func:`pair_axes`).

ERRATUM: the paper's (4.4) divides by ``|a1| |a2|``.  That is a unit vector only if
``a1`` is perpendicular to ``a2``, and they are nearly parallel: its length is
``sin(angle(a1, a2))``.  We normalise by ``|a1 x a2|`` and return
``|a1 x a2| / (|a1| |a2|)`` separately as the pair's *conditioning weight*.

Finite differences stay exactly perpendicular
---------------------------------------------
For a rigid motion whose axis direction is fixed (``dOmega`` zero or parallel to
``Omega``) the velocity component along ``omega`` is the same at every point of the
body: ``omega . v(x, t) = omega . v_b(t)``.  With ``a_b . omega = 0`` it is also constant
in time.  Hence *any* difference of two body velocities at times ``t`` and ``t + dt`` is
exactly perpendicular to ``omega``, whatever ``dt`` and whichever body points they are
sampled at, so the pair method is exact on noise-free data in both samplings:

* exact trajectories (the default of :func:`netsim.stimuli.rigid.rigid_tracks`):
  ``a2 = R(|Omega| dt) a1``, so ``|a2| = |a1|`` and the angle between them is exactly
  ``|Omega| dt``: the weight is ``sin(|Omega| dt)``;
* the paper's Euler step ``v2 = v(x + v1 dt, t + dt)``: ``a1`` is the true instantaneous
  acceleration ``Omega x (Omega x rho)`` and ``a2 = a1 + dt Omega x a1``, so the angle is
  ``arctan(|Omega| dt)`` and ``|a2| = |a1| sqrt(1 + (|Omega| dt)^2)`` (the Euler point
  spirals off the body, but its sample of the velocity field is still rigid).

In both cases ``a1 x a2`` points along ``+omega`` (for ``|Omega| dt < pi``), so the
unfolded pair already carries the sign; the paper treats ``omega`` and ``-omega`` as one
axis and leaves the sign to the magnitude stage, which is what :func:`fold_hemisphere`
does.  Perpendicularity fails when ``a_b`` has a component along ``omega`` or the axis
turns.  The weight is small (``sin(|Omega| dt)``, e.g. 0.07 at 4 degrees per frame), and
velocity noise of standard deviation ``sigma`` turns the direction by about
``sqrt(2) sigma / (dt |a| sin(|Omega| dt))`` radians: use the weight to threshold votes
(``min_weight``), not to rank them against noise vectors, whose random pairs have
weights of order 1.

The hemisphere
--------------
Votes are folded onto ``omega_x >= 0`` so that ``(omega_y, omega_z)`` on the unit disc
parameterises the axis, the paper's ``H(omega_y, omega_z)`` over ``[-1, 1]^2`` (figure
labels OY, OZ).  On the rim (``omega_x = 0``) ties go to ``omega_y > 0``, then
``omega_z >= 0``; axes near the rim have both signs close to opposite ends of the disc.

The equal-area chart
--------------------
The paper's plane is the orthographic projection of the hemisphere: a bin near the rim
spans ``1 / omega_x`` times more of the sphere radially than one at the centre, so
random great circles (noise) cross it more often, while a body's peak, one vote per
consistent record, is no higher there.  Weighting the rim down (the relations'
``rim_weight``) evens the background out but lowers a true axis near the rim by the same
factor (0.27 at ``omega_x = 0.16``, the two-body scene's box).  The Lambert azimuthal
equal-area projection about ``+x`` (:func:`omega_to_equal_area`, axes ``lambert_y,
lambert_z`` on the disc of radius ``sqrt(2)``) gives every bin the same solid angle,
so neither the background nor a peak depends on where the axis is (beyond the paper).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from netsim.rigid.vec import cross3, norm3

__all__ = [
    "CHARTS",
    "accelerations",
    "axial_mean",
    "chart_to_omega",
    "equal_area_to_omega",
    "axis_angle",
    "fold_hemisphere",
    "great_circle",
    "great_circle_plane",
    "normal_axis",
    "pair_axes",
    "pair_axes_paper",
    "pair_votes",
    "plane_to_omega",
    "omega_to_equal_area",
    "omega_to_plane",
]


def _as3(a: ArrayLike, name: str) -> np.ndarray:
    array = np.asarray(a, dtype=np.float64)
    if array.shape[-1:] != (3,):
        raise ValueError(f"{name} must have shape (..., 3), got {array.shape}")
    return array


def accelerations(velocities: ArrayLike, dt: float = 1.0) -> np.ndarray:
    """Finite-difference accelerations of tracked points, ``(v[k+1] - v[k]) / dt``.

    Parameters
    ----------
    velocities : array_like, shape (T, N, 3)
        Velocities of the same points in successive frames (e.g. ``Tracks.velocities``).
    dt : float

    Returns
    -------
    ndarray, shape (T-1, N, 3)

    Examples
    --------
    >>> accelerations([[[0.0, 0, 0]], [[1.0, 0, 0]], [[1.0, 1, 0]]], dt=0.5)[:, 0]
    array([[2., 0., 0.],
           [0., 2., 0.]])
    """
    v = _as3(velocities, "velocities")
    return np.diff(v, axis=0) / float(dt)


def pair_axes(a1: ArrayLike, a2: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Rotation axis from two accelerations, (4.4) with the corrected normalisation.

    ``omega = a1 x a2 / |a1 x a2|`` and the conditioning weight
    ``w = |a1 x a2| / (|a1| |a2|)``, the sine of the angle between them.

    Parameters
    ----------
    a1, a2 : array_like, shape (..., 3)

    Returns
    -------
    omega : ndarray, shape (..., 3)
        Unit vectors, not folded; zeros where ``a1 x a2 = 0``.
    weight : ndarray, shape (...)
        In [0, 1]; zero where either acceleration vanishes or they are parallel.

    Examples
    --------
    >>> omega, w = pair_axes([1.0, 0, 0], [1.0, 1.0, 0])
    >>> omega, round(float(w), 6)
    (array([0., 0., 1.]), 0.707107)
    """
    a1, a2 = _as3(a1, "a1"), _as3(a2, "a2")
    cross = cross3(a1, a2)  # np.cross and np.linalg.norm, the same bits, faster
    norm = norm3(cross)
    lengths = norm3(a1) * norm3(a2)
    good = norm > 0
    with np.errstate(invalid="ignore", divide="ignore"):
        omega = np.where(good[..., None], cross / norm[..., None], 0.0)
        weight = np.where(good & (lengths > 0), norm / lengths, 0.0)
    return omega, np.clip(weight, 0.0, 1.0)


def pair_axes_paper(a1: ArrayLike, a2: ArrayLike) -> np.ndarray:
    """The paper's (4.4) as printed, ``a1 x a2 / (|a1| |a2|)``: NOT a unit vector.

    Kept to document the erratum: its length is ``sin(angle(a1, a2))``.

    Examples
    --------
    >>> round(float(np.linalg.norm(pair_axes_paper([1.0, 0, 0], [1.0, 1.0, 0]))), 6)
    0.707107
    """
    a1, a2 = _as3(a1, "a1"), _as3(a2, "a2")
    lengths = np.linalg.norm(a1, axis=-1) * np.linalg.norm(a2, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.cross(a1, a2) / lengths[..., None]


def fold_hemisphere(omega: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Fold axes onto the hemisphere ``omega_x >= 0`` (module docstring for ties).

    Returns
    -------
    folded : ndarray, shape (..., 3)
    sign : ndarray, shape (...)
        ``+1`` or ``-1`` with ``folded = sign * omega`` (``+1`` for zero vectors).

    Examples
    --------
    >>> fold_hemisphere([[-0.6, 0.8, 0.0], [0.0, -1.0, 0.0]])
    (array([[ 0.6, -0.8, -0. ],
           [-0. ,  1. , -0. ]]), array([-1., -1.]))
    """
    w = _as3(omega, "omega")
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    negative = (x < 0) | ((x == 0) & ((y < 0) | ((y == 0) & (z < 0))))
    sign = np.where(negative, -1.0, 1.0)
    return w * sign[..., None], sign


def omega_to_plane(omega: ArrayLike) -> np.ndarray:
    """``(omega_y, omega_z)`` of the folded unit axes: the H(omega_y, omega_z) plane.

    Parameters
    ----------
    omega : array_like, shape (..., 3)
        Axes (normalised here; either sign).

    Returns
    -------
    ndarray, shape (..., 2)
        Inside the unit disc.

    Examples
    --------
    >>> omega_to_plane([-2.0, 0.0, 0.0])
    array([-0., -0.])
    >>> omega_to_plane([0.0, 3.0, -4.0])
    array([ 0.6, -0.8])
    """
    w = _as3(omega, "omega")
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = w / np.linalg.norm(w, axis=-1, keepdims=True)
    folded, _ = fold_hemisphere(unit)
    return folded[..., 1:]


def plane_to_omega(plane: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Unit axes ``(sqrt(1 - y^2 - z^2), y, z)`` from points ``(..., 2)`` of the plane.

    Returns
    -------
    omega : ndarray, shape (..., 3)
        Points outside the unit disc are projected onto its rim (``omega_x = 0``).
    inside : ndarray of bool, shape (...)
        ``y^2 + z^2 <= 1`` (to within 1e-12): whether the point is a valid axis (bins of an
        ``[-1, 1]^2`` accumulator outside the disc never receive votes).

    Examples
    --------
    >>> omega, inside = plane_to_omega([[0.6, 0.0], [1.0, 1.0]])
    >>> omega[0], bool(inside[0]), bool(inside[1])
    (array([0.8, 0.6, 0. ]), True, False)
    """
    p = np.asarray(plane, dtype=np.float64)
    if p.shape[-1:] != (2,):
        raise ValueError(f"plane must have shape (..., 2), got {p.shape}")
    r2 = np.sum(p * p, axis=-1)
    inside = r2 <= 1.0 + 1e-12  # rim points of unit axes may round to just above 1
    scale = np.where(r2 <= 1.0, 1.0, 1.0 / np.sqrt(np.maximum(r2, 1e-300)))
    yz = p * scale[..., None]
    x = np.sqrt(np.clip(1.0 - np.sum(yz * yz, axis=-1), 0.0, None))
    return np.concatenate([x[..., None], yz], axis=-1), inside


def omega_to_equal_area(omega: ArrayLike, fold: bool = True) -> np.ndarray:
    """``(lambert_y, lambert_z)`` of unit axes: the Lambert azimuthal equal-area
    projection about ``+x``, ``sqrt(2 / (1 + omega_x)) (omega_y, omega_z)`` (module
    docstring, "The equal-area chart").  Folded (default) the axes lie on the disc of
    radius ``sqrt(2)``; with ``fold=False`` an axis with ``omega_x < 0`` lies beyond it
    (the whole sphere fills the disc of radius 2).

    Examples
    --------
    >>> omega_to_equal_area([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-0.6, 0.0, -0.8]]).round(6) + 0.0
    array([[0.      , 0.      ],
           [1.414214, 0.      ],
           [0.      , 0.894427]])
    >>> omega_to_equal_area([[-0.6, 0.0, -0.8]], fold=False).round(6) + 0.0
    array([[ 0.      , -1.788854]])
    """
    w = fold_hemisphere(omega)[0] if fold else np.asarray(omega, dtype=np.float64)
    w = w / np.maximum(np.linalg.norm(w, axis=-1, keepdims=True), 1e-300)
    k = np.sqrt(2.0 / np.maximum(1.0 + np.clip(w[..., 0], -1.0, 1.0), 1e-12))
    return w[..., 1:3] * k[..., None]


def equal_area_to_omega(plane: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Unit axes from points ``(..., 2)`` of the equal-area chart
    (:func:`omega_to_equal_area`'s inverse, the whole sphere): ``omega_x = 1 - r^2 / 2``,
    ``(omega_y, omega_z) = sqrt(1 - r^2 / 4) p``, so a point beyond the radius ``sqrt(2)``
    is an axis with ``omega_x < 0`` (not folded).

    Returns
    -------
    omega : ndarray, shape (..., 3)
        Points beyond the radius 2 are projected onto that circle (``-x``).
    inside : ndarray of bool, shape (...)
        ``r^2 <= 2`` (to within 1e-12): in the folded hemisphere ``omega_x >= 0``.

    Examples
    --------
    >>> w, inside = equal_area_to_omega([[0.0, 0.894427191], [0.0, -1.788854382], [3.0, 0.0]])
    >>> w.round(6) + 0.0, inside.tolist()
    (array([[ 0.6,  0. ,  0.8],
           [-0.6,  0. , -0.8],
           [-1. ,  0. ,  0. ]]), [True, False, False])
    """
    p = np.asarray(plane, dtype=np.float64)
    if p.shape[-1:] != (2,):
        raise ValueError(f"plane must have shape (..., 2), got {p.shape}")
    r2 = np.sum(p * p, axis=-1)
    inside = r2 <= 2.0 + 1e-12
    p = p * np.where(r2 <= 4.0, 1.0, np.sqrt(4.0 / np.maximum(r2, 1e-300)))[..., None]
    r2 = np.minimum(r2, 4.0)
    yz = p * np.sqrt(np.maximum(1.0 - r2 / 4.0, 0.0))[..., None]
    return np.concatenate([(1.0 - r2 / 2.0)[..., None], yz], axis=-1), inside


#: The coarse axis spaces' charts, by the names of their two axes.
CHARTS = {("omega_y", "omega_z"): "orthographic", ("lambert_y", "lambert_z"): "equal_area"}


def chart_to_omega(plane: ArrayLike, axes: tuple[str, ...] = ("omega_y", "omega_z")
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Unit axes from points of the coarse space whose axes are named ``axes``:
    :func:`equal_area_to_omega` for ``lambert_y, lambert_z`` (:data:`CHARTS`), else the
    paper's plane, :func:`plane_to_omega` (whatever a network names its axes).

    Examples
    --------
    >>> chart_to_omega([[0.6, 0.0]])[0], chart_to_omega([[0.0, 0.0]], ("lambert_y", "lambert_z"))[0]
    (array([[0.8, 0.6, 0. ]]), array([[1., 0., 0.]]))
    """
    if CHARTS.get(tuple(axes)) == "equal_area":
        return equal_area_to_omega(plane)
    return plane_to_omega(plane)


def pair_votes(
    velocities: ArrayLike, dt: float = 1.0, min_weight: float = 0.0, fold: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Every point's axis estimate for every three consecutive frames, (4.4)-(4.5).

    Parameters
    ----------
    velocities : array_like, shape (T, N, 3)
        T >= 3 frames of the same points.
    dt : float
    min_weight : float
        Pairs whose conditioning weight ``|a1 x a2| / (|a1| |a2|)`` is below this get
        weight 0 (documented default 0: keep every pair).
    fold : bool
        Fold onto ``omega_x >= 0`` (default, as the paper's H(omega_y, omega_z)).

    Returns
    -------
    omega : ndarray, shape (T-2, N, 3)
        ``omega[k]`` from frames ``k, k+1, k+2``.
    weight : ndarray, shape (T-2, N)

    Examples
    --------
    >>> from netsim.rigid.motion import rigid_poses
    >>> poses = rigid_poses(np.arange(3.0), [0, 0, 0], [0.1, 0, 0], [0.0, 0.0, -0.2])
    >>> omega, w = pair_votes(poses.velocities([[1.0, 2.0, 0.5]]))
    >>> np.round(omega[0, 0], 12) + 0.0, bool(np.isclose(w[0, 0], np.sin(0.2)))
    (array([0., 0., 1.]), True)
    """
    acc = accelerations(velocities, dt)
    if acc.shape[0] < 2:
        raise ValueError("pair_votes needs at least 3 frames")
    omega, weight = pair_axes(acc[:-1], acc[1:])
    weight = np.where(weight >= min_weight, weight, 0.0)
    if fold:
        omega, _ = fold_hemisphere(omega)
    return omega, weight


def great_circle(a: ArrayLike, n: int = 256) -> np.ndarray:
    """The candidate axes of one acceleration alone: ``a . omega = 0``, folded.

    The alternative constraint: each acceleration votes for the great circle of unit
    vectors perpendicular to it.  Half the circle (``theta in [0, pi)``) covers every axis
    once up to sign; the samples are then folded onto ``omega_x >= 0``.

    Parameters
    ----------
    a : array_like, shape (..., 3)
        Accelerations (non-zero).
    n : int
        Samples per half circle, uniformly spaced in angle.  To touch every bin of a
        ``B x B`` accumulator on ``[-1, 1]^2`` that the curve crosses, use
        ``n >= pi * B / 2`` (the projected half circle is at most pi long and a bin is
        ``2 / B`` wide); more samples are harmless if the link counts one vote per bin.

    Returns
    -------
    ndarray, shape (..., n, 3)
        Unit vectors perpendicular to ``a``; NaN for ``a = 0``.

    Examples
    --------
    >>> c = great_circle([0.0, 0.0, 2.0], n=4)    # the equator, every 45 degrees
    >>> np.round(c, 6) + 0.0
    array([[ 0.      ,  1.      ,  0.      ],
           [ 0.707107, -0.707107,  0.      ],
           [ 1.      ,  0.      ,  0.      ],
           [ 0.707107,  0.707107,  0.      ]])
    """
    e1, e2 = great_circle_basis(a)
    theta = np.pi * np.arange(n) / n
    circle = (np.cos(theta)[:, None] * e1[..., None, :]
              + np.sin(theta)[:, None] * e2[..., None, :])
    folded, _ = fold_hemisphere(circle)
    return folded


def great_circle_basis(a: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """An orthonormal basis ``(e1, e2)`` of the plane perpendicular to each ``a``: the
    great circle of :func:`great_circle` is ``cos(theta) e1 + sin(theta) e2``.

    Examples
    --------
    >>> e1, e2 = great_circle_basis([0.0, 0.0, 2.0])
    >>> e1.round(6) + 0.0, e2.round(6) + 0.0
    (array([0., 1., 0.]), array([-1.,  0.,  0.]))
    """
    a = _as3(a, "a")
    with np.errstate(invalid="ignore", divide="ignore"):
        unit = a / np.linalg.norm(a, axis=-1, keepdims=True)
    # A vector not parallel to a: the basis axis where |a| is smallest.
    helper = np.eye(3)[np.argmin(np.abs(np.nan_to_num(unit)), axis=-1)]
    e1 = np.cross(unit, helper)
    e1 /= np.linalg.norm(e1, axis=-1, keepdims=True)
    e2 = np.cross(unit, e1)
    return e1, e2


def great_circle_plane(a: ArrayLike, n: int = 256) -> np.ndarray:
    """:func:`great_circle` mapped to the ``(omega_y, omega_z)`` plane, shape (..., n, 2).

    Examples
    --------
    >>> np.round(great_circle_plane([1.0, 0.0, 0.0], n=2), 12)   # the rim of the disc
    array([[ 0.,  1.],
           [ 1., -0.]])
    """
    return great_circle(a, n)[..., 1:]


def axial_mean(omega: ArrayLike, weight: ArrayLike | None = None) -> np.ndarray:
    """Weighted mean of axes irrespective of sign: the principal eigenvector of
    ``sum w omega omega^T``, returned folded onto ``omega_x >= 0``.

    A plain mean of folded vectors is biased near the rim of the hemisphere, where
    ``omega`` and ``-omega`` fold to opposite sides; the scatter matrix is sign-blind.

    Parameters
    ----------
    omega : array_like, shape (..., 3)
    weight : array_like, shape (...), optional

    Examples
    --------
    >>> axial_mean([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 0.0]])
    array([0., 1., 0.])
    """
    w = _as3(omega, "omega").reshape(-1, 3)
    weights = np.ones(len(w)) if weight is None else np.asarray(weight, float).reshape(-1)
    scatter = np.einsum("n,ni,nj->ij", weights, w, w)
    _, vectors = np.linalg.eigh(scatter)
    folded, _ = fold_hemisphere(vectors[:, -1])
    return folded + 0.0


def normal_axis(a: ArrayLike, weight: ArrayLike | None = None) -> np.ndarray:
    """Least-squares axis of the alternative constraint: minimise ``sum w (a_hat . omega)^2``.

    The eigenvector of the smallest eigenvalue of ``sum w a_hat a_hat^T`` with
    ``a_hat = a / |a|`` (zero accelerations are skipped), folded onto ``omega_x >= 0``: where
    all the great circles of :func:`great_circle` meet, found without a parameter space.
    A baseline for the Hough vote over great circles.

    Examples
    --------
    >>> normal_axis([[1.0, 0, 0], [1.0, 1.0, 0], [0, 2.0, 0]])
    array([0., 0., 1.])
    """
    a = _as3(a, "a").reshape(-1, 3)
    norm = np.linalg.norm(a, axis=-1)
    weights = np.ones(len(a)) if weight is None else np.asarray(weight, float).reshape(-1)
    good = norm > 0
    unit = a[good] / norm[good, None]
    scatter = np.einsum("n,ni,nj->ij", weights[good], unit, unit)
    _, vectors = np.linalg.eigh(scatter)
    folded, _ = fold_hemisphere(vectors[:, 0])
    return folded + 0.0


def axis_angle(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Angle in degrees between two axes, ignoring sign: ``arccos |a . b| / (|a| |b|)``.

    Computed with ``arctan2(|a x b|, |a . b|)``, which stays accurate for tiny angles.

    Examples
    --------
    >>> float(axis_angle([1.0, 0, 0], [-1.0, 1.0, 0]))
    45.0
    """
    a, b = _as3(a, "a"), _as3(b, "b")
    return np.degrees(
        np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.abs(np.sum(a * b, axis=-1)))
    )


def directed_axis_angle(omega: ArrayLike, truth: ArrayLike) -> float:
    """Error in degrees of a sign-resolved axis: :func:`axis_angle`, or 180 minus it when
    ``omega`` points against ``truth`` (a wrong sign is a large error).

    Examples
    --------
    >>> directed_axis_angle([0.0, 0, -1.0], [0.0, 0.1, 1.0]) > 170
    True
    """
    angle = float(axis_angle(omega, truth))
    return 180.0 - angle if float(np.dot(omega, truth)) < 0 else angle
