"""When the compiled scatter splits votes between threads: only when the votes outnumber
the accumulator bins ``PARALLEL_PER_BIN`` times (each extra thread zeroes and adds a whole
accumulator), so the line transform of bench/hough.py (2,000 pixels x 180 angles into
727 x 180 bins) stays on one thread, and a 10,683-pixel edge map splits."""

from __future__ import annotations

import numpy as np

import netsim.builder.links.constraint as constraint


def test_few_votes_a_bin_stay_on_one_thread(monkeypatch):
    monkeypatch.setenv("NETSIM_THREADS", "2")
    bins = 727 * 180
    assert constraint._parts((2000, 180), False, True, bins) == [(0, 2000)]
    # 10,683 edge pixels: 14.7 votes a bin, two threads, four row ranges each
    parts = constraint._parts((10683, 180), False, True, bins)
    assert len(parts) == 8 and parts[0][0] == 0 and parts[-1][1] == 10683
    # the threshold itself: PARALLEL_PER_BIN votes a bin
    n = constraint.PARALLEL_PER_BIN * bins // 180
    assert len(constraint._parts((n - 1, 180), False, True, bins)) == 1
    assert len(constraint._parts((n + 1, 180), False, True, bins)) == 8


def test_the_rule_never_splits_weighted_or_repeated_votes(monkeypatch):
    monkeypatch.setenv("NETSIM_THREADS", "4")
    big = (10**6, 100)
    assert constraint._parts(big, True, True, 10) == [(0, 10**6)]
    assert constraint._parts(big, False, False, 10) == [(0, 10**6)]
    parts = constraint._parts(big, False, True, 10)
    assert len(parts) == 16
    assert np.diff([a for a, _ in parts]).min() > 0
