"""Recursive filtering (Section 4, Figure 12): which records satisfy (4.6).

Given found parameters ``(x_b, v_b, Omega)``, a record ``(x, v)`` belongs to the body
when its velocity matches the prediction of (4.6):

    ``|v - v_b - Omega x (x - x_b)| <= tolerance * scale``.

The paper gives no tolerance.  Ours is relative (documented default
:data:`DEFAULT_TOLERANCE` = 0.02) to a velocity ``scale`` that needs no labels: by default
the RMS *spread* of the predicted velocities about their mean over the records passed in,
``sqrt(mean |v_pred - mean(v_pred)|^2)`` (floored at ``1e-9`` of the RMS predicted
speed, so that a pure translation still matches to rounding).  The spread, not the
speed, is the right yardstick against noise drawn in the body's velocity range: in the
paper's description (origin at the viewer) the body swings around the viewer and its
RMS speed is 5-10 times its velocity spread, and a speed-relative tolerance of 0.02 let
up to 2 % false positives through in our runs, against none for the spread.

A noise vector drawn uniformly in the body's velocity box then passes with a
probability of roughly the volume of a ball of radius ``0.02 * scale`` over that box
(about ``1e-5``).  Gaussian velocity noise of per-component standard deviation ``sigma``
keeps ``P(chi_3 <= tolerance * scale / sigma)`` of the body's records: for noisy data
raise the tolerance to about ``3.4 sigma / scale`` (99 %), or pass ``scale`` explicitly
(e.g. the RMS point speed, to which the generator's ``velocity_noise`` is relative).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from netsim.rigid.vec import cross3, norm3

__all__ = [
    "DEFAULT_TOLERANCE",
    "consistent",
    "precision_recall",
    "rigid_residuals",
    "velocity_spread",
]

DEFAULT_TOLERANCE = 0.02


def rigid_residuals(
    x: ArrayLike, v: ArrayLike, x_b: ArrayLike, v_b: ArrayLike, Omega: ArrayLike
) -> np.ndarray:
    """``|v - v_b - Omega x (x - x_b)|`` per record, shape ``(...)``.

    Examples
    --------
    >>> rigid_residuals([[1.0, 0, 0]], [[0.0, 2.0, 0.5]], [0, 0, 0], [0, 0, 0], [0, 0, 2.0])
    array([0.5])
    """
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    predicted = np.asarray(v_b, float) + cross3(np.asarray(Omega, float), x - np.asarray(x_b))
    return norm3(v - predicted)


def consistent(
    x: ArrayLike,
    v: ArrayLike,
    x_b: ArrayLike,
    v_b: ArrayLike,
    Omega: ArrayLike,
    tolerance: float = DEFAULT_TOLERANCE,
    scale: float | None = None,
    confidence: ArrayLike | None = None,
) -> np.ndarray:
    """The recursive-filtering mask: records that satisfy (4.6) within the tolerance.

    Parameters
    ----------
    x, v : array_like, shape (..., 3)
        Record positions and velocities (any leading shape, e.g. ``(H, W)``).
    x_b, v_b, Omega : array_like, shape (3,)
        The found parameters.
    tolerance : float
        Relative tolerance (module docstring).
    scale : float, optional
        Velocity scale; default the RMS spread of the predicted velocities over the valid
        records (module docstring).
    confidence : array_like, shape (...), optional
        Records with confidence 0 are never marked and do not enter the scale.

    Returns
    -------
    ndarray of bool, shape (...)

    Examples
    --------
    >>> x = np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    >>> v = np.cross([0, 0, 1.0], x); v[2] = [0.5, 0.5, 0]   # the last is not rigid
    >>> consistent(x, v, [0, 0, 0], [0, 0, 0], [0, 0, 1.0])
    array([ True,  True, False])
    """
    x = np.asarray(x, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    predicted = np.asarray(v_b, float) + cross3(np.asarray(Omega, float), x - np.asarray(x_b))
    residual = norm3(v - predicted)  # np.linalg.norm(..., axis=-1), the same bits
    valid = np.ones(residual.shape, bool) if confidence is None else np.asarray(confidence) > 0
    if scale is None:
        scale = velocity_spread(predicted[valid])
    return valid & (residual <= tolerance * scale)


def velocity_spread(velocities: ArrayLike) -> float:
    """RMS deviation of velocities ``(N, 3)`` from their mean, floored at 1e-9 of the RMS speed.

    The default ``scale`` of :func:`consistent`; 0 for no records.

    Examples
    --------
    >>> velocity_spread([[1.0, 0, 0], [3.0, 0, 0]])
    1.0
    """
    v = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    if not len(v):
        return 0.0
    # ``np.mean(np.sum((v - v.mean(axis=0)) ** 2, axis=-1))`` and the same of ``v * v``,
    # the sums over the three components column by column, ``(s0 + s1) + s2``: the order
    # of add.reduce over a last axis of three (as norm3), so the same bits, without the
    # (N, 3) temporaries and the short-axis reduction (tests/rigid/test_vec.py).
    c = v.mean(axis=0)
    d = [v[:, j] - c[j] for j in range(3)]
    spread = float(np.sqrt(np.mean(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])))
    v0, v1, v2 = v[:, 0], v[:, 1], v[:, 2]
    speed = float(np.sqrt(np.mean(v0 * v0 + v1 * v1 + v2 * v2)))
    return max(spread, 1e-9 * speed)


def precision_recall(
    mask: ArrayLike, labels: ArrayLike, body: int = 0
) -> tuple[float, float]:
    """Precision and recall of a mask against generator labels.

    Precision = marked records that are the body's / marked records; recall = marked
    body records / body records.  Empty denominators give 1.0 (nothing claimed, nothing
    to find).

    Examples
    --------
    >>> precision_recall([True, True, False, True], [0, 0, 0, -1])
    (0.6666666666666666, 0.6666666666666666)
    """
    mask = np.asarray(mask, dtype=bool)
    truth = np.asarray(labels) == body
    hits = np.count_nonzero(mask & truth)
    marked = np.count_nonzero(mask)
    actual = np.count_nonzero(truth)
    return (float(hits / marked) if marked else 1.0), (float(hits / actual) if actual else 1.0)
