"""Compiled terms of recursive filtering's test (numba), the twin of numpy.

:func:`netsim.relations.rigid.rigid_membership` predicts every record's velocity from
the found motion, ``v_T + Omega x rho`` ((4.6) with the origin at ``origin0``), takes the
tolerance's scale from the predicted velocities (their RMS spread about their mean,
:func:`netsim.rigid.filtering.velocity_spread`) and marks the records whose velocity is
within it (:func:`netsim.rigid.filtering.consistent`).  In numpy that is the (N, 3)
stacks, two cross products and their sums, a mean over rows and the residuals' norms:
about forty passes over the records.  Here the per-record terms are one loop each; the
means over all records stay numpy's (its pairwise sums), so the scale and the marks are
the same bits (``tests/kernels/test_membership.py``).

Imported only when numba is installed (``pip install 'netsim[fast]'``).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def spread_terms(x0: np.ndarray, x1: np.ndarray, x2: np.ndarray, origin0: np.ndarray,
                 Omega: np.ndarray, v_T: np.ndarray):
    """For the records' positions (columns ``x0, x1, x2``): ``(dev, sq)``, the squared
    deviation of each predicted velocity ``p = v_T + Omega x (x - origin0)`` from the
    predicted velocities' mean and the squared length of each, the terms whose means
    give :func:`~netsim.rigid.filtering.velocity_spread` and the RMS speed of ``p``.

    The operations are those of ``rigid_velocity(x - origin0, 0, v_T, Omega)`` (``cross3``'s
    products and differences, ``v_T`` added), its ``mean(axis=0)`` (the rows added one
    after another, then divided by their number) and the sums of the three squared
    components in their order.

    Examples
    --------
    Two records turning about z at 1 rad per frame, at x = 1 and x = 3: predicted (0, 1, 0)
    and (0, 3, 0), their mean (0, 2, 0):

    >>> import numpy as np
    >>> from netsim.kernels.membership import spread_terms
    >>> dev, sq = spread_terms(np.array([1.0, 3.0]), np.zeros(2), np.zeros(2), np.zeros(3),
    ...                        np.array([0.0, 0.0, 1.0]), np.zeros(3))
    >>> dev.tolist(), sq.tolist()
    ([1.0, 1.0], [1.0, 9.0])
    """
    n = x0.size
    p0 = np.empty(n)
    p1 = np.empty(n)
    p2 = np.empty(n)
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    sq = np.empty(n)
    for r in range(n):
        a0, a1, a2 = _predicted(x0[r], x1[r], x2[r], origin0, Omega, v_T)
        p0[r] = a0
        p1[r] = a1
        p2[r] = a2
        s0 += a0
        s1 += a1
        s2 += a2
        sq[r] = a0 * a0 + a1 * a1 + a2 * a2
    c0, c1, c2 = s0 / n, s1 / n, s2 / n
    dev = np.empty(n)
    for r in range(n):
        d0 = p0[r] - c0
        d1 = p1[r] - c1
        d2 = p2[r] - c2
        dev[r] = d0 * d0 + d1 * d1 + d2 * d2
    return dev, sq


@numba.njit(cache=True, nogil=True, error_model="numpy")
def member_index(x0: np.ndarray, x1: np.ndarray, x2: np.ndarray, v0: np.ndarray,
                 v1: np.ndarray, v2: np.ndarray, index: np.ndarray, origin0: np.ndarray,
                 Omega: np.ndarray, v_T: np.ndarray, scale: float) -> np.ndarray:
    """Each record's ``index`` (as a float) where its velocity is within ``scale`` of
    the predicted ``v_T + Omega x (x - origin0)`` (``|v - p| <= scale``, the norm's
    squares summed in their order), else NaN: ``consistent``'s mask on the record
    indices.

    Examples
    --------
    >>> import numpy as np
    >>> from netsim.kernels.membership import member_index
    >>> member_index(np.array([1.0, 1.0]), np.zeros(2), np.zeros(2), np.zeros(2),
    ...              np.array([1.0, 2.0]), np.zeros(2), np.array([4, 7]), np.zeros(3),
    ...              np.array([0.0, 0.0, 1.0]), np.zeros(3), 0.5).tolist()
    [4.0, nan]
    """
    n = x0.size
    out = np.empty(n)
    for r in range(n):
        a0, a1, a2 = _predicted(x0[r], x1[r], x2[r], origin0, Omega, v_T)
        e0 = v0[r] - a0
        e1 = v1[r] - a1
        e2 = v2[r] - a2
        residual = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        out[r] = float(index[r]) if residual <= scale else np.nan
    return out


@numba.njit(inline="always", error_model="numpy")
def _predicted(x0: float, x1: float, x2: float, origin0: np.ndarray, Omega: np.ndarray,
               v_T: np.ndarray):
    """``v_T + cross3(Omega, (x - origin0) - 0)``, component by component."""
    r0 = (x0 - origin0[0]) - 0.0
    r1 = (x1 - origin0[1]) - 0.0
    r2 = (x2 - origin0[2]) - 0.0
    return (v_T[0] + (Omega[1] * r2 - Omega[2] * r1),
            v_T[1] + (Omega[2] * r0 - Omega[0] * r2),
            v_T[2] + (Omega[0] * r1 - Omega[1] * r0))


@numba.njit(cache=True, nogil=True, error_model="numpy")
def finite_mean3(x0: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """:func:`netsim.rigid.vec.finite_mean3` of three columns, the same bits: the mean
    of the rows finite in all three, each column's kept values added one after another
    from the first (as ``numpy.cumsum``), divided by their number (zeros for none).  The
    records' centroid, which the rigid network's estimate and its centroid-origin spaces
    take every frame, without cumsum's output array.

    Examples
    --------
    >>> import numpy as np
    >>> from netsim.kernels.membership import finite_mean3
    >>> finite_mean3(np.array([0.0, 2.0, np.nan]), np.array([1.0, 3.0, 0.0]),
    ...              np.zeros(3)).tolist()
    [1.0, 2.0, 0.0]
    """
    out = np.zeros(3)
    n = 0
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    for r in range(x0.size):
        a0, a1, a2 = x0[r], x1[r], x2[r]
        if np.isfinite(a0) and np.isfinite(a1) and np.isfinite(a2):
            if n == 0:  # cumsum starts from the first value itself (-0.0 stays -0.0)
                s0, s1, s2 = a0, a1, a2
            else:
                s0 += a0
                s1 += a1
                s2 += a2
            n += 1
    if n:
        out[0], out[1], out[2] = s0 / n, s1 / n, s2 / n
    return out
