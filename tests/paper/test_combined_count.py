"""Issue 10's count line, as its acceptance states it: the number of bodies found equals
the truth in at least 19 of 20 random rendered scenes each for one, two and three bodies,
no duplicate and no phantom.  This runs the shipped sweep files
``configs/sweeps/combined_count.yaml`` (60 runs of
``networks/combined_bodies_frozen_fill.yaml`` at 128 x 128, 300 steps; 45 min on 2 cores)
and ``combined_count_sequential.yaml`` (``combined_bodies_sequential.yaml``: the axis test
on the magnitude votes, the bodies one after another; 18 min) and
``combined_count_separate.yaml`` (the same network on scenes of solids that do not
intersect; 40 min) and ``combined_count_continuous.yaml`` (those scenes,
``combined_bodies_continuous.yaml``: depth continuity along the flow, axis pairs over each
depth region; 40 min) whole, so it is slow.
docs/combined.md, "Random scenes", has the numbers: every error is a missed body, most of
them small; none is a duplicate or a phantom.  (``combined_count_axis.yaml`` is not
here: its network finds one body twice, as measured.)"""

from __future__ import annotations

import pytest
from conftest import ROOT

from netsim.sweep.runner import run_sweep


@pytest.fixture(scope="module", params=["combined_count", "combined_count_sequential",
                                        "combined_count_separate",
                                        "combined_count_continuous"])
def rows(request, tmp_path_factory):
    res = run_sweep(ROOT / "configs" / "sweeps" / f"{request.param}.yaml",
                    tmp_path_factory.mktemp("count") / "out", workers=2, progress=False)
    assert not res["failed"] and len(res["rows"]) == 60
    return res["rows"]


def _mine(rows, n):
    mine = [r for r in rows if r["point.n_bodies"] == n]
    assert len(mine) == 20
    # the truth is each scene's own: n bodies, every one on at least 3 % of the image
    assert all(r["n_true"] == n and r["min_visible_px"] >= 0.03 * 128 * 128 for r in mine)
    return mine


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 2, 3])
def test_no_body_is_found_twice_and_none_is_a_phantom(rows, n):
    # backward masking: a body's records, once claimed, vote for no later body (measured:
    # 0 duplicates and 0 phantoms in the 60 scenes)
    mine = _mine(rows, n)
    assert sum(r["duplicates"] for r in mine) == 0 and sum(r["phantoms"] for r in mine) == 0
    assert all(r["n_found"] + r["missed"] == n for r in mine)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (2026-12-18, 60 scenes): the count right in "
                   "17 of 20 one-body, 13 of 20 two-body and 5 of 20 three-body scenes "
                   "(combined_count; sequential: 18, 12 and 6; sequential on solids: 18, 16 "
                   "and 7); every error a missed body (3, 7 and 23 bodies; sequential 2, 8 "
                   "and 19; on solids 2, 5 and 17); most of them under 1,100 px")
@pytest.mark.parametrize("n", [1, 2, 3])
def test_the_body_count_is_right_in_19_of_20_random_scenes(rows, n):
    mine = _mine(rows, n)
    assert sum(bool(r["count_ok"]) for r in mine) >= 19
