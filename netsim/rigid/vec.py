"""``np.cross``, ``np.linalg.norm`` and the finite rows' mean of 3-vectors, column by column: the
same bits.

For arrays of 3-vectors (shape ``(..., 3)``, broadcast against each other) numpy's
``cross`` forms ``a1 b2 - a2 b1``, ``a2 b0 - a0 b2``, ``a0 b1 - a1 b0`` and
``linalg.norm(.., axis=-1)`` ``sqrt((x0 x0 + x1 x1) + x2 x2)``; these do the same products,
sums and differences in the same order (so the same bits, ``tests/rigid/test_vec.py``),
without the axis moves and copies of the general routines (about 3-6x faster at 10^5
vectors), which the rigid network's per-frame estimates and membership test call.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross(a, b)`` for 3-vectors (last axis), the same bits.

    Examples
    --------
    >>> cross3(np.array([0.0, 0.0, 2.0]), np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]))
    array([[ 0.,  2.,  0.],
           [-2.,  0.,  0.]])
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack(np.broadcast_arrays(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2,
                                        a0 * b1 - a1 * b0), axis=-1)


def norm3(x: np.ndarray) -> np.ndarray:
    """``np.linalg.norm(x, axis=-1)`` for real 3-vectors, the same bits.

    Examples
    --------
    >>> norm3(np.array([[3.0, 4.0, 0.0], [1.0, 2.0, 2.0]]))
    array([5., 3.])
    """
    x0, x1, x2 = x[..., 0], x[..., 1], x[..., 2]
    return np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)


def finite_mean3(cols: Sequence[np.ndarray]) -> np.ndarray:
    """The mean of the rows ``(x, y, z)`` of three columns that are finite in all three
    (zeros for none): ``x[np.all(np.isfinite(x), axis=1)].mean(axis=0)`` of their
    ``(N, 3)`` stack, the same bits (that reduction adds the rows one after another, as
    ``cumsum`` does), column by column without the stack: a quarter of its time.

    Examples
    --------
    >>> finite_mean3((np.array([0.0, 2.0, np.nan]), np.array([1.0, 3.0, 0.0]),
    ...               np.zeros(3))).tolist()
    [1.0, 2.0, 0.0]
    """
    ok = np.isfinite(cols[0]) & np.isfinite(cols[1]) & np.isfinite(cols[2])
    n = int(np.count_nonzero(ok))
    if n == 0:
        return np.zeros(3)
    every = n == ok.size
    return np.array([np.cumsum(c if every else c[ok])[-1] for c in cols]) / n
