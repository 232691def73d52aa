"""The rigid-body motion model of the paper, (2.3)-(2.8) and (4.2), and its screw axis.

A body point is ``x = x_b + rho`` (2.3): ``x_b`` is the body's reference origin, ``rho``
the point relative to it.  Its velocity is ``v = v_b + Omega x rho`` (2.4)-(2.5) and its
acceleration ``a = a_b + dOmega/dt x rho + Omega x (Omega x rho)``
``= a_b + dOmega/dt x rho + (Omega . rho) Omega - |Omega|^2 rho`` (2.7)/(2.8), (4.3).
``Omega`` is the *spatial* angular velocity (world axes): the body's orientation ``R(t)``
solves ``dR/dt = [Omega(t)]_x R``.  Nine parameters ``(x_b, v_b, Omega)`` describe the
motion at an instant; the paper fixes ``x_b(0)`` at the viewer's origin and advances it
by (4.2) ``x_b(t + dt) = x_b(t) + v_b dt``, leaving six unknowns per frame.

All formulas are coordinate formulas (cross products component by component), so they
hold in a left- or right-handed frame alike; the handedness only decides whether a
positive rotation looks clockwise or counter-clockwise (see :mod:`netsim.rigid.flow3d`).

Functions broadcast over leading axes: a point array ``(..., 3)`` against parameter
vectors ``(3,)`` or ``(..., 3)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from netsim.rigid.vec import cross3

__all__ = [
    "Poses",
    "ScrewAxis",
    "advance_origin",
    "change_origin",
    "origin_track",
    "rigid_acceleration",
    "rigid_poses",
    "rigid_velocity",
    "screw_axis",
]


def _vec(value: ArrayLike | None, name: str) -> np.ndarray:
    array = np.zeros(3) if value is None else np.asarray(value, dtype=np.float64)
    if array.shape[-1:] != (3,):
        raise ValueError(f"{name} must have shape (..., 3), got {array.shape}")
    return array


def rigid_velocity(x: ArrayLike, x_b: ArrayLike, v_b: ArrayLike, Omega: ArrayLike) -> np.ndarray:
    """Velocity of the body points ``x``: ``v = v_b + Omega x (x - x_b)``, (2.3)-(2.5).

    Parameters
    ----------
    x : array_like, shape (..., 3)
        Points of the body.
    x_b, v_b, Omega : array_like, shape (3,) or broadcastable to x
        Origin, its velocity, and the angular velocity (radians per unit time).

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> rigid_velocity([1.0, 0.0, 0.0], [0, 0, 0], [0, 0, 0], [0, 0, 2.0])
    array([0., 2., 0.])
    """
    x, x_b, v_b, Omega = (_vec(a, n) for a, n in ((x, "x"), (x_b, "x_b"), (v_b, "v_b"),
                                                   (Omega, "Omega")))
    return v_b + cross3(Omega, x - x_b)  # np.cross, the same bits


def rigid_acceleration(
    x: ArrayLike,
    x_b: ArrayLike,
    Omega: ArrayLike,
    a_b: ArrayLike | None = None,
    dOmega: ArrayLike | None = None,
) -> np.ndarray:
    """Acceleration of the body points ``x`` by (2.8)/(4.3).

    ``a = a_b + dOmega/dt x rho + (Omega . rho) Omega - |Omega|^2 rho`` with
    ``rho = x - x_b``.  With ``a_b = dOmega/dt = 0`` every acceleration is perpendicular
    to ``Omega``: the basis of the rotation-direction transform (4.4)-(4.5).

    Parameters
    ----------
    x : array_like, shape (..., 3)
    x_b, Omega : array_like, shape (3,) or broadcastable
    a_b, dOmega : array_like, shape (3,), optional
        Acceleration of the origin and angular acceleration; zero when omitted.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> rigid_acceleration([2.0, 0.0, 0.0], [0, 0, 0], [0, 0, 3.0])  # centripetal: -|W|^2 rho
    array([-18.,   0.,   0.])
    """
    x, x_b, Omega = _vec(x, "x"), _vec(x_b, "x_b"), _vec(Omega, "Omega")
    a_b, dOmega = _vec(a_b, "a_b"), _vec(dOmega, "dOmega")
    rho = x - x_b
    omega_dot_rho = np.sum(Omega * rho, axis=-1, keepdims=True)
    omega_sq = np.sum(Omega * Omega, axis=-1, keepdims=True)
    return a_b + np.cross(dOmega, rho) + omega_dot_rho * Omega - omega_sq * rho


def advance_origin(x_b: ArrayLike, v_b: ArrayLike, dt: float) -> np.ndarray:
    """The paper's origin update (4.2): ``x_b(t + dt) = x_b(t) + v_b dt``.

    This is an Euler step of the body-fixed point at ``x_b``.  Whatever origin it
    produces, (4.6) still holds exactly at the next frame with ``v_T`` = the velocity of
    the body point that is at the new origin (use :func:`rigid_velocity` for the truth).

    Examples
    --------
    >>> advance_origin([0.0, 0.0, 0.0], [1.0, 2.0, 3.0], 0.5)
    array([0.5, 1. , 1.5])
    """
    return _vec(x_b, "x_b") + _vec(v_b, "v_b") * float(dt)


def origin_track(v_b: ArrayLike, dt: float, x_b0: ArrayLike | None = None) -> np.ndarray:
    """Origins of frames ``0..T-1`` from per-frame translation estimates by (4.2).

    ``x_b[0] = x_b0`` (the viewer's origin by default, as in the paper) and
    ``x_b[k + 1] = x_b[k] + v_b[k] dt``.

    Parameters
    ----------
    v_b : array_like, shape (T, 3)
        The translation found at each frame; the last row is not used.
    dt : float
        Frame interval.
    x_b0 : array_like, shape (3,), optional

    Returns
    -------
    ndarray, shape (T, 3)

    Examples
    --------
    >>> origin_track([[1.0, 0, 0], [0, 1.0, 0], [9, 9, 9]], 2.0)
    array([[0., 0., 0.],
           [2., 0., 0.],
           [2., 2., 0.]])
    """
    v_b = _vec(v_b, "v_b")
    if v_b.ndim != 2:
        raise ValueError(f"v_b must have shape (T, 3), got {v_b.shape}")
    steps = np.cumsum(v_b[:-1] * float(dt), axis=0)
    return _vec(x_b0, "x_b0") + np.vstack([np.zeros((1, 3)), steps])


def change_origin(
    x_b: ArrayLike, v_b: ArrayLike, Omega: ArrayLike, new_origin: ArrayLike
) -> np.ndarray:
    """Translation velocity of the same motion described from another origin.

    The velocity field ``v_b + Omega x (x - x_b)`` equals
    ``v_b' + Omega x (x - new_origin)`` with ``v_b' = v_b + Omega x (new_origin - x_b)``;
    ``Omega`` does not depend on the origin.  Use it to get the true ``v_T`` of (4.6) for
    whatever origin (4.2) has produced.

    Examples
    --------
    >>> change_origin([0, 0, 0], [0, 0, 0], [0, 0, 1.0], [1.0, 0, 0])
    array([0., 1., 0.])
    """
    return rigid_velocity(new_origin, x_b, v_b, Omega)


@dataclass(frozen=True)
class ScrewAxis:
    """The instantaneous screw (Mozzi-Chasles) axis of a rigid motion.

    Attributes
    ----------
    point : ndarray, shape (..., 3)
        The point of the axis closest to the origin ``x_b`` it was computed from.
    direction : ndarray, shape (..., 3)
        ``omega = Omega / |Omega|``.
    translation : ndarray, shape (...)
        Signed speed along ``direction``, ``(Omega . v_b) / |Omega|``: every body point
        has this velocity component along the axis.
    angular_speed : ndarray, shape (...)
        ``|Omega|``.
    """

    point: np.ndarray
    direction: np.ndarray
    translation: np.ndarray
    angular_speed: np.ndarray


def screw_axis(x_b: ArrayLike, v_b: ArrayLike, Omega: ArrayLike) -> ScrewAxis:
    """The screw axis: the intuitive description of the motion the paper wished for.

    The paper (after (4.2)) notes that the most intuitive origin lies on the rotation
    axis.  For ``v = v_b + Omega x (x - x_b)`` the points whose velocity is parallel to
    ``Omega`` form the line through ``p = x_b + (Omega x v_b) / |Omega|^2`` with direction
    ``omega``; there the motion is a pure rotation plus a slide of
    ``(Omega . v_b) / |Omega|`` along the axis.  ``p`` is the axis point nearest ``x_b``.

    Parameters
    ----------
    x_b, v_b, Omega : array_like, shape (..., 3)

    Returns
    -------
    ScrewAxis
        For ``Omega = 0`` (pure translation) the axis does not exist: ``point`` and
        ``direction`` are NaN, ``translation`` is ``|v_b|``.

    Examples
    --------
    >>> s = screw_axis([0, 0, 0], [0, 2.0, 1.0], [0, 0, 1.0])  # rotation about x = (2, 0, .)
    >>> s.point, s.direction, float(s.translation)
    (array([-2.,  0.,  0.]), array([0., 0., 1.]), 1.0)
    >>> rigid_velocity(s.point, [0, 0, 0], [0, 2.0, 1.0], [0, 0, 1.0])  # along the axis
    array([0., 0., 1.])
    """
    x_b, v_b, Omega = _vec(x_b, "x_b"), _vec(v_b, "v_b"), _vec(Omega, "Omega")
    speed_sq = np.sum(Omega * Omega, axis=-1)
    speed = np.sqrt(speed_sq)
    with np.errstate(invalid="ignore", divide="ignore"):
        point = x_b + np.cross(Omega, v_b) / speed_sq[..., None]
        direction = Omega / speed[..., None]
        translation = np.where(
            speed > 0, np.sum(Omega * v_b, axis=-1) / speed, np.linalg.norm(v_b, axis=-1)
        )
    zero = speed == 0
    point = np.where(zero[..., None], np.nan, point)
    direction = np.where(zero[..., None], np.nan, direction)
    return ScrewAxis(point, direction, translation, speed)


@dataclass(frozen=True)
class Poses:
    """A rigid motion sampled at times ``t``: where the body is and how it moves.

    Body point ``i`` with reference offset ``rho0_i`` (its offset from the origin at
    ``t = 0``) is at ``origins[k] + rotations[k] @ rho0_i`` at time ``times[k]``.

    Attributes
    ----------
    times : ndarray, shape (T,)
    origins : ndarray, shape (T, 3)
        ``x_b(t) = x_b0 + v_b t + a_b t^2 / 2``.
    rotations : ndarray, shape (T, 3, 3)
        Orientation ``R(t)``, ``R(0) = I``.
    v_b : ndarray, shape (T, 3)
        ``v_b(t) = v_b0 + a_b t``.
    Omega : ndarray, shape (T, 3)
        ``Omega(t) = Omega0 + dOmega t``.
    a_b, dOmega : ndarray, shape (3,)
    """

    times: np.ndarray
    origins: np.ndarray
    rotations: np.ndarray
    v_b: np.ndarray
    Omega: np.ndarray
    a_b: np.ndarray
    dOmega: np.ndarray

    def positions(self, rho0: ArrayLike) -> np.ndarray:
        """Positions ``(T, N, 3)`` of the body points with reference offsets ``rho0 (N, 3)``."""
        rho0 = np.asarray(rho0, dtype=np.float64)
        return self.origins[:, None, :] + np.einsum("tij,nj->tni", self.rotations, rho0)

    def velocities(self, rho0: ArrayLike) -> np.ndarray:
        """Exact velocities ``(T, N, 3)`` of those points, ``v_b(t) + Omega(t) x rho(t)``."""
        rho0 = np.asarray(rho0, dtype=np.float64)
        rho = np.einsum("tij,nj->tni", self.rotations, rho0)
        return self.v_b[:, None, :] + np.cross(self.Omega[:, None, :], rho)


def rigid_poses(
    times: ArrayLike,
    x_b0: ArrayLike,
    v_b: ArrayLike,
    Omega: ArrayLike,
    a_b: ArrayLike | None = None,
    dOmega: ArrayLike | None = None,
    rtol: float = 1e-12,
) -> Poses:
    """Sample a rigid motion with constant ``a_b`` and ``dOmega/dt`` at ``times``.

    The orientation solves ``dR/dt = [Omega(t)]_x R``, ``R(0) = I``.  When the direction
    of ``Omega`` is constant (``dOmega`` zero or parallel to ``Omega``) this is the
    rotation by ``integral |Omega| dt`` about that axis, computed in closed form
    (:class:`scipy.spatial.transform.Rotation`); otherwise it is integrated with
    :func:`scipy.integrate.solve_ivp` (DOP853, relative tolerance ``rtol``) and
    re-orthonormalised.

    Parameters
    ----------
    times : array_like, shape (T,)
        Sample times (``t = 0`` is the reference instant).
    x_b0, v_b, Omega : array_like, shape (3,)
        Origin, its velocity and the angular velocity at ``t = 0``.
    a_b, dOmega : array_like, shape (3,), optional
        Constant accelerations (zero by default: the paper's Experiment 1).
    rtol : float
        Integration tolerance for the general case.

    Returns
    -------
    Poses

    Examples
    --------
    >>> p = rigid_poses([0.0, 1.0], [0, 0, 0], [1.0, 0, 0], [0, 0, np.pi / 2])
    >>> np.round(p.positions([[1.0, 0, 0]]), 12)[1]  # a quarter turn, shifted by v_b
    array([[1., 1., 0.]])
    """
    t = np.asarray(times, dtype=np.float64).ravel()
    x_b0, v_b, Omega = _vec(x_b0, "x_b0"), _vec(v_b, "v_b"), _vec(Omega, "Omega")
    a_b, dOmega = _vec(a_b, "a_b"), _vec(dOmega, "dOmega")
    origins = x_b0 + v_b * t[:, None] + 0.5 * a_b * t[:, None] ** 2
    v_t = v_b + a_b * t[:, None]
    omega_t = Omega + dOmega * t[:, None]
    scale = max(np.linalg.norm(Omega), np.linalg.norm(dOmega), 1e-300)
    parallel = np.linalg.norm(np.cross(Omega, dOmega)) <= 1e-14 * scale * scale
    if parallel:
        # Omega(t) = s(t) n with a fixed unit n: R(t) = rotation by integral of s about n.
        rotvec = Omega * t[:, None] + 0.5 * dOmega * t[:, None] ** 2
        rotations = Rotation.from_rotvec(rotvec).as_matrix()
    else:
        rotations = _integrate_rotation(t, Omega, dOmega, rtol)
    return Poses(t, origins, rotations, v_t, omega_t, a_b, dOmega)


def _integrate_rotation(
    t: np.ndarray, Omega: np.ndarray, dOmega: np.ndarray, rtol: float
) -> np.ndarray:
    # Imported here: scipy.integrate costs ~0.4 s of imports, and only a changing rotation
    # needs it.
    from scipy.integrate import solve_ivp

    def skew(w: np.ndarray) -> np.ndarray:
        return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])

    def rhs(time: float, flat: np.ndarray) -> np.ndarray:
        return (skew(Omega + dOmega * time) @ flat.reshape(3, 3)).ravel()

    order = np.argsort(t)
    ts = t[order]
    rotations = np.empty((t.size, 3, 3))
    # Integrate forwards and backwards from t = 0, where R = I.
    for mask in (ts >= 0, ts < 0):
        span = ts[mask]
        if span.size == 0:
            continue
        end = span[-1] if span[-1] >= 0 else span[0]
        eval_t = span if end >= 0 else span[::-1]
        if end == 0:
            result = np.tile(np.eye(3).ravel(), (span.size, 1)).T
        else:
            sol = solve_ivp(rhs, (0.0, end), np.eye(3).ravel(), method="DOP853",
                            t_eval=eval_t, rtol=rtol, atol=rtol * 1e-2)
            result = sol.y if end >= 0 else sol.y[:, ::-1]
        rotations[order[mask]] = Rotation.from_matrix(result.T.reshape(-1, 3, 3)).as_matrix()
    return rotations
