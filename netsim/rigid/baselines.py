"""Baselines for the six unknowns of (4.6): least squares and RANSAC.

Every record gives three linear equations in ``(v_b, Omega)``:

    ``v = v_b + Omega x rho = v_b - [rho]_x Omega``,  ``rho = x - x_b``,

so ``A = [I_3, -[rho]_x]`` (3 x 6) per record, stacked for all records and solved with
:func:`numpy.linalg.lstsq` (:func:`least_squares_motion`).  Three records in general
position determine the motion (two leave the rotation about the line through them
free), so RANSAC (:func:`ransac_motion`, :func:`skimage.measure.ransac`) samples three.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["RigidMotionModel", "design_matrix", "least_squares_motion", "ransac_motion"]


def _as_records(rho: ArrayLike, v: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    rho = np.asarray(rho, dtype=np.float64).reshape(-1, 3)
    v = np.asarray(v, dtype=np.float64).reshape(-1, 3)
    if rho.shape != v.shape:
        raise ValueError(f"rho and v must have equal shapes (N, 3), got {rho.shape}, {v.shape}")
    return rho, v


def design_matrix(rho: ArrayLike) -> np.ndarray:
    """The ``(3N, 6)`` matrix ``A`` with ``A @ (v_b, Omega) = v_b + Omega x rho``, stacked.

    Examples
    --------
    >>> A = design_matrix([[1.0, 2.0, 3.0]])
    >>> A @ np.array([0, 0, 0, 0, 0, 1.0])      # Omega = z: z x (1, 2, 3) = (-2, 1, 0)
    array([-2.,  1.,  0.])
    """
    rho = np.asarray(rho, dtype=np.float64).reshape(-1, 3)
    n = len(rho)
    x, y, z = rho[:, 0], rho[:, 1], rho[:, 2]
    zero = np.zeros(n)
    # -[rho]_x = [[0, z, -y], [-z, 0, x], [y, -x, 0]]
    skew = np.stack(
        [np.stack([zero, z, -y], -1), np.stack([-z, zero, x], -1), np.stack([y, -x, zero], -1)],
        axis=1,
    )
    identity = np.broadcast_to(np.eye(3), (n, 3, 3))
    return np.concatenate([identity, skew], axis=2).reshape(3 * n, 6)


def least_squares_motion(
    rho: ArrayLike, v: ArrayLike, weights: ArrayLike | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares ``(v_b, Omega)`` of (4.6) over all records (6 unknowns).

    Parameters
    ----------
    rho : array_like, shape (N, 3)
        ``x - x_b``.
    v : array_like, shape (N, 3)
    weights : array_like, shape (N,), optional
        Per-record weights (e.g. confidence); each record's three equations are scaled
        by ``sqrt(weight)``.

    Returns
    -------
    v_b, Omega : ndarray, shape (3,)
    residuals : ndarray, shape (N,)
        ``|v - v_b - Omega x rho|`` per record (unweighted).

    Examples
    --------
    >>> rho = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0], [1.0, 1.0, 1.0]])
    >>> v = np.array([0.5, 0, 0]) + np.cross([0, 0, 2.0], rho)
    >>> v_b, W, r = least_squares_motion(rho, v)
    >>> np.round(v_b, 12) + 0.0, np.round(W, 12) + 0.0
    (array([0.5, 0. , 0. ]), array([0., 0., 2.]))
    """
    rho, v = _as_records(rho, v)
    A = design_matrix(rho)
    b = v.reshape(-1)
    if weights is not None:
        root = np.sqrt(np.repeat(np.asarray(weights, dtype=np.float64).ravel(), 3))
        A, b = A * root[:, None], b * root
    solution, *_ = np.linalg.lstsq(A, b, rcond=None)
    v_b, Omega = solution[:3], solution[3:]
    residuals = np.linalg.norm(v - v_b - np.cross(Omega, rho), axis=-1)
    return v_b, Omega, residuals


class RigidMotionModel:
    """A model of (4.6) for :func:`skimage.measure.ransac`.

    Data are two arrays, ``rho (N, 3)`` and ``v (N, 3)``; residuals are
    ``|v - v_b - Omega x rho|``.  Implements the scikit-image >= 0.26 protocol
    (``from_estimate`` class method, truthy on success) and the older ``estimate``.

    Examples
    --------
    >>> rho = np.eye(3)
    >>> model = RigidMotionModel.from_estimate(rho, np.cross([0, 0, 1.0], rho))
    >>> bool(model), np.round(model.Omega, 12) + 0.0
    (True, array([0., 0., 1.]))
    """

    def __init__(self, v_b: ArrayLike | None = None, Omega: ArrayLike | None = None) -> None:
        self.v_b = np.zeros(3) if v_b is None else np.asarray(v_b, dtype=np.float64)
        self.Omega = np.zeros(3) if Omega is None else np.asarray(Omega, dtype=np.float64)
        self.success = v_b is not None

    def __bool__(self) -> bool:
        return bool(self.success)

    @classmethod
    def from_estimate(cls, rho: np.ndarray, v: np.ndarray) -> RigidMotionModel:
        model = cls()
        model.estimate(rho, v)
        return model

    def estimate(self, rho: np.ndarray, v: np.ndarray) -> bool:
        rho, v = _as_records(rho, v)
        A = design_matrix(rho)
        solution, _, rank, _ = np.linalg.lstsq(A, v.reshape(-1), rcond=None)
        self.success = bool(rank == 6 and np.isfinite(solution).all())
        self.v_b, self.Omega = solution[:3], solution[3:]
        return self.success

    def residuals(self, rho: np.ndarray, v: np.ndarray) -> np.ndarray:
        rho, v = _as_records(rho, v)
        return np.linalg.norm(v - self.v_b - np.cross(self.Omega, rho), axis=-1)


def ransac_motion(
    rho: ArrayLike,
    v: ArrayLike,
    residual_threshold: float,
    max_trials: int = 500,
    rng: np.random.Generator | int | None = None,
    min_samples: int = 3,
    stop_probability: float = 0.999,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RANSAC over (4.6): :func:`skimage.measure.ransac` with :class:`RigidMotionModel`.

    Parameters
    ----------
    rho, v : array_like, shape (N, 3)
    residual_threshold : float
        Inlier bound on ``|v - v_b - Omega x rho|`` (velocity units).
    max_trials : int
        With inlier fraction ``e`` the chance that no sample of 3 is clean after ``k``
        trials is ``(1 - e^3)^k``: 500 trials leave ``2e-29`` at ``e = 1/2`` (1:1 noise)
        and ``1e-5`` at ``e = 1/5`` (4:1).
    rng : Generator or int, optional
    min_samples : int
    stop_probability : float
        Stop once a clean sample has been drawn with this probability given the best
        inlier fraction so far (scikit-image's criterion; its default 1 would always run
        ``max_trials``).  Default 0.999: about 52 trials at 1:1 noise.

    Returns
    -------
    v_b, Omega : ndarray, shape (3,)
        Refit on all inliers of the best sample (scikit-image's final step).
    inliers : ndarray of bool, shape (N,)

    Examples
    --------
    >>> g = np.random.default_rng(0)
    >>> rho = g.normal(size=(40, 3))
    >>> v = np.array([1.0, 0, 0]) + np.cross([0, 0.5, 0], rho)
    >>> v[::2] = g.normal(size=(20, 3))              # half the records are noise
    >>> v_b, W, inl = ransac_motion(rho, v, 1e-6, rng=1)
    >>> np.round(v_b, 9) + 0.0, np.round(W, 9) + 0.0, int(inl.sum())
    (array([1., 0., 0.]), array([0. , 0.5, 0. ]), 20)
    """
    rho, v = _as_records(rho, v)
    # Imported here: skimage.measure costs ~0.9 s of imports (scipy.optimize), which every
    # netsim command would pay through netsim.rigid.
    from skimage.measure import ransac

    model, inliers = ransac(
        (rho, v),
        RigidMotionModel,
        min_samples=min_samples,
        residual_threshold=residual_threshold,
        max_trials=max_trials,
        stop_probability=stop_probability,
        rng=rng,
    )
    if model is None:
        return np.full(3, np.nan), np.full(3, np.nan), np.zeros(len(rho), dtype=bool)
    return model.v_b, model.Omega, np.asarray(inliers, dtype=bool)
