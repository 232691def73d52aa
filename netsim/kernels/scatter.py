"""Compiled scatter-add of constraint votes (numba), the fast twin of the numpy path.

:class:`netsim.builder.links.constraint.ConstraintLinks` turns a relation's points into
bin indices and adds the votes with ``numpy.bincount`` (the reference path).  This module
does the same in one compiled, fused loop per group of votes, as
``skimage.transform.hough_line`` does for lines: each point is computed (from a lazy
:class:`netsim.relations.Outer` without ever holding the ``(N, K)`` array), quantised
with the family's rounding, tolerance delta and anchors, dropped when outside the axes or
not finite, and its weight added into the accumulator in C order.  A source's repeated
bins count once (the first, as the reference's stable sort keeps).  Every bin receives
its votes in the reference's order, so the accumulators are identical bit for bit
(``tests/kernels/test_kernels.py``); a tiled layout (:func:`tileable`: unweighted votes,
sums of ones, exact in any order) takes them sample by sample over a tile of sources
instead, and leaves out the sources that can vote nowhere
(``tests/kernels/test_scatter_tiled.py``).

As Brian2 generates code for its targets, the loop is generated for each
:class:`Layout` (number of axes, how each axis's points vary, which axes delta widens,
weights, repeated bins, rounding) so that every test that does not change from point to
point is decided once, when the kernel is written.  Generated sources are kept in the
user's cache directory (``$NETSIM_CACHE_DIR``, else ``~/.cache/netsim/kernels``) so that
numba's own cache keeps their machine code between sessions.

Imported only when numba is installed (``pip install 'netsim[fast]'``).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

import numba  # noqa: F401  - the fast extra; the import fails cleanly without it

FULL, ROW, COL, OUTER = "full", "row", "col", "outer"  # points (N, K), (1, K), (N, 1), lazy

#: Sources per tile of a tiled kernel: their Outer a-terms and flat indices (2 terms x
#: 8 B + 8 B a source, 24 KiB) stay in the first-level cache while every sample is
#: taken over them.
TILE = 1024


@dataclass(frozen=True)
class Layout:
    """What a generated kernel is specialised for.

    ``kinds[d]``: how axis d's points vary (``FULL``, ``ROW``: the same for every
    source, ``COL``: the same for every sample, ``OUTER``: an :class:`~netsim.relations.Outer`
    of ``terms[d]`` products); ``widen[d]``: delta (!= 1/2) widens votes along axis d;
    ``spread_full[d]``: whether the spread flags of a widened axis vary point to point
    (else they are all true); ``shift[d]``/``scale[d]``: the anchor centre is not 0 /
    the step is not 1 (so the point is shifted / scaled, as in the reference);
    ``tiled``: the votes are taken a tile of :data:`TILE` sources at a time, sample by
    sample within a tile (:func:`tileable` says when that gives the same numbers);
    ``narrow``: the accumulator has fewer than 2^31 bins, so a layout with one bin per
    vote rounds in floating point and holds flat indices in int32 (vectorised, the same
    bins: :func:`_two_pass`); ``ones``: (tiled) the ``OUTER`` axis's first b-term is 1.0
    for every sample, so its product is skipped (``a * 1.0`` is ``a``); ``unit_stride``:
    (tiled) the ``OUTER`` axis is the accumulator's fastest, so the flat index needs no
    product with its stride.
    """

    kinds: tuple[str, ...]
    terms: tuple[int, ...]
    widen: tuple[bool, ...]
    spread_full: tuple[bool, ...]
    shift: tuple[bool, ...]
    scale: tuple[bool, ...]
    weighted: bool
    distinct: bool
    half_away: bool
    check_finite: bool
    tiled: bool = False
    narrow: bool = False
    ones: bool = False
    unit_stride: bool = False


def _quantise(d: int, lay: Layout, p: str, ind: str, i: str, k: str) -> list[str]:
    """Lines computing lo{d}, hi{d} (bin offsets from the anchor) and ok{d} from ``p``."""
    out = [f"{ind}ok{d} = True"]
    if lay.check_finite:
        out += [f"{ind}if not np.isfinite({p}):", f"{ind}    ok{d} = False",
                f"{ind}    {p} = 0.0"]
    q = p
    if lay.shift[d]:
        out.append(f"{ind}q{d} = {p} - c0_{d}")
        q = f"q{d}"
    if lay.scale[d]:
        out.append(f"{ind}q{d} = {q} * istep_{d}")
        q = f"q{d}"

    def rnd(name: str, expr: str) -> list[str]:
        if lay.half_away:  # copysign(0.5, x) + x, truncated: the reference's operations
            # Branch-free: the sign of a line's r changes along it, which a branch on
            # t >= 0 would mispredict half the time.
            return [f"{ind}t = {expr}", f"{ind}{name} = int(t + math.copysign(0.5, t))"]
        return [f"{ind}{name} = int(np.rint({expr}))"]

    if lay.widen[d]:
        if lay.spread_full[d]:
            out.append(f"{ind}if S{d}[{i}, {k}]:")
            out += ["    " + s for s in rnd(f"lo{d}", f"{q} - half") + rnd(f"hi{d}", f"{q} + half")]
            out.append(f"{ind}else:")
            out += ["    " + s for s in rnd(f"lo{d}", q)] + [f"{ind}    hi{d} = lo{d}"]
        else:
            out += rnd(f"lo{d}", f"{q} - half") + rnd(f"hi{d}", f"{q} + half")
    else:
        out += rnd(f"lo{d}", q) + [f"{ind}hi{d} = lo{d}"]
    return out


def _point(d: int, lay: Layout, i: str, k: str) -> str:
    if lay.kinds[d] == OUTER:
        return " + ".join(f"a{d}_{j} * B{d}[{j}, {k}]" for j in range(lay.terms[d]))
    return f"P{d}[{i}, {k}]"


def _modes(lay: Layout) -> list[str]:
    """Per axis, how the kernel handles it: ``rowflat``/``colflat`` (one bin per point,
    the same for every source / sample: its flat-index term, or -1 outside, is computed
    once), ``row``/``col`` (widened, bounds computed once) or ``point`` (per point)."""
    out = []
    for kind, wide in zip(lay.kinds, lay.widen):
        if kind == ROW:
            out.append("row" if wide else "rowflat")
        elif kind == COL:
            out.append("col" if wide else "colflat")
        else:
            out.append("point")
    return out


def _flat_term(d: int, ind: str, name: str) -> list[str]:
    """``name`` = axis d's term of the flat index for bin offset lo{d}, or -1 outside."""
    return [f"{ind}b{d} = lo{d} + i0_{d}",
            f"{ind}{name} = b{d} * cs_{d} if ok{d} and 0 <= b{d} < bins_{d} else -1"]


def source(lay: Layout) -> str:
    """The Python source of the kernel for ``lay`` (compiled by numba).

    Examples
    --------
    One axis of points varying per source and sample, plain rounding, ties away from 0:

    >>> import dataclasses
    >>> from netsim.kernels.scatter import FULL, Layout, source
    >>> lay = Layout(kinds=(FULL,), terms=(0,), widen=(False,), spread_full=(False,),
    ...              shift=(False,), scale=(False,), weighted=False, distinct=True,
    ...              half_away=True, check_finite=False)
    >>> text = source(lay)
    >>> print(text.splitlines()[5])
    def kernel(acc, stamp, stamp_base, n, k_pts, P0, A0, B0, S0, src_weight, ...):
    >>> "int(t + math.copysign(0.5, t))" in text, "np.rint" in text
    (True, False)
    >>> "np.rint" in source(dataclasses.replace(lay, half_away=False))  # ties to even
    True
    """
    nd = len(lay.kinds)
    modes = _modes(lay)
    args = ", ".join(f"P{d}, A{d}, B{d}, S{d}" for d in range(nd))
    L = ["import math", "import numba", "import numpy as np", "",
         "@numba.njit(cache=True, nogil=True, error_model='numpy')",
         f"def kernel(acc, stamp, stamp_base, n, k_pts, {args}, src_weight, vote_weight, "
         "c0, step, i0, bins, cstride, half, width):", "    count = 0"]
    # Per-axis constants as locals: the accumulator's stores cannot then be feared to
    # change them, and they stay in registers.
    for d in range(nd):
        L.append(f"    c0_{d}, step_{d}, i0_{d}, bins_{d}, cs_{d} = c0[{d}], step[{d}], "
                 f"i0[{d}], bins[{d}], cstride[{d}]")
        # The reference's one division per axis (constraint._bin_rows): a product a
        # vote, not a division (a quarter of the rigid network's scatter time).
        L.append(f"    istep_{d} = 1.0 / step_{d}")
    # Axes that are the same for every source are quantised once.
    for d in range(nd):
        if modes[d] not in ("row", "rowflat"):
            continue
        if modes[d] == "rowflat":
            L.append(f"    rf{d} = np.empty(k_pts, np.int64)")
        else:
            L += [f"    lor{d} = np.empty(k_pts, np.int64)",
                  f"    hir{d} = np.empty(k_pts, np.int64)",
                  f"    okr{d} = np.empty(k_pts, np.bool_)"]
        L += ["    for k in range(k_pts):", f"        p{d} = P{d}[0, k]"]
        L += _quantise(d, lay, f"p{d}", "        ", "0", "k")
        if modes[d] == "rowflat":
            L += _flat_term(d, "        ", f"rf{d}[k]")
        else:
            L += [f"        lor{d}[k] = lo{d}", f"        hir{d}[k] = hi{d}",
                  f"        okr{d}[k] = ok{d}"]
    if lay.tiled:
        L += _tiled(lay, modes)
        L.append("    return count")
        return "\n".join(L) + "\n"
    lohi = [d for d in range(nd) if modes[d] in ("row", "col", "point")]
    if not lay.distinct:
        L += [f"    lo_k = np.empty((k_pts, {max(1, nd)}), np.int64)",
              f"    hi_k = np.empty((k_pts, {max(1, nd)}), np.int64)",
              "    fx_k = np.empty(k_pts, np.int64)"]
    if lay.distinct and not any(lay.widen) and modes.count("point") == 1:
        if lay.narrow:  # the fixed terms as floats (-1.0 outside), flat indices in int32
            L.append("    fl = np.empty(k_pts, np.int32)")
            L += [f"    rg{e} = rf{e}.astype(np.float64)" for e in range(nd)
                  if modes[e] == "rowflat"]
        else:
            L.append("    fl = np.empty(k_pts, np.int64)")
    L += ["    for i in range(n):"]
    if not lay.distinct:
        L.append("        tag = stamp_base + i")
    if lay.weighted:
        L.append("        ws = src_weight[i]")
    fixed = []  # names of flat-index terms fixed before the offsets loops
    for d in range(nd):
        if modes[d] in ("col", "colflat"):
            L.append(f"        p{d} = P{d}[i, 0]")
            L += _quantise(d, lay, f"p{d}", "        ", "i", "0")
            if modes[d] == "colflat":
                L += _flat_term(d, "        ", f"cf{d}")
                L += [f"        if cf{d} < 0:", "            continue"]
                fixed.append(f"cf{d}")
            else:
                L += [f"        if not ok{d}:", "            continue"]
        elif modes[d] == "point" and lay.kinds[d] == OUTER:
            L += [f"        a{d}_{j} = A{d}[{j}, i]" for j in range(lay.terms[d])]
    points = [d for d in range(nd) if modes[d] == "point"]
    if lay.distinct and not any(lay.widen) and len(points) == 1:
        L += _two_pass(lay, modes, points[0], fixed)
        L.append("    return count")
        return "\n".join(L) + "\n"
    L.append("        for k in range(k_pts):")
    ind = "            "
    if not lay.distinct:
        L.append(f"{ind}fx_k[k] = -1")
    for d in range(nd):  # the cheap tests first
        if modes[d] == "rowflat":
            L += [f"{ind}f{d} = rf{d}[k]", f"{ind}if f{d} < 0:", f"{ind}    continue"]
            fixed.append(f"f{d}")
        elif modes[d] == "row":
            L += [f"{ind}if not okr{d}[k]:", f"{ind}    continue",
                  f"{ind}lo{d} = lor{d}[k]", f"{ind}hi{d} = hir{d}[k]"]
    for d in range(nd):
        if modes[d] == "point":
            L.append(f"{ind}p{d} = {_point(d, lay, 'i', 'k')}")
            L += _quantise(d, lay, f"p{d}", ind, "i", "k")
            L += [f"{ind}if not ok{d}:", f"{ind}    continue"]
    base = " + ".join(fixed) if fixed else "0"
    if lay.distinct:
        L.append(f"{ind}fx = {base}")
        L += _votes(lay, lohi, ind, store=False)
    else:
        L.append(f"{ind}fx_k[k] = {base}")
        L += [f"{ind}lo_k[k, {d}] = lo{d}\n{ind}hi_k[k, {d}] = hi{d}" for d in lohi]
        # The reference's sequence, combinations slowest, so the first of a source's
        # repeated bins is the one kept.
        L += _votes(lay, lohi, "        ", store=True)
    L.append("    return count")
    return "\n".join(L) + "\n"


def _two_pass(lay: Layout, modes: list[str], d: int, fixed: list[str]) -> list[str]:
    """The inner loop of a layout with one bin per vote and one axis computed per point:
    first every sample's flat index (or -1) without a branch, so that the compiler can
    vectorise the arithmetic (the division by the step above all), then the votes, in
    the same order as the one-pass loop."""
    if lay.narrow:
        return _two_pass_narrow(lay, modes, d, fixed)
    ind = "            "
    L = ["        for k in range(k_pts):"]
    ok = []
    for e in range(len(modes)):
        if modes[e] == "rowflat":
            L.append(f"{ind}f{e} = rf{e}[k]")
            fixed = [*fixed, f"f{e}"]
            ok.append(f"(f{e} >= 0)")
    p = f"p{d}"
    L.append(f"{ind}{p} = {_point(d, lay, 'i', 'k')}")
    if lay.check_finite:
        L += [f"{ind}okf = np.isfinite({p})", f"{ind}{p} = {p} if okf else 0.0"]
        ok.append("okf")
    q = _shift_scale(lay, d, p, ind, L)
    if lay.half_away:
        L += [f"{ind}t = {q}", f"{ind}b{d} = int(t + math.copysign(0.5, t)) + i0_{d}"]
    else:
        L.append(f"{ind}b{d} = int(np.rint({q})) + i0_{d}")
    ok += [f"(b{d} >= 0)", f"(b{d} < bins_{d})"]
    base = " + ".join([*fixed, f"b{d} * cs_{d}"])
    L.append(f"{ind}fl[k] = {base} if {' & '.join(ok)} else -1")
    return L + _add_flats(lay, ind)


def _shift_scale(lay: Layout, d: int, p: str, ind: str, L: list[str]) -> str:
    """Append the lines that take point ``p`` of axis d to bin units (less the anchor's
    centre, divided by the bin width, each where the layout needs it); return the name
    holding the result."""
    q = p
    if lay.shift[d]:
        L.append(f"{ind}q{d} = {q} - c0_{d}")
        q = f"q{d}"
    if lay.scale[d]:
        L.append(f"{ind}q{d} = {q} * istep_{d}")
        q = f"q{d}"
    return q


def _rounded(lay: Layout, d: int, p: str, ind: str) -> list[str]:
    """Lines setting ``u`` to axis d's bin index of point ``p`` as a float, for the
    vectorised loops: the one-pass loop's shift and division, then
    ``trunc(t + copysign(1/2, t))`` (or ``rint``), the whole number ``int(...)`` gives,
    exactly, plus the anchor's index.  NaN and infinities give NaN or infinities, which
    fail every bounds test, as the finiteness test would."""
    L = []
    q = _shift_scale(lay, d, p, ind, L)
    if lay.half_away:
        L += [f"{ind}t = {q}", f"{ind}u = np.trunc(t + math.copysign(0.5, t)) + fi0_{d}"]
    else:
        L.append(f"{ind}u = np.rint({q}) + fi0_{d}")
    return L


def _two_pass_narrow(lay: Layout, modes: list[str], d: int, fixed: list[str]) -> list[str]:
    """:func:`_two_pass` with the bin index computed in floating point (:func:`_rounded`)
    and the flat index, a whole number below 2^31, converted to int32 only once it is
    known inside the axes: no 64-bit conversion, which the vector units lack, so the
    compiler vectorises the first pass.  The same bins, the votes in the same order."""
    ind = "            "
    L = [f"        fi0_{d} = float(i0_{d})", f"        fbins_{d} = float(bins_{d})",
         f"        fcs_{d} = float(cs_{d})",
         f"        fx = float({' + '.join(fixed) if fixed else '0'})",
         "        for k in range(k_pts):"]
    base = "fx"
    ok = []
    for e in range(len(modes)):
        if modes[e] == "rowflat":
            L.append(f"{ind}g{e} = rg{e}[k]")
            base += f" + g{e}"
            ok.append(f"(g{e} >= 0.0)")
    p = f"p{d}"
    L.append(f"{ind}{p} = {_point(d, lay, 'i', 'k')}")
    L += _rounded(lay, d, p, ind)
    ok += ["(u >= 0.0)", f"(u < fbins_{d})"]
    L.append(f"{ind}fl[k] = np.int32({base} + u * fcs_{d}) if {' & '.join(ok)} "
             "else np.int32(-1)")
    return L + _add_flats(lay, ind)


def _add_flats(lay: Layout, ind: str) -> list[str]:
    """The second loop over a source's samples: add each flat bin index ``fl[k]`` that is
    not -1 (a vote outside the space) into the accumulator, and count it."""
    return ["        for k in range(k_pts):",
            f"{ind}flat = fl[k]",
            f"{ind}if flat >= 0:",
            f"{ind}    acc[flat] += ws * vote_weight[i, k]" if lay.weighted
            else f"{ind}    acc[flat] += 1.0",
            f"{ind}    count += 1"]


def tileable(kinds: tuple[str, ...], widen: tuple[bool, ...], weighted: bool,
             distinct: bool, size: int = 0) -> bool:
    """Whether a layout can be taken tile by tile (:attr:`Layout.tiled`) with the
    one-pass loop's numbers: one bin per vote (nothing widened, no repeated bins to
    drop), unweighted (every vote adds 1.0, so a bin's sum is a whole number, exact in any
    order), one axis an :class:`~netsim.relations.Outer` sum and every other the same for
    every source (``ROW``: quantised once per sample), and an accumulator of fewer than
    2^31 bins (flat indices in int32).

    Examples
    --------
    >>> tileable((ROW, OUTER), (False, False), weighted=False, distinct=True)
    True
    >>> tileable((ROW, OUTER), (False, False), weighted=True, distinct=True)
    False
    >>> tileable((FULL, OUTER), (False, False), weighted=False, distinct=True)
    False
    """
    return (distinct and not weighted and not any(widen) and kinds.count(OUTER) == 1
            and all(k in (ROW, OUTER) for k in kinds) and size < 2 ** 31)


def _tiled(lay: Layout, modes: list[str]) -> list[str]:
    """The loops of a tiled layout (:func:`tileable`): for each tile of :data:`TILE`
    sources, the sources that can vote at all, then for each sample k their flat
    indices (or -1), then their votes.

    For one k all votes fall in one hyper-row of the accumulator (the ``ROW`` axes are
    fixed), so when the ``OUTER`` axis is the fastest the adds hit a few cache lines
    instead of one a vote, and the tile's a-terms are read from the first-level cache.
    Each point is the one-pass loop's ``sum_j a_j b_j``, shifted and divided alike; its
    rounding is done in floating point so that the compiler can vectorise it
    (:func:`_rounded`), then the flat index, a whole number below 2^31
    (:func:`tileable`), is converted to int32.  The order of the adds differs from the
    one-pass loop's, which cannot change a sum of ones.

    A source is left out of its tile when no sample can put its point inside the axis:
    the interval of ``sum_j a_j b_j`` over every k (each term between ``a_j min_k b_j``
    and ``a_j max_k b_j``), widened by 10^-12 of the terms' magnitude for rounding and
    by a bin each side, lies outside it (or is NaN: a source with a non-finite a-term
    votes nowhere).  The finer (|Omega|, v_Tk) spaces' lines mostly miss their small
    window: the votes such a source would compute all fail the bounds test.  With a
    non-finite b-term, or a step that is not positive, nothing is left out.

    The votes are counted in int32 bins and the counts added into ``acc`` at the end
    (and whenever one could pass 2^31): sums of ones, the same whole numbers as adding
    1.0 a vote, about 15 % faster (an integer add to a bin hit again soon stalls less)."""
    d = lay.kinds.index(OUTER)
    nt = lay.terms[d]
    fixed = [f"f{e}" for e in range(len(modes)) if modes[e] == "rowflat"]
    L = [f"    fl = np.empty({TILE}, np.int32)",
         # The votes as counts: an integer add where the same bin is hit again soon
         # (a line's neighbours in the tile) waits less than a float add, and the bins
         # are half the size.  Added into acc (whole numbers, exact) before a count
         # could pass 2^31 and at the end.
         "    cnt = np.zeros(acc.size, np.int32)",
         "    pending = 0",
         f"    fi0_{d} = float(i0_{d})", f"    fbins_{d} = float(bins_{d})",
         f"    fcs_{d} = float(cs_{d})",
         f"    qmin = -fi0_{d} - 1.5", f"    qmax = fbins_{d} - fi0_{d} + 0.5",
         f"    wlo = -fi0_{d}", f"    whi = fbins_{d} - fi0_{d}",
         f"    filt = step_{d} > 0.0"]
    for j in range(nt):
        L += [f"    ta{j} = np.empty({TILE})", f"    bmin{j} = np.inf", f"    bmax{j} = -np.inf",
              "    for k in range(k_pts):", f"        b = B{d}[{j}, k]",
              "        if not np.isfinite(b):", "            filt = False",
              f"        bmin{j} = min(bmin{j}, b)", f"        bmax{j} = max(bmax{j}, b)",
              f"    babs{j} = max(abs(bmin{j}), abs(bmax{j}))"]
    L += [f"    for t0 in range(0, n, {TILE}):",
          f"        t1 = min(n, t0 + {TILE})",
          "        m = 0",
          "        for i in range(t0, t1):"]
    ind = "            "
    L += [f"{ind}a{j} = A{d}[{j}, i]" for j in range(nt)]
    lo = " + ".join(f"(a{j} * bmin{j} if a{j} >= 0.0 else a{j} * bmax{j})" for j in range(nt))
    hi = " + ".join(f"(a{j} * bmax{j} if a{j} >= 0.0 else a{j} * bmin{j})" for j in range(nt))
    mag = " + ".join(f"abs(a{j}) * babs{j}" for j in range(nt))
    L += [f"{ind}if filt:",
          f"{ind}    e = 1e-12 * ({mag})",
          f"{ind}    lo = ({lo}) - e",
          f"{ind}    hi = ({hi}) + e"]
    if lay.shift[d]:
        L += [f"{ind}    lo = lo - c0_{d}", f"{ind}    hi = hi - c0_{d}"]
    if lay.scale[d]:
        L += [f"{ind}    lo = lo * istep_{d}", f"{ind}    hi = hi * istep_{d}"]
    L += [f"{ind}    if not (hi >= qmin and lo <= qmax):",
          f"{ind}        continue"]
    L += [f"{ind}ta{j}[m] = a{j}" for j in range(nt)]
    L += [f"{ind}m += 1",
          "        if m == 0:", "            continue",
          "        for k in range(k_pts):"]
    for e in fixed:
        L += [f"{ind}{e} = r{e}[k]", f"{ind}if {e} < 0:", f"{ind}    continue"]
    L.append(f"{ind}fbase = float({' + '.join(fixed) if fixed else '0'})")
    L += [f"{ind}b{d}_{j} = B{d}[{j}, k]" for j in range(nt)]
    # The anchor's index joins the fixed terms once per sample: gbase = fbase + i0 cs
    # and flat = gbase + w cs, w = trunc(t + copysign(1/2, t)), tested against
    # [-i0, bins - i0): whole numbers below 2^31 (2^53 for w inside), so exactly the
    # one-pass loop's u = w + i0 and fbase + u cs (:func:`_rounded`) with one add less
    # a sample; a stride of 1 (``unit_stride``) drops the product too.
    L.append(f"{ind}gbase = fbase + fi0_{d} * fcs_{d}")
    L.append(f"{ind}for i in range(m):")
    ind2 = ind + "    "
    p = f"p{d}"
    # A first b-term of ones (``ones``: the line's intercept) is a_0 itself: x * 1.0 is
    # x for every x, NaN and signed zeros included.
    L.append(f"{ind2}{p} = " + " + ".join(
        f"ta{j}[i]" if j == 0 and lay.ones else f"ta{j}[i] * b{d}_{j}" for j in range(nt)))
    q = _shift_scale(lay, d, p, ind2, L)
    if lay.half_away:
        L += [f"{ind2}t = {q}", f"{ind2}w = np.trunc(t + math.copysign(0.5, t))"]
    else:
        L.append(f"{ind2}w = np.rint({q})")
    flat = "gbase + w" if lay.unit_stride else f"gbase + w * fcs_{d}"
    L += [f"{ind2}ok = (w >= wlo) & (w < whi)",
          f"{ind2}fl[i] = np.int32({flat}) if ok else np.int32(-1)",
          # The votes cast are counted from the counts when they join acc (one add a
          # vote less here).
          f"{ind}for j in range(m):",
          f"{ind2}flat = fl[j]",
          f"{ind2}if flat >= 0:",
          f"{ind2}    cnt[flat] += 1",
          f"{ind}pending += m",
          f"{ind}if pending > {2 ** 31 - 1 - TILE}:",
          f"{ind2}pending = 0",
          f"{ind2}for j in range(acc.size):",
          f"{ind2}    if cnt[j]:",
          f"{ind2}        acc[j] += cnt[j]",
          f"{ind2}        count += cnt[j]",
          f"{ind2}        cnt[j] = 0",
          "    for j in range(acc.size):",
          "        if cnt[j]:",
          "            acc[j] += cnt[j]",
          "            count += cnt[j]"]
    return L


def _votes(lay: Layout, lohi: list[int], ind: str, store: bool) -> list[str]:
    """Loops over the offsets of widened axes (the last fastest) around one vote."""
    L = []
    lo = (lambda d: f"lo_k[k, {d}]") if store else (lambda d: f"lo{d}")
    hi = (lambda d: f"hi_k[k, {d}]") if store else (lambda d: f"hi{d}")
    for d in lohi:
        if lay.widen[d]:
            L += [f"{ind}for o{d} in range(width):"]
            ind += "    "
    if store:
        L += [f"{ind}for k in range(k_pts):", f"{ind}    fx = fx_k[k]",
              f"{ind}    if fx < 0:", f"{ind}        continue"]
        ind += "    "
    L.append(f"{ind}flat = fx")
    for d in lohi:
        idx = f"{lo(d)} + o{d}" if lay.widen[d] else lo(d)
        L += [f"{ind}b{d} = {idx}"]
        if lay.widen[d]:
            L += [f"{ind}if b{d} > {hi(d)}:", f"{ind}    continue"]
        L += [f"{ind}b{d} += i0_{d}", f"{ind}if b{d} < 0 or b{d} >= bins_{d}:",
              f"{ind}    continue", f"{ind}flat += b{d} * cs_{d}"]
    if not lay.distinct:
        L += [f"{ind}if stamp[flat] == tag:", f"{ind}    continue", f"{ind}stamp[flat] = tag"]
    L.append(f"{ind}acc[flat] += ws * vote_weight[i, k]" if lay.weighted
             else f"{ind}acc[flat] += 1.0")
    L.append(f"{ind}count += 1")
    return L


_KERNELS: dict[Layout, object] = {}


def cache_dir() -> Path:
    """Where generated kernel sources (and numba's cache of them) are kept.

    Examples
    --------
    ``$NETSIM_CACHE_DIR`` when it is set, else ``$XDG_CACHE_HOME/netsim`` (else
    ``~/.cache/netsim``), with ``kernels`` appended (``mock.patch.dict`` restores
    ``os.environ`` afterwards):

    >>> import os
    >>> from unittest import mock
    >>> from netsim.kernels.scatter import cache_dir
    >>> with mock.patch.dict(os.environ, {"NETSIM_CACHE_DIR": "/tmp/netsim-example"}):
    ...     print(cache_dir().as_posix())
    /tmp/netsim-example/kernels
    >>> with mock.patch.dict(os.environ, {"XDG_CACHE_HOME": "/tmp/xdg"}):
    ...     _ = os.environ.pop("NETSIM_CACHE_DIR", None)
    ...     print(cache_dir().as_posix())
    /tmp/xdg/netsim/kernels
    """
    env = os.environ.get("NETSIM_CACHE_DIR")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME") or
                                      Path.home() / ".cache") / "netsim"
    return base / "kernels"


def kernel(lay: Layout):
    """The compiled kernel for ``lay``, generated and compiled on first use.

    Examples
    --------
    The kernel is generated once per layout (numba compiles it on its first call).  Its
    pure-Python twin ``py_func`` shows what it does: the points 0.4, 2.6 and 7.0 of one
    source fall in bins 0 and 3 of a 5-bin axis (centres 0..4); 7.0 is outside.

    >>> import numpy as np
    >>> from netsim.kernels.scatter import FULL, Layout, kernel
    >>> lay = Layout(kinds=(FULL,), terms=(0,), widen=(False,), spread_full=(False,),
    ...              shift=(False,), scale=(False,), weighted=False, distinct=True,
    ...              half_away=True, check_finite=False)
    >>> fn = kernel(lay)
    >>> fn is kernel(lay), type(fn).__name__
    (True, 'CPUDispatcher')
    >>> acc, none = np.zeros(5), np.zeros((1, 1))
    >>> fn.py_func(acc, np.empty(0, np.int64), 0, 1, 3, np.array([[0.4, 2.6, 7.0]]),
    ...            none, none, none, np.ones(1), np.ones((1, 3)), np.zeros(1), np.ones(1),
    ...            np.zeros(1, np.int64), np.array([5]), np.array([1]), 0.0, 1)
    2
    >>> acc.tolist()
    [1.0, 0.0, 0.0, 1.0, 0.0]
    """
    fn = _KERNELS.get(lay)
    if fn is not None:
        return fn
    fn = _KERNELS[lay] = load_generated(source(lay), "scatter")
    return fn


def load_generated(text: str, prefix: str, function: str = "kernel"):
    """Compile generated source ``text`` and return its function ``function``.

    The source is written to :func:`cache_dir` (else the temporary folder) under a name
    made of ``prefix`` and its hash, and imported from there, so that numba's
    ``cache=True`` keeps the machine code between sessions; with nowhere to write it is
    compiled from memory, without numba's cache.

    Examples
    --------
    >>> f = load_generated("def kernel(x):\\n    return 2 * x\\n", "example")
    >>> f(21)
    42
    """
    with _GENERATING:  # populations evaluated on several threads may ask at once
        return _load_generated(text, prefix, function)


#: One kernel generated and imported at a time in this process (numba compiles under
#: its own lock; this one keeps two threads from writing one source file).
_GENERATING = threading.RLock()


def _load_generated(text: str, prefix: str, function: str):
    name = prefix + "_" + hashlib.sha1(text.encode()).hexdigest()[:16]
    path = None
    for folder in (cache_dir(), Path(tempfile.gettempdir()) / "netsim-kernels"):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            path = folder / f"{name}.py"
            if not path.exists() or path.read_text() != text:
                tmp = folder / f".{name}.{os.getpid()}.{threading.get_ident()}.tmp"
                tmp.write_text(text)
                os.replace(tmp, path)  # whole or absent, whichever process wins
            break
        except OSError:
            path = None
    if path is None:  # nowhere to write: compile from memory, without numba's cache
        ns: dict = {}
        exec(compile(text.replace("cache=True, ", ""), f"<{name}>", "exec"), ns)  # noqa: S102
        return ns[function]
    modname = f"netsim_kernels_{name}"
    spec = importlib.util.spec_from_file_location(modname, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module  # numba's cache re-imports it by name
    spec.loader.exec_module(module)
    return getattr(module, function)
