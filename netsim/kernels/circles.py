"""Compiled great-circle votes of the axis constraints (numba), the twin of numpy.

:func:`netsim.relations.rigid.rotation_axis_from_velocity_differences` (and the great
circle of accelerations) votes, for every record and each of its vectors ``d``, the half
circle of axes ``w . d = 0``: ``k`` samples ``cos(theta_j) e1 + sin(theta_j) e2``, folded
onto ``omega_x >= 0`` (:func:`netsim.rigid.rotation.fold_hemisphere`) and mapped to the
coarse space's chart, the orthographic ``(omega_y, omega_z)`` or the equal-area
``(lambert_y, lambert_z)`` (:func:`netsim.rigid.rotation.omega_to_equal_area`, with
``rim_band`` the unfolded copy of the samples near the fold).  In numpy that is
``(N, k, 3)`` arrays through about thirty passes of memory, 80 % of a step of
``networks/combined_bodies_frozen_fill.yaml`` at 128 x 128.  Here it is one loop over
the samples that keeps every intermediate in registers.  Every value is computed by the
numpy path's operations in its order (IEEE products and sums, the norm's
``(x^2 + y^2) + z^2``, no fused multiply-add), so the votes are the same bits
(``tests/kernels/test_circles.py``).

Imported only when numba is installed (``pip install 'netsim[fast]'``).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _fold_sign(x: float, y: float, z: float) -> float:
    # fold_hemisphere's tie rule: negative when x < 0, or x == 0 and (y < 0, or y == 0
    # and z < 0).
    if x < 0.0 or (x == 0.0 and (y < 0.0 or (y == 0.0 and z < 0.0))):
        return -1.0
    return 1.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _lambert(x: float, y: float, z: float):
    # omega_to_equal_area of one axis (already folded or not): normalised, then
    # sqrt(2 / max(1 + clip(x, -1, 1), 1e-12)) (y, z).
    n = math.sqrt((x * x + y * y) + z * z)
    n = max(n, 1e-300)
    x, y, z = x / n, y / n, z / n
    k = math.sqrt(2.0 / max(1.0 + min(max(x, -1.0), 1.0), 1e-12))
    return y * k, z * k


@numba.njit(cache=True, nogil=True, error_model="numpy")
def circle_chart(e1: np.ndarray, e2: np.ndarray, cos: np.ndarray, sin: np.ndarray,
                 good: np.ndarray, equal_area: bool, rim_band: float, ys: np.ndarray,
                 zs: np.ndarray, ys2: np.ndarray, zs2: np.ndarray) -> None:
    """The chart coordinates of every record's half circle: for record ``i`` (bases
    ``e1[i]``, ``e2[i]``, each (N, 3)) and sample ``j`` the axis ``cos[j] e1 + sin[j] e2``
    folded, then ``ys[i, j], zs[i, j]`` its ``(omega_y, omega_z)`` or, with
    ``equal_area``, its equal-area point; NaN where ``good[i]`` is False.  With
    ``equal_area`` and ``rim_band`` > 0, ``ys2, zs2`` hold the unfolded point of ``-w``
    where the folded ``omega_x < rim_band`` (NaN elsewhere); otherwise they are not
    written.

    Examples
    --------
    The circle perpendicular to z, sampled every 90 degrees, in the orthographic plane:

    >>> import numpy as np
    >>> from netsim.kernels.circles import circle_chart
    >>> e1, e2 = np.array([[0.0, 1.0, 0.0]]), np.array([[-1.0, 0.0, 0.0]])
    >>> th = np.pi * np.arange(2) / 2
    >>> y, z = np.empty((1, 2)), np.empty((1, 2))
    >>> circle_chart(e1, e2, np.cos(th), np.sin(th), np.array([True]), False, 0.0, y, z, y, z)
    >>> (y.round(12) + 0.0).tolist(), (z.round(12) + 0.0).tolist()
    ([[1.0, 0.0]], [[0.0, 0.0]])
    """
    nan = np.nan
    rim = equal_area and rim_band > 0.0
    for i in range(e1.shape[0]):
        if not good[i]:
            for j in range(cos.size):
                ys[i, j] = nan
                zs[i, j] = nan
                if rim:
                    ys2[i, j] = nan
                    zs2[i, j] = nan
            continue
        a0, a1, a2 = e1[i, 0], e1[i, 1], e1[i, 2]
        b0, b1, b2 = e2[i, 0], e2[i, 1], e2[i, 2]
        for j in range(cos.size):
            c, s = cos[j], sin[j]
            x = c * a0 + s * b0
            y = c * a1 + s * b1
            z = c * a2 + s * b2
            sg = _fold_sign(x, y, z)
            x, y, z = x * sg, y * sg, z * sg
            if not equal_area:
                ys[i, j] = y
                zs[i, j] = z
                continue
            # omega_to_equal_area folds again (a no-op on folded axes, kept for the bits).
            sg = _fold_sign(x, y, z)
            p, q = _lambert(x * sg, y * sg, z * sg)
            ys[i, j] = p
            zs[i, j] = q
            if rim:
                if x < rim_band:
                    p, q = _lambert(-x, -y, -z)
                    ys2[i, j] = p
                    zs2[i, j] = q
                else:
                    ys2[i, j] = nan
                    zs2[i, j] = nan
