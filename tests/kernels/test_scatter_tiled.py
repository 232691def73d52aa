"""The tiled and narrow scatter kernels give the one-pass kernel's numbers, bit for bit.

:func:`netsim.kernels.scatter.tileable` layouts (unweighted, one bin per vote, one lazy
``Outer`` axis, the others the same for every source) are taken a tile of sources at a
time, sample by sample, rounded in floating point and indexed in int32, and a source
whose point can fall inside the axis for no sample is left out of its tile.  The
one-pass kernel (``tiled=False, narrow=False``) is the one ``tests/kernels/test_kernels.py``
proves equal to the numpy reference; here the others are compared with it on random
votes: lines that cross, graze or miss the axes, ties, NaN and infinite a- and b-terms,
huge values, axes with and without a shift and a step, the computed axis the fastest or
the slowest, more sources than a tile.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

scatter = pytest.importorskip("netsim.kernels.scatter")  # needs numba


def _layout(tiled: bool, narrow: bool, terms: int, shift: bool, scale: bool,
            outer_first: bool, half_away: bool, check_finite: bool, ones: bool = False,
            unit_stride: bool = False):
    kinds = (scatter.OUTER, scatter.ROW) if outer_first else (scatter.ROW, scatter.OUTER)
    tv = (terms, 0) if outer_first else (0, terms)
    return scatter.Layout(kinds, tv, (False, False), (False, False), (shift, shift),
                          (scale, scale), False, True, half_away, check_finite, tiled, narrow,
                          ones, unit_stride)


def _run(lay, n, k, row_pts, a, b, c0, step, i0, bins, outer_first):
    acc = np.zeros(int(np.prod(bins)), np.float64)
    none = np.zeros((1, 1))
    cstride = np.array([bins[1], 1], np.int64)
    row = (row_pts[None, :], none, none, none)
    outer = (none, a, b, none)
    per_axis = (*outer, *row) if outer_first else (*row, *outer)
    count = scatter.kernel(lay)(acc, np.empty(0, np.int64), 0, n, k, *per_axis, np.ones(n),
                                np.ones((1, 1)), c0, step, i0, bins, cstride, 0.0, 1)
    return acc, count


values = st.sampled_from([0.0, -0.0, 0.5, -0.5, 1.5, 2.5, 1e-300, 1e300, np.nan, np.inf,
                          -np.inf])


def _compare(n, k, terms, shift, scale, outer_first, half_away, spread, seed, specials,
             b_special, ones=False):
    rng = np.random.default_rng(seed)
    bins = np.array([int(rng.integers(1, 30)), int(rng.integers(1, 30))], np.int64)
    step = np.array([rng.uniform(0.1, 2.0) if scale else 1.0 for _ in range(2)])
    c0 = np.array([rng.uniform(-1, 1) * step[0] if shift else 0.0,
                   rng.uniform(-1, 1) * step[1] if shift else 0.0])
    i0 = np.array([int(rng.integers(0, b)) for b in bins], np.int64)
    # Lines: most cross the axes, many miss them by far (left out of their tile)
    a = rng.normal(0.0, spread, (terms, n))
    a[:, rng.random(n) < 0.3] *= 1e3
    b = np.stack([np.linspace(-1.0, 1.0, k) if j % 2 else rng.normal(size=k)
                  for j in range(terms)])
    b[0] = np.round(b[0] * 4) / 4  # ties
    if ones:  # a line's intercept: the first b-term 1.0 for every sample
        b[0] = 1.0
    for s in specials:
        a[int(rng.integers(terms)), int(rng.integers(n))] = s
    if b_special is not None:
        b[int(rng.integers(terms)), int(rng.integers(k))] = b_special
    row_pts = rng.uniform(-20, 20, k) * step[1 if outer_first else 0]
    args = (n, k, row_pts, a, b, c0, step, i0, bins, outer_first)
    flags = (terms, shift, scale, outer_first, half_away, True)
    ref, count = _run(_layout(False, False, *flags), *args)
    # The tiled kernel also without the product with a first b-term of ones (when it is
    # all ones: a special value may have landed in it) and with the stride of 1 of the
    # computed axis when it is the fastest.
    fast = (bool(np.all(b[0] == 1.0)), not outer_first)
    for tiled, narrow, skip in ((False, True, (False, False)), (True, True, (False, False)),
                                (True, True, fast)):
        got, got_count = _run(_layout(tiled, narrow, *flags, *skip), *args)
        assert got_count == count, (tiled, narrow, skip)
        assert got.tobytes() == ref.tobytes(), (tiled, narrow, skip)


cases = dict(n=st.sampled_from([1, 3, 1023, 1025, 2500]), k=st.integers(1, 40),
             spread=st.floats(0.01, 100.0), seed=st.integers(0, 2**31),
             specials=st.lists(values, max_size=6), b_special=st.one_of(st.none(), values))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(outer_first=st.booleans(), ones=st.booleans(), **cases)
def test_tiled_and_narrow_kernels_equal_the_one_pass_kernel(outer_first, ones, n, k, spread,
                                                            seed, specials, b_special):
    """The layouts of the benchmarks (two terms, a step; the rigid network's lines with
    the computed axis last and a first b-term of ones, the line transform's first and
    shifted)."""
    _compare(n, k, 2, outer_first, True, outer_first, True, spread, seed, specials,
             b_special, ones)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True)
@given(terms=st.integers(1, 3), shift=st.booleans(), scale=st.booleans(),
       outer_first=st.booleans(), half_away=st.booleans(), ones=st.booleans(), **cases)
def test_tiled_and_narrow_kernels_equal_the_one_pass_kernel_every_layout(
        terms, shift, scale, outer_first, half_away, ones, n, k, spread, seed, specials,
        b_special):
    """Every layout flag (each combination compiles four kernels: slow the first time)."""
    _compare(n, k, terms, shift, scale, outer_first, half_away, spread, seed, specials,
             b_special, ones)


def test_a_tile_leaves_out_only_sources_that_cannot_vote():
    """Sources far outside the axis are left out; one grazing its edge still votes."""
    lay = _layout(True, True, 2, False, True, False, True, False)
    k = 5
    b = np.stack([np.ones(k), np.linspace(-1.0, 1.0, k)])
    bins = np.array([k, 11], np.int64)
    step, i0 = np.array([1.0, 0.5]), np.array([0, 5], np.int64)
    # v = a0 + a1 x: far below, far above, and one inside the axis (v <= 2.75, bins
    # 0..10 of 0.5 about bin 5) only at x = -1 and -0.5 (v = 2.4, 2.7)
    a = np.array([[-100.0, 100.0, 3.0], [0.0, 0.0, 0.6]])
    acc, count = _run(lay, 3, k, np.arange(k, dtype=float), a, b, np.zeros(2), step, i0,
                      bins, False)
    ref, ref_count = _run(_layout(False, False, 2, False, True, False, True, False), 3, k,
                          np.arange(k, dtype=float), a, b, np.zeros(2), step, i0, bins, False)
    assert count == ref_count == 2
    assert acc.tobytes() == ref.tobytes()


def test_tileable():
    o, r, f = scatter.OUTER, scatter.ROW, scatter.FULL
    assert scatter.tileable((r, o), (False, False), False, True, 100)
    assert not scatter.tileable((r, o), (False, True), False, True, 100)  # widened
    assert not scatter.tileable((r, o), (False, False), True, True, 100)  # weighted
    assert not scatter.tileable((r, o), (False, False), False, False, 100)  # repeats
    assert not scatter.tileable((f, o), (False, False), False, True, 100)
    assert not scatter.tileable((o, o), (False, False), False, True, 100)
    assert not scatter.tileable((r, o), (False, False), False, True, 2**31)


def test_tiled_counts_are_flushed_into_the_accumulator_before_they_could_overflow():
    """The tiled kernel counts votes in int32 bins and adds them into the float64
    accumulator at the end, and whenever the votes since the last flush could pass 2^31:
    with that limit lowered to a few votes (the generated source edited, flushing after
    almost every sample) the accumulator and the count are the one-pass kernel's, into an
    accumulator that already holds whole numbers (a flush that left its counts behind
    fails here)."""
    lay = _layout(True, True, 2, True, True, False, True, True)
    text = scatter.source(lay)
    limit = f"if pending > {2 ** 31 - 1 - scatter.TILE}:"
    assert limit in text
    small = scatter.load_generated(text.replace(limit, "if pending > 3:"), "test_flush")
    rng = np.random.default_rng(5)
    n, k, bins = 2500, 17, np.array([9, 23], np.int64)
    a = rng.normal(0.0, 5.0, (2, n))
    b = np.stack([np.ones(k), np.linspace(-1.0, 1.0, k)])
    row_pts = rng.uniform(-6, 6, k)
    c0, step, i0 = np.array([0.3, -0.2]), np.array([1.0, 0.7]), np.array([4, 11], np.int64)
    none = np.zeros((1, 1))
    args = (np.empty(0, np.int64), 0, n, k, row_pts[None, :], none, none, none, none, a, b,
            none, np.ones(n), np.ones((1, 1)), c0, step, i0, bins,
            np.array([bins[1], 1], np.int64), 0.0, 1)
    start = rng.integers(0, 5, int(np.prod(bins))).astype(np.float64)
    ref, got = start.copy(), start.copy()
    one_pass = scatter.kernel(_layout(False, False, 2, True, True, False, True, True))
    count = one_pass(ref, *args)
    assert small(got, *args) == count > 1000
    assert got.tobytes() == ref.tobytes()
