"""3-d flow: variable records (x, y, z, vx, vy, vz, confidence) from depth and optic flow.

Camera conventions
------------------
Retinal coordinates are measured from the principal point ``(cx, cy)`` (the image centre
``((W-1)/2, (H-1)/2)`` by default) along the image axes: ``x' = (column - cx) s``,
``y' = (row - cy) s``, with ``s`` the retinal pixel size in world units.  Keeping the
image's row direction for ``y'`` means the flow arrays of :class:`~netsim.stimuli.ImageSequence`
(``[..., 0] = u`` along columns, ``[..., 1] = v`` along rows) enter (2.2) without sign
changes.  Two projections are offered:

``"paper"`` (the paper's (2.1))
    ``x' = x f / (f - z)``, ``y' = y f / (f - z)``: the retina is the plane ``z = 0``,
    the centre of projection is at ``z = f``, visible points have ``z < f`` and ``z``
    grows *toward* the viewer.  ``f`` and ``z`` are lengths in world units, so the pixel
    size matters: ``f_world = focal_length * s``.  With ``y`` down and ``z`` toward the
    viewer this frame is left-handed; every formula of :mod:`netsim.rigid` is a
    coordinate formula and holds in it unchanged.
``"pinhole"`` (the usual computer-vision camera)
    ``x' = f X / Z``, ``y' = f Y / Z`` with ``Z > 0`` the distance in front of the camera
    (right-handed: x right, y down, Z forward).  Only ``x' / f`` enters, so the pixel size
    drops out.

Depth arrays hold the convention's ``z`` coordinate: ``z`` (< f) for ``"paper"``, ``Z``
(> 0) for ``"pinhole"``.  By default ``s = 1 / focal_length``: world lengths are in units
of the focal length (``f_world = 1``), the convention :mod:`netsim.stimuli.rigid` uses.

The computation
---------------
(2.2) ``(f - z) u = f v_x + x' v_z`` (and likewise for ``y``) relates the instantaneous
optic flow to the 3-d velocity; its pinhole analogue is ``Z u = f v_X - x' v_Z``.
:func:`velocity_from_flow` solves it for ``(v_x, v_y)`` given ``v_z``.

With two frames a time ``dt`` apart, ``v_z`` is taken *along the flow* (4.1):
``v_z = [z(x' + u dt, y' + v dt, t + dt) - z(x', y', t)] / dt``, the depth of frame
``t + dt`` interpolated at the flow's end point by :func:`scipy.ndimage.map_coordinates`
(:func:`vz_along_flow`).  Which ``(x', z)`` to put into (2.2) is left open by the paper:

``evaluate_at="start"``
    the values at ``t`` (the literal reading); the result differs from the mean velocity
    ``(X(t + dt) - X(t)) / dt`` by ``-(du dz)/f`` terms of order ``dt``.
``evaluate_at="midpoint"`` (default)
    the means of the values at ``t`` and ``t + dt``.  Because both projections are
    bilinear in ``(x', depth)``, this gives *exactly* the mean velocity
    ``(X(t + dt) - X(t)) / dt`` of the surface point, and the record's position is put at
    the 3-d midpoint ``(X(t) + X(t + dt)) / 2``.  For a rigid motion these records form an
    exact rigid velocity field: ``X(t + dt) = R X(t) + c`` gives
    ``(X1 - X0) / dt = c' + W' x X_mid`` with the Cayley transform
    ``W' = (2 / dt) tan(|Omega| dt / 2) omega``: the same axis ``omega`` and a magnitude
    larger by ``tan(theta/2) / (theta/2)``, ``theta = |Omega| dt``
    (:func:`secant_angular_speed` undoes it).

Every function takes arrays and returns new ones; inputs are never modified.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import ndimage

__all__ = [
    "CONVENTIONS",
    "FIELDS",
    "Flow3D",
    "back_project",
    "flow3d_records",
    "project",
    "project_velocity",
    "retinal_coordinates",
    "secant_angular_speed",
    "velocity_from_flow",
    "vz_along_flow",
]

CONVENTIONS = ("paper", "pinhole")
FIELDS = ("x", "y", "z", "vx", "vy", "vz", "confidence")


def _check_convention(convention: str) -> None:
    if convention not in CONVENTIONS:
        raise ValueError(f"convention must be one of {CONVENTIONS}, got {convention!r}")


def _distance(z: np.ndarray, f: float, convention: str) -> tuple[np.ndarray, float]:
    """Distance from the centre of projection along the axis, and d(distance)/dz."""
    if convention == "paper":
        return f - z, -1.0
    return z, 1.0


@dataclass(frozen=True, eq=False)
class Flow3D:
    """3-d flow records, one per retinal position (the paper's variable records).

    Attributes
    ----------
    x, y, z, vx, vy, vz, confidence : ndarray, shape (H, W)
        Position and velocity in the camera convention's world frame; ``confidence`` in
        [0, 1] is 0 where no record exists (invalid depth, flow leaving the image).  Such
        records hold zeros, never NaN, so that weighted sums stay finite.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    confidence: np.ndarray

    @property
    def positions(self) -> np.ndarray:
        """``(H, W, 3)`` stack of ``(x, y, z)``."""
        return np.stack([self.x, self.y, self.z], axis=-1)

    @property
    def velocities(self) -> np.ndarray:
        """``(H, W, 3)`` stack of ``(vx, vy, vz)``."""
        return np.stack([self.vx, self.vy, self.vz], axis=-1)

    def stack(self, fields: tuple[str, ...] = FIELDS) -> np.ndarray:
        """The named fields as one ``(n_fields, H, W)`` array (a population's state layout).

        Examples
        --------
        >>> r = Flow3D(*[np.full((2, 2), float(k)) for k in range(7)])
        >>> r.stack(("vz", "confidence"))[:, 0, 0]
        array([5., 6.])
        """
        return np.stack([getattr(self, name) for name in fields])


def retinal_coordinates(
    shape: tuple[int, int],
    centre: tuple[float, float] | None = None,
    pixel_size: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Retinal coordinates ``(x', y')`` of the pixel centres, each ``(H, W)``.

    ``x' = (column - cx) * pixel_size``, ``y' = (row - cy) * pixel_size``; ``centre =
    (cx, cy)`` defaults to ``((W-1)/2, (H-1)/2)``.

    Examples
    --------
    >>> xp, yp = retinal_coordinates((2, 3))
    >>> xp
    array([[-1.,  0.,  1.],
           [-1.,  0.,  1.]])
    >>> yp[:, 0]
    array([-0.5,  0.5])
    """
    h, w = shape
    cx, cy = ((w - 1) / 2.0, (h - 1) / 2.0) if centre is None else centre
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    return (cols - cx) * pixel_size, (rows - cy) * pixel_size


def project(points: ArrayLike, f: float, convention: str = "paper") -> np.ndarray:
    """Retinal coordinates ``(..., 2)`` of 3-d points ``(..., 3)`` by (2.1) or the pinhole.

    ``f`` is in the same units as the retinal coordinates wanted (world units for
    ``"paper"``; for ``"pinhole"`` pixels give pixel coordinates).

    Examples
    --------
    >>> project([2.0, 1.0, -1.0], 1.0)          # x f / (f - z) with f = 1, z = -1
    array([1. , 0.5])
    >>> project([2.0, 1.0, 4.0], 2.0, "pinhole")  # f X / Z
    array([1. , 0.5])
    """
    _check_convention(convention)
    p = np.asarray(points, dtype=np.float64)
    d, _ = _distance(p[..., 2], f, convention)
    return p[..., :2] * (f / d)[..., None]


def back_project(
    xp: ArrayLike, yp: ArrayLike, z: ArrayLike, f: float, convention: str = "paper"
) -> np.ndarray:
    """3-d points ``(..., 3)`` on the rays of ``(x', y')`` at depth coordinate ``z``.

    The inverse of :func:`project`: ``x = x' (f - z) / f`` (paper), ``X = x' Z / f``.

    Examples
    --------
    >>> back_project(1.0, 0.5, -1.0, 1.0)
    array([ 2.,  1., -1.])
    """
    _check_convention(convention)
    xp, yp, z = np.broadcast_arrays(*(np.asarray(a, dtype=np.float64) for a in (xp, yp, z)))
    d, _ = _distance(z, f, convention)
    return np.stack([xp * d / f, yp * d / f, z], axis=-1)


def project_velocity(
    points: ArrayLike, velocities: ArrayLike, f: float, convention: str = "paper"
) -> np.ndarray:
    """Instantaneous optic flow ``(..., 2)`` of 3-d points moving with ``velocities``.

    The time derivative of (2.1): ``u = (f v_x + x' v_z) / (f - z)`` (paper, (2.2)),
    ``u = (f v_X - x' v_Z) / Z`` (pinhole).

    Examples
    --------
    >>> project_velocity([0.0, 0.0, -1.0], [1.0, 0.0, 0.0], 1.0)  # f / (f - z) = 1/2
    array([0.5, 0. ])
    """
    _check_convention(convention)
    p = np.asarray(points, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    d, dd = _distance(p[..., 2], f, convention)
    xp = p[..., :2] * (f / d)[..., None]
    vd = dd * v[..., 2]
    return (f * v[..., :2] - xp * vd[..., None]) / d[..., None]


def velocity_from_flow(
    xp: ArrayLike,
    yp: ArrayLike,
    z: ArrayLike,
    u: ArrayLike,
    v: ArrayLike,
    vz: ArrayLike,
    f: float,
    convention: str = "paper",
) -> tuple[np.ndarray, np.ndarray]:
    """Solve (2.2) for ``(v_x, v_y)`` given retinal data and ``(z, v_z)``.

    Paper: ``v_x = ((f - z) u - x' v_z) / f``, ``v_y = ((f - z) v - y' v_z) / f``.
    Pinhole: ``v_X = (Z u + x' v_Z) / f``, ``v_Y = (Z v + y' v_Z) / f``.  All arguments
    broadcast; ``f``, ``x'``, ``u`` in one length unit (per unit time for ``u``).

    Examples
    --------
    >>> vx, vy = velocity_from_flow(0.0, 0.0, -1.0, 0.5, 0.0, 0.0, 1.0)
    >>> float(vx), float(vy)
    (1.0, 0.0)
    """
    _check_convention(convention)
    xp, yp, z, u, v, vz = (np.asarray(a, dtype=np.float64) for a in (xp, yp, z, u, v, vz))
    d, dd = _distance(z, f, convention)
    vd = dd * vz
    return (d * u + xp * vd) / f, (d * v + yp * vd) / f


def _fill_invalid(depth: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Replace invalid depths by the nearest valid one, so splines see no NaN."""
    if valid.all() or not valid.any():
        return np.where(valid, depth, 0.0)
    indices = ndimage.distance_transform_edt(~valid, return_distances=False, return_indices=True)
    return depth[tuple(indices)]


def _footprint(shape: tuple[int, int], rows: np.ndarray, cols: np.ndarray, order: int):
    """The (row, column) index arrays of every pixel an order-``order`` interpolant at
    (``rows``, ``cols``) leans on, clipped to the image."""
    h, w = shape
    if order == 0:
        yield (np.clip(np.rint(rows).astype(int), 0, h - 1),
               np.clip(np.rint(cols).astype(int), 0, w - 1))
        return
    r0 = np.floor(rows).astype(int)
    c0 = np.floor(cols).astype(int)
    offsets = range(-((order - 1) // 2), order // 2 + 2)
    for dr in offsets:
        rr = np.clip(r0 + dr, 0, h - 1)
        for dc in offsets:
            yield rr, np.clip(c0 + dc, 0, w - 1)


def _footprint_valid(valid: np.ndarray, rows: np.ndarray, cols: np.ndarray, order: int):
    """True where every pixel an order-``order`` interpolant leans on is valid."""
    ok = np.ones(rows.shape, dtype=bool)
    for rr, cc in _footprint(valid.shape, rows, cols, order):
        ok &= valid[rr, cc]
    return ok


def _footprint_spread(z: np.ndarray, rows: np.ndarray, cols: np.ndarray, order: int):
    """max - min of ``z`` over the pixels an order-``order`` interpolant leans on."""
    lo = np.full(rows.shape, np.inf)
    hi = np.full(rows.shape, -np.inf)
    for rr, cc in _footprint(z.shape, rows, cols, order):
        lo = np.minimum(lo, z[rr, cc])
        hi = np.maximum(hi, z[rr, cc])
    return hi - lo


def vz_along_flow(
    depth0: ArrayLike,
    depth1: ArrayLike,
    flow: ArrayLike,
    dt: float = 1.0,
    order: int = 1,
    valid0: ArrayLike | None = None,
    valid1: ArrayLike | None = None,
    continuity: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``v_z`` along the flow (4.1), with the depth of ``t + dt`` interpolated.

    ``v_z = [z1(p + flow(p)) - z0(p)] / dt`` for every pixel ``p``: the depth map is
    differentiated in the ``(u, v, 1)`` direction, not at a fixed pixel (which would mix
    in the depth of a different surface point, the paper's warning after (4.1)).

    Parameters
    ----------
    depth0, depth1 : array_like, shape (H, W)
        Depth coordinate at ``t`` and ``t + dt``; non-finite values are invalid.
    flow : array_like, shape (H, W, 2)
        Displacement in pixels from ``t`` to ``t + dt``, ``[..., 0]`` along columns,
        ``[..., 1]`` along rows (the :class:`~netsim.stimuli.ImageSequence` convention).
    dt : float
        Frame interval.
    order : int
        Spline order of :func:`scipy.ndimage.map_coordinates` (1 = bilinear, default;
        exact for depth maps linear in the pixel coordinates; 3 for smooth surfaces).
        Invalid ``depth1`` pixels are filled with the nearest valid depth before
        interpolating, and a sample counts as valid only when all pixels of its
        ``(order + 1)``-wide footprint are valid.
    valid0, valid1 : array_like of bool, shape (H, W), optional
        Extra validity masks (e.g. the body's pixels).
    continuity : float, optional
        Depth-continuity tolerance ``tau`` (depth units): a sample is valid only where
        the depth of ``t + dt`` varies by at most ``tau`` over its interpolation footprint
        and ``|z1(p + flow) - z0(p)| <= tau``, i.e. where the flow's end point lies on the
        surface it started from.  Where a flow error carries the end point across an
        occluding boundary, (4.1) would difference two surfaces (the paper's warning
        after (4.1)) and give ``v_z`` of the depth jump; those records get no vote.  It
        bounds the depth speed too: a surface moving more than ``tau`` in depth per frame
        loses its records.  None (default): off.

    Returns
    -------
    vz : ndarray, shape (H, W)
        Zero where invalid.
    z1 : ndarray, shape (H, W)
        The interpolated depth at the flow's end point.
    valid : ndarray of bool, shape (H, W)
        Depth valid at both ends and the end point inside the image.

    Examples
    --------
    >>> z0 = np.tile(np.arange(4.0), (3, 1))        # depth = column index
    >>> vz, z1, ok = vz_along_flow(z0, z0, np.full((3, 4, 2), [0.5, 0.0]))
    >>> vz[1, :3]                                   # half a column further: +0.5
    array([0.5, 0.5, 0.5])
    >>> bool(ok[1, 3])                              # flows out of the image
    False

    With ``continuity``, an end point across an occluding edge (depth 1 to 5) is no
    sample:

    >>> z = np.array([[1.0, 1.0, 1.0, 5.0, 5.0]])
    >>> flow = np.zeros((1, 5, 2)); flow[0, 1, 0] = 1.5     # pixel 1 flows to 2.5
    >>> vz, _, ok = vz_along_flow(z, z, flow)
    >>> float(vz[0, 1]), bool(ok[0, 1])
    (2.0, True)
    >>> vz, _, ok = vz_along_flow(z, z, flow, continuity=0.1)
    >>> float(vz[0, 1]), bool(ok[0, 1]), bool(ok[0, 0])
    (0.0, False, True)
    """
    z0 = np.asarray(depth0, dtype=np.float64)
    z1 = np.asarray(depth1, dtype=np.float64)
    flow = np.asarray(flow, dtype=np.float64)
    if z0.ndim != 2 or z1.shape != z0.shape or flow.shape != z0.shape + (2,):
        raise ValueError(
            f"expected depth0, depth1 (H, W) and flow (H, W, 2); got {z0.shape}, {z1.shape}, "
            f"{flow.shape}"
        )
    h, w = z0.shape
    ok0 = np.isfinite(z0) if valid0 is None else np.isfinite(z0) & np.asarray(valid0, bool)
    ok1 = np.isfinite(z1) if valid1 is None else np.isfinite(z1) & np.asarray(valid1, bool)
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    rows = rows + flow[..., 1]
    cols = cols + flow[..., 0]
    inside = (rows >= 0) & (rows <= h - 1) & (cols >= 0) & (cols <= w - 1)
    inside &= np.isfinite(rows) & np.isfinite(cols)
    rows_c = np.where(inside, rows, 0.0)
    cols_c = np.where(inside, cols, 0.0)
    filled = _fill_invalid(z1, ok1)
    sampled = ndimage.map_coordinates(filled, [rows_c, cols_c], order=order, mode="nearest")
    valid = ok0 & inside & _footprint_valid(ok1, rows_c, cols_c, order)
    if continuity is not None:
        tau = float(continuity)
        with np.errstate(invalid="ignore"):
            valid &= _footprint_spread(filled, rows_c, cols_c, order) <= tau
            valid &= np.abs(sampled - np.where(ok0, z0, 0.0)) <= tau
    vz = np.where(valid, (sampled - np.where(ok0, z0, 0.0)) / float(dt), 0.0)
    return vz, np.where(valid, sampled, 0.0), valid


def flow3d_records(
    depth0: ArrayLike,
    depth1: ArrayLike,
    flow: ArrayLike,
    focal_length: float,
    *,
    dt: float = 1.0,
    convention: str = "paper",
    evaluate_at: str = "midpoint",
    centre: tuple[float, float] | None = None,
    pixel_size: float | None = None,
    order: int = 1,
    confidence: ArrayLike | None = None,
    valid0: ArrayLike | None = None,
    valid1: ArrayLike | None = None,
    continuity: float | None = None,
) -> Flow3D:
    """3-d flow records from two depth maps and the optic flow between them, (2.2), (4.1).

    Parameters
    ----------
    depth0, depth1 : array_like, shape (H, W)
        Depth coordinate of the convention at ``t`` and ``t + dt`` (module docstring).
    flow : array_like, shape (H, W, 2)
        Displacement in pixels from ``t`` to ``t + dt`` (``u dt, v dt``).
    focal_length : float
        In pixels.
    dt : float
        Frame interval; velocities are per unit time.
    convention : {"paper", "pinhole"}
        Projection (module docstring).  Default ``"paper"``, the paper's (2.1).
    evaluate_at : {"midpoint", "start"}
        Where (2.2) is evaluated and the record placed.  ``"midpoint"`` (default) gives
        the exact mean velocity ``(X(t+dt) - X(t)) / dt`` at the 3-d midpoint;
        ``"start"`` is the literal reading (values at ``t``), with an ``O(dt)`` error.
    centre : (cx, cy), optional
        Principal point in pixels; the image centre by default.
    pixel_size : float, optional
        World length of a pixel on the retina (``"paper"`` only); default
        ``1 / focal_length``, i.e. world lengths in units of the focal length.
    order : int
        Interpolation order for ``depth1`` (:func:`vz_along_flow`).
    confidence : array_like, shape (H, W), optional
        Confidence of the input flow; multiplies the records' confidence (else 1).
    valid0, valid1 : array_like of bool, shape (H, W), optional
        Where depth is meaningful at ``t`` and ``t + dt``.
    continuity : float, optional
        Depth-continuity tolerance along the flow (:func:`vz_along_flow`); None: off.

    Returns
    -------
    Flow3D
        Invalid records (confidence 0) hold zeros.

    Examples
    --------
    A fronto-parallel plane at ``z = -1`` (paper convention, ``f = 1``) sliding along
    ``x`` by 0.25 focal lengths per frame moves 8 pixels at ``f = 64`` px (``f / (f - z)
    = 1/2``):

    >>> z = np.full((8, 32), -1.0)
    >>> flow = np.zeros((8, 32, 2)); flow[..., 0] = 8.0
    >>> rec = flow3d_records(z, z, flow, 64.0)
    >>> float(rec.vx[4, 4]), float(rec.vz[4, 4]), float(rec.confidence[4, 4])
    (0.25, 0.0, 1.0)
    >>> float(rec.confidence[4, 30])       # flows off the image: no record
    0.0
    """
    _check_convention(convention)
    if evaluate_at not in ("midpoint", "start"):
        raise ValueError(f"evaluate_at must be 'midpoint' or 'start', got {evaluate_at!r}")
    z0 = np.asarray(depth0, dtype=np.float64)
    flow = np.asarray(flow, dtype=np.float64)
    s = 1.0 / float(focal_length) if pixel_size is None else float(pixel_size)
    if convention == "pinhole":
        s = 1.0  # x'/f is all that enters; work in pixels
    f = float(focal_length) * s
    vz, z1, valid = vz_along_flow(z0, depth1, flow, dt, order, valid0, valid1, continuity)
    xp0, yp0 = retinal_coordinates(z0.shape, centre, s)
    z0v = np.where(valid, z0, 0.0)
    u = flow[..., 0] * s / dt
    v = flow[..., 1] * s / dt
    if evaluate_at == "midpoint":
        xp, yp, z = xp0 + 0.5 * u * dt, yp0 + 0.5 * v * dt, 0.5 * (z0v + z1)
    else:
        xp, yp, z = xp0, yp0, z0v
    vx, vy = velocity_from_flow(xp, yp, z, u, v, vz, f, convention)
    start = back_project(xp0, yp0, z0v, f, convention)
    if evaluate_at == "midpoint":
        end = back_project(xp0 + u * dt, yp0 + v * dt, z1, f, convention)
        position = 0.5 * (start + end)
    else:
        position = start
    conf = valid.astype(np.float64)
    if confidence is not None:
        conf = conf * np.asarray(confidence, dtype=np.float64)
    fields = [position[..., 0], position[..., 1], position[..., 2], vx, vy, vz]
    fields = [np.where(valid, a, 0.0) for a in fields]
    return Flow3D(*fields, confidence=conf)


def secant_angular_speed(measured: ArrayLike, dt: float) -> np.ndarray:
    """The true ``|Omega|`` from one measured on two-frame (midpoint) 3-d flow.

    Midpoint records of a rigid rotation by ``theta = |Omega| dt`` per frame form a rigid
    field with angular speed ``(2 / dt) tan(theta / 2)`` (module docstring); this returns
    ``(2 / dt) arctan(measured dt / 2)``.

    Examples
    --------
    >>> w = 0.3
    >>> float(secant_angular_speed(2 * np.tan(w / 2), 1.0))
    0.3
    """
    return (2.0 / dt) * np.arctan(np.asarray(measured, dtype=np.float64) * dt / 2.0)
