"""Compiled line terms of the (|Omega|, v_Tk) relation (numba), the twin of numpy.

:func:`netsim.relations.rigid.rigid_translation_component` turns each record into the
line ``v_Tk = v_k - |Omega| (omega x rho)_k`` of the (|Omega|, v_Tk) plane, and
:func:`netsim.relations.lines._line_points` splits the lines into those sampled along
|Omega| and those sampled along v_Tk, each with the two terms of its solved coordinate.
In numpy that is about thirty passes over the records (differences, products, the
split, the gathers of the two groups, the divisions); here it is one loop that keeps
every intermediate in registers.  Every value is computed by the numpy path's
operations in its order (IEEE products, sums, differences and divisions, no fused
multiply-add), so the terms are the same bits (``tests/kernels/test_lines.py``), but for
the sign of a NaN (numpy's negation flips it, the compiled one need not): a NaN point
casts no vote, so the votes are the same.

Imported only when numba is installed (``pip install 'netsim[fast]'``).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def translation_line_terms(xi: np.ndarray, xj: np.ndarray, vk: np.ndarray, oi: float,
                           oj: float, wi: float, wj: float, spin: float, scaled: bool,
                           centred: bool, m0: float, v0: float, step_x: float,
                           step_y: float):
    """The two groups of lines ``slope X - Y = -c`` of the records (columns ``xi``,
    ``xj`` of the positions, ``vk`` of the velocities):
    ``(rx, a0x, a1x, ry, a0y, a1y)``, the rows sampled along X (|dY/dX| at most one bin
    a bin) with ``Y = a0x + a1x X`` and the others (finite) with ``X = a0y + a1y Y``.

    ``slope = -(wi (xj - oj) - wj (xi - oi))`` (the k-th component of ``-(omega x rho)``),
    times ``spin`` when ``scaled`` (|Omega| = M* r), the intercept ``vk`` moved by
    ``slope spin`` first when also ``centred``; ``c = -intercept``, and with ``centred``
    ``c - slope m0 + v0`` (offsets around the coarse maximum).  These are the
    operations of :func:`~netsim.relations.rigid.rigid_translation_component` and of
    :func:`~netsim.relations.lines._line_points` with ``ny = -1``.

    Examples
    --------
    Two records on the x axis, omega along z (k = y: i = z, j = x, so ``wi`` = 1): the
    lines v_Ty = v_y - |Omega| x.  The first moves one bin a bin, so it is sampled along
    X (Y = 0.5 - X); the second is steeper and sampled along Y (X = 0.5 - Y / 2):

    >>> import numpy as np
    >>> from netsim.kernels.lines import translation_line_terms
    >>> rx, a0x, a1x, ry, a0y, a1y = translation_line_terms(
    ...     np.zeros(2), np.array([1.0, 2.0]), np.array([0.5, 1.0]), 0.0, 0.0, 1.0, 0.0,
    ...     1.0, False, False, 0.0, 0.0, 1.0, 1.0)
    >>> rx.tolist(), a0x.tolist(), a1x.tolist()
    ([0], [0.5], [-1.0])
    >>> ry.tolist(), a0y.tolist(), a1y.tolist()
    ([1], [0.5], [-0.5])
    """
    n = xi.size
    rx = np.empty(n, np.int64)
    a0x = np.empty(n)
    a1x = np.empty(n)
    ry = np.empty(n, np.int64)
    a0y = np.empty(n)
    a1y = np.empty(n)
    ny = -1.0
    lim = abs(ny) * step_y  # abs(ny) * ay.step, the same for every record
    mx = 0
    my = 0
    for r in range(n):
        rho_i = xi[r] - oi
        rho_j = xj[r] - oj
        slope = -(wi * rho_j - wj * rho_i)
        intercept = vk[r]
        if scaled:
            if centred:
                intercept = intercept + slope * spin
            slope = slope * spin
        c = -intercept
        if centred:
            c = c - slope * m0 + v0
        if abs(slope) * step_x <= lim:
            rx[mx] = r
            a0x[mx] = c / ny
            a1x[mx] = -slope / ny
            mx += 1
        elif np.isfinite(slope):  # ny = -1 is finite
            ry[my] = r
            a0y[my] = c / slope
            a1y[my] = -ny / slope
            my += 1
    return rx[:mx], a0x[:mx], a1x[:mx], ry[:my], a0y[:my], a1y[:my]
