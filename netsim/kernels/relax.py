"""Fused Horn-Schunck relaxation (numba): the neighbour average and the update in one pass.

The numpy path computes one relaxation step, (2.16)-(2.17) of Ballard & Kimball, in two
stages: the stencil family (:class:`netsim.builder.links.stencil.FlatSum`) forms the
weighted neighbour average ``(u_ave, v_ave)`` of the flow with the border rule, then the
``horn_schunck`` unit function forms

    P = f_x u_ave + f_y v_ave + f_t,   u <- u_ave - (f_x / D) P,   v <- v_ave - (f_y / D) P.

Each stage streams whole arrays through memory.  The kernel generated here does both for
one pixel before moving to the next, reading the flow once and writing the new flow
once.  It is generated from the stencil's own plan (the order in which FlatSum adds the
offsets, multiplies by the ratio of weights and renormalises by the summed weights
present), and every operation is done in the network's dtype in that order, without
contraction into fused multiply-adds, so the result equals the numpy path's bit for bit
(``tests/kernels/test_relax.py``, random shapes, float32 and float64).

The kernel covers the unmasked stencils whose offsets lie within one unit of the target
(3 x 3, as Horn and Schunck's 1/6, 1/12 average) on two fields; anything else, and a
stencil whose links a mask has cut, stays on the numpy path.  Rows are independent, so
large images are split between threads (``numba.prange``; :func:`netsim.kernels.threads`).

Imported only when numba is installed (``pip install 'netsim[fast]'``).
"""

from __future__ import annotations

import numpy as np

from netsim.kernels.scatter import load_generated

#: Pixels from which the parallel kernel (numba.prange over rows) is used: below, the
#: threads' start and join cost more than they save (and much more on a busy machine).
PARALLEL_MIN = 512 * 512

Plan = tuple[tuple[float | None, tuple[tuple[int, tuple[int, ...]], ...]], ...]


def _term(dr: int, D: tuple[int, ...], f: int, left: bool, right: bool) -> str:
    """FlatSum's z_D at row r + dr for field row variable ``i{f}``: the sum over the
    column offsets of D that exist, in D's order ('ZERO' when none does)."""
    cols = [dc for dc in D if (dc == 0 or (dc < 0 and left) or (dc > 0 and right))]
    if not cols:
        return "ZERO"
    row = "r" if dr == 0 else f"r {'+' if dr > 0 else '-'} {abs(dr)}"
    parts = [f"x[i{f}, {row}, c{'' if dc == 0 else (' + 1' if dc > 0 else ' - 1')}]"
             for dc in cols]
    expr = parts[0]
    for p in parts[1:]:
        expr = f"({expr} + {p})"
    return expr


def _pixel(plan: Plan, up: bool, down: bool, left: bool, right: bool, scale: str,
           ind: str) -> list[str]:
    """Lines computing the new (u, v) at pixel (r, c) for the given neighbour flags."""
    out = []
    for f in (0, 1):
        first = True
        j = 0
        for ratio, keys in plan:
            if ratio is not None:
                j += 1
                if ratio != 1.0:
                    out.append(f"{ind}a{f} = a{f} * ratios[{j}]")
            for dr, D in keys:
                valid = (dr == 0) or (dr < 0 and up) or (dr > 0 and down)
                if first:
                    out.append(f"{ind}a{f} = {_term(dr, D, f, left, right) if valid else 'ZERO'}")
                    first = False
                elif valid:
                    out.append(f"{ind}a{f} = a{f} + {_term(dr, D, f, left, right)}")
        if first:  # an empty plan: FlatSum writes zeros
            out.append(f"{ind}a{f} = ZERO")
        out.append(f"{ind}a{f} = a{f} * {scale}")
    out += [f"{ind}p = fx[r, c] * a0",
            f"{ind}t = fy[r, c] * a1",
            f"{ind}p = p + t",
            f"{ind}p = p + ft[r, c]",
            f"{ind}t = cx[r, c] * p",
            f"{ind}u[r, c] = a0 - t",
            f"{ind}t = cy[r, c] * p",
            f"{ind}v[r, c] = a1 - t"]
    return out


def source(plan: Plan, parallel: bool) -> str:
    """The Python source of the fused kernel for a FlatSum ``plan``.

    Examples
    --------
    The plan of Horn and Schunck's average (FlatSum's for the 1/6, 1/12 weights): the
    four diagonals (weight 1/12) first, the sum times 1/12 : 1/6 = 0.5, then the four edge
    neighbours, and the renormalisation ``s_in`` = (1/6) / (sum of weights present) in the
    interior.  The interior pixel of u (field row i0):

    >>> plan = ((None, ((-1, (-1, 1)), (1, (-1, 1)))),
    ...         (0.5, ((0, (-1, 1)), (-1, (0,)), (1, (0,)))))
    >>> text = source(plan, parallel=False)
    >>> body = text.split("for c in range(1, W - 1):")[1].split("p = ")[0]
    >>> for line in body.strip().splitlines()[:7]:
    ...     print(line.strip())
    a0 = (x[i0, r - 1, c - 1] + x[i0, r - 1, c + 1])
    a0 = a0 + (x[i0, r + 1, c - 1] + x[i0, r + 1, c + 1])
    a0 = a0 * ratios[1]
    a0 = a0 + (x[i0, r, c - 1] + x[i0, r, c + 1])
    a0 = a0 + x[i0, r - 1, c]
    a0 = a0 + x[i0, r + 1, c]
    a0 = a0 * s_in
    """
    deco = ("@numba.njit(cache=True, nogil=True, parallel=True, error_model='numpy')"
            if parallel else "@numba.njit(cache=True, nogil=True, error_model='numpy')")
    loop = "numba.prange(H)" if parallel else "range(H)"
    L = ["import numba", "import numpy as np", "", "", deco,
         "def kernel(x, i0, i1, fx, fy, ft, cx, cy, sid, s_in, ratios, u, v):",
         "    H, W = u.shape",
         "    ZERO = ratios[0]",
         f"    for r in {loop}:",
         "        up = r > 0",
         "        down = r < H - 1"]
    cases = [((True, True), "if up and down:"), ((True, False), "elif up:"),
             ((False, True), "elif down:"), ((False, False), "else:")]
    for (up, down), head in cases:
        ind = " " * 12
        L.append(f"        {head}")
        L.append(f"{ind}if W == 1:")
        L.append(f"{ind}    c = 0")
        L += _pixel(plan, up, down, False, False, "sid[r, c]", ind + "    ")
        L.append(f"{ind}else:")
        L.append(f"{ind}    c = 0")
        L += _pixel(plan, up, down, False, True, "sid[r, c]", ind + "    ")
        L.append(f"{ind}    for c in range(1, W - 1):")
        L += _pixel(plan, up, down, True, True, "s_in" if up and down else "sid[r, c]",
                    ind + "        ")
        L.append(f"{ind}    c = W - 1")
        L += _pixel(plan, up, down, True, False, "sid[r, c]", ind + "    ")
    L.append("")
    return "\n".join(L)


_KERNELS: dict = {}


def kernel(plan: Plan, parallel: bool):
    """The compiled fused kernel for ``plan`` (generated on first use, cached).

    Examples
    --------
    One 3 x 4 flow with Horn and Schunck's weights against the two numpy stages it
    replaces (:class:`~netsim.builder.links.stencil.FlatSum`, then the update):

    >>> import numpy as np
    >>> from netsim.builder.links.stencil import FlatSum
    >>> offsets = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
    >>> weights = [1/6] * 4 + [1/12] * 4
    >>> flat = FlatSum(offsets, weights, (3, 4), 2, np.float64)
    >>> rng = np.random.default_rng(0)
    >>> x = rng.standard_normal((2, 3, 4))
    >>> fx, fy, ft = rng.standard_normal((3, 3, 4))
    >>> d = 0.25 + fx * fx + fy * fy
    >>> den = np.zeros((3, 4))
    >>> for (dr, dc), w in zip(offsets, weights):
    ...     den[max(0, -dr):3 - max(0, dr), max(0, -dc):4 - max(0, dc)] += w
    >>> sid = flat.w_last * (1.0 / den)
    >>> avg = np.empty_like(x)
    >>> _ = flat(x, avg)
    >>> avg *= sid
    >>> p = fx * avg[0] + fy * avg[1] + ft
    >>> u, v = np.empty((3, 4)), np.empty((3, 4))
    >>> run = kernel(flat.plan, parallel=False)
    >>> run(x, 0, 1, fx, fy, ft, fx / d, fy / d, sid, sid[1, 1], ratios(flat.plan, x.dtype),
    ...     u, v)
    >>> bool(np.array_equal(u, avg[0] - (fx / d) * p))
    True
    >>> bool(np.array_equal(v, avg[1] - (fy / d) * p))
    True
    """
    key = (plan, parallel)
    fn = _KERNELS.get(key)
    if fn is None:
        fn = _KERNELS[key] = load_generated(source(plan, parallel), "relax")
    return fn


def ratios(plan: Plan, dtype) -> np.ndarray:
    """The kernel's constants in the network's dtype: 0, then each step's weight ratio
    (as numpy applies a Python float to an array of that dtype).

    Examples
    --------
    >>> ratios(((None, ()), (0.5, ())), np.float32)
    array([0. , 0.5], dtype=float32)
    """
    vals = [0.0] + [1.0 if r is None else r for r, _ in plan[1:]]
    return np.array(vals, dtype)


def fusable(plan: Plan | None, n_fields: int) -> bool:
    """Whether a FlatSum plan is one the fused kernel covers: two fields, every offset
    within one unit of the target.

    Examples
    --------
    >>> fusable(((None, ((-1, (-1, 1)),)),), 2), fusable(((None, ((2, (0,)),)),), 2)
    (True, False)
    """
    if plan is None or n_fields != 2:
        return False
    return all(abs(dr) <= 1 and all(abs(dc) <= 1 for dc in D)
               for _, keys in plan for dr, D in keys)
