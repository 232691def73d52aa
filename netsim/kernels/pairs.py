"""Compiled pair terms of the velocity-difference relations (numba), the twin of numpy.

:func:`netsim.relations.rigid.rigid_magnitude_from_velocity_differences` pairs every
record i with a partner p (a seeded permutation of all records) and computes, for
``d = x_i - x_p``, the lever ``w = omega x d``, ``|w|^2`` and the pair's magnitude
``M = (v_i - v_p) . w / |w|^2`` ((2.5) with omega known).  In numpy that is about twenty
passes over the records, each through memory, and seven gathers; here it is one loop
over the records packed in rows (one cache line a partner) that keeps every intermediate
in registers.  Every value
is computed by the numpy path's operations in its order (IEEE products, sums,
differences and one division, no fused multiply-add), so the results are the same bits
(``tests/kernels/test_pairs.py``).

Imported only when numba is installed (``pip install 'netsim[fast]'``).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def pair_terms(xv: np.ndarray, position: np.ndarray, perm: np.ndarray, o0: float,
               o1: float, o2: float, m: np.ndarray, w2: np.ndarray, same: np.ndarray
               ) -> None:
    """For each record ``q = position[i]`` and its partner ``p = perm[q]`` (rows of the
    records ``xv``, ``(N, 6)``: x, y, z, vx, vy, vz): ``w2[i] = |omega x d|^2`` and
    ``m[i] = (v_q - v_p) . (omega x d) / w2[i]``, ``d = x_q - x_p``, and
    ``same[i] = p == q``.  A record's six values in one row: a partner, drawn at random,
    costs one cache line, not six.

    Examples
    --------
    Two records one unit apart along x, turning about z at 0.5 rad per frame:

    >>> import numpy as np
    >>> from netsim.kernels.pairs import pair_terms
    >>> xv = np.array([[0.0, 0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0.5, 0]])
    >>> m, w2, same = np.empty(2), np.empty(2), np.empty(2, np.bool_)
    >>> pair_terms(xv, np.arange(2), np.array([1, 0]), 0.0, 0.0, 1.0, m, w2, same)
    >>> m.tolist(), w2.tolist(), same.tolist()
    ([0.5, 0.5], [1.0, 1.0], [False, False])
    """
    for i in range(position.size):
        q = position[i]
        p = perm[q]
        d0 = xv[q, 0] - xv[p, 0]
        d1 = xv[q, 1] - xv[p, 1]
        d2 = xv[q, 2] - xv[p, 2]
        w0 = o1 * d2 - o2 * d1
        w1 = o2 * d0 - o0 * d2
        wz = o0 * d1 - o1 * d0
        s = w0 * w0 + w1 * w1 + wz * wz
        w2[i] = s
        m[i] = ((xv[q, 3] - xv[p, 3]) * w0 + (xv[q, 4] - xv[p, 4]) * w1
                + (xv[q, 5] - xv[p, 5]) * wz) / s
        same[i] = p == q


@numba.njit(cache=True, nogil=True, error_model="numpy")
def axis_terms(a0: np.ndarray, a1: np.ndarray, a2: np.ndarray, b0: np.ndarray,
               b1: np.ndarray, b2: np.ndarray, omega: np.ndarray, weight: np.ndarray
               ) -> None:
    """:func:`netsim.rigid.rotation.pair_axes` of accelerations ``a = (a0, a1, a2)``,
    ``b = (b0, b1, b2)`` (columns), the same bits: ``omega[i] = a x b / |a x b|`` (zeros
    where ``|a x b| = 0``) and ``weight[i] = |a x b| / (|a| |b|)`` clipped to [0, 1] (0
    where a length vanishes), by ``cross3`` and ``norm3``'s operations in their order.

    Examples
    --------
    >>> import numpy as np
    >>> from netsim.kernels.pairs import axis_terms
    >>> omega, weight = np.empty((1, 3)), np.empty(1)
    >>> axis_terms(np.ones(1), np.zeros(1), np.zeros(1), np.ones(1), np.ones(1),
    ...            np.zeros(1), omega, weight)
    >>> omega.tolist(), round(float(weight[0]), 6)
    ([[0.0, 0.0, 1.0]], 0.707107)
    """
    for i in range(a0.size):
        x0, x1, x2 = a0[i], a1[i], a2[i]
        y0, y1, y2 = b0[i], b1[i], b2[i]
        c0 = x1 * y2 - x2 * y1
        c1 = x2 * y0 - x0 * y2
        c2 = x0 * y1 - x1 * y0
        norm = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        lengths = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2) * np.sqrt(y0 * y0 + y1 * y1 + y2 * y2)
        if norm > 0:
            omega[i, 0] = c0 / norm
            omega[i, 1] = c1 / norm
            omega[i, 2] = c2 / norm
        else:
            omega[i, 0] = 0.0
            omega[i, 1] = 0.0
            omega[i, 2] = 0.0
        w = norm / lengths if norm > 0 and lengths > 0 else 0.0
        if w < 0.0:  # np.clip(w, 0, 1): NaN stays NaN
            w = 0.0
        elif w > 1.0:
            w = 1.0
        weight[i] = w


@numba.njit(cache=True, nogil=True, error_model="numpy")
def folded_plane_votes(omega: np.ndarray, cond: np.ndarray, lo: float, hi: float):
    """The coarse axis space's votes of :func:`~netsim.relations.rigid.
    rotation_axis_from_accelerations`: ``(y, z)`` of each axis folded onto
    ``omega_x >= 0`` (:func:`netsim.rigid.rotation.fold_hemisphere`: times -1 when
    x < 0, or x = 0 and y < 0, or x = y = 0 and z < 0), NaN where its conditioning
    ``cond`` is not in ``(0, inf)`` and ``[lo, hi]``; the numpy path's bits.

    Examples
    --------
    >>> import numpy as np
    >>> from netsim.kernels.pairs import folded_plane_votes
    >>> y, z = folded_plane_votes(np.array([[-0.6, 0.8, 0.0], [0.0, 0.6, 0.8]]),
    ...                           np.array([0.3, 0.0]), 0.0, 0.5)
    >>> y.tolist(), z.tolist()
    ([-0.8, nan], [-0.0, nan])
    """
    n = cond.size
    y = np.empty(n)
    z = np.empty(n)
    for i in range(n):
        c = cond[i]
        if c > 0 and c >= lo and c <= hi:
            a, b, d = omega[i, 0], omega[i, 1], omega[i, 2]
            negative = (a < 0) or (a == 0 and (b < 0 or (b == 0 and d < 0)))
            s = -1.0 if negative else 1.0
            y[i] = b * s
            z[i] = d * s
        else:
            y[i] = np.nan
            z[i] = np.nan
    return y, z


@numba.njit(cache=True, nogil=True, error_model="numpy")
def gated_magnitudes(m: np.ndarray, w2: np.ndarray, same: np.ndarray, floor: float):
    """The spin relation's gate on the pairs' magnitudes ``m``: NaN where the lever
    ``sqrt(w2)`` is not above ``floor`` or a record is paired with itself, and the
    gated values' absolute values (for the one ``numpy.log`` of the signed-log axis):
    ``(gated, |gated|)``, the numpy path's bits.

    Examples
    --------
    >>> import numpy as np
    >>> from netsim.kernels.pairs import gated_magnitudes
    >>> g, a = gated_magnitudes(np.array([-0.5, 0.5, 0.5]), np.array([4.0, 0.01, 4.0]),
    ...                         np.array([False, False, True]), 0.2)
    >>> g.tolist(), a.tolist()
    ([-0.5, nan, nan], [0.5, nan, nan])
    """
    n = m.size
    g = np.empty(n)
    a = np.empty(n)
    for i in range(n):
        if np.sqrt(w2[i]) > floor and not same[i]:
            g[i] = m[i]
            a[i] = abs(m[i])
        else:
            g[i] = np.nan
            a[i] = np.nan
    return g, a


@numba.njit(cache=True, nogil=True, error_model="numpy")
def signed_log_of(m: np.ndarray, log_abs: np.ndarray, out: np.ndarray) -> None:
    """:func:`netsim.relations.rigid.signed_log` of ``m`` given ``log_abs =
    numpy.log(abs(m))`` (numpy's log, so its bits): ``sign(m) max(log|m| + 16, 0)``
    where that is finite, NaN where ``m`` is NaN, else 0; written into ``out``.

    Examples
    --------
    >>> import numpy as np
    >>> from netsim.kernels.pairs import signed_log_of
    >>> m = np.array([0.5, -0.5, 0.0, np.nan])
    >>> out = np.empty(4)
    >>> with np.errstate(divide="ignore"):
    ...     signed_log_of(m, np.log(np.abs(m)), out)
    >>> np.round(out, 4).tolist()
    [15.3069, -15.3069, 0.0, nan]
    """
    for i in range(m.size):
        s = log_abs[i] + 16.0
        if np.isfinite(s):
            x = m[i]
            sign = 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)  # numpy.sign of a number
            out[i] = sign * (s if s > 0.0 else 0.0)
        elif np.isnan(m[i]):
            out[i] = np.nan
        else:
            out[i] = 0.0
