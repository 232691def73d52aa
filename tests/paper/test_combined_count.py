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
depth region; 47 min) and ``combined_count_shared.yaml`` (``combined_bodies_shared.yaml``:
members grow only over depth regions they are 20 % of; 33 min) and
``combined_count_signed.yaml`` (``combined_bodies_signed.yaml``: the sense of rotation
that fits the records; 35 min) and ``combined_count_small.yaml``
(``combined_bodies_small.yaml``: bodies found at 1.2 % of the records, not 2 %; 35 min)
whole, so it is slow.
docs/combined.md, "Random scenes" and after, has the numbers (``MEASURED`` below): most
errors are missed bodies, most of them small; the continuous and shared networks have one
phantom each; the signed network meets the line for one and two bodies, the small
network for one, two and three.
(``combined_count_axis.yaml`` is not here: its network finds one body twice, as
measured.)"""

from __future__ import annotations

import pytest
from conftest import ROOT

from netsim.sweep.runner import run_sweep

#: What each sweep measured (2026-12-18; docs/combined.md): per count of bodies (1, 2, 3),
#: the scenes counted right of 20 and the phantoms.  Where a number misses the
#: acceptance, that case is a strict xfail with these numbers: it fails the day it is met.
MEASURED = {
    "combined_count": {"right": (17, 13, 5), "phantoms": (0, 0, 0)},
    "combined_count_sequential": {"right": (18, 12, 6), "phantoms": (0, 0, 0)},
    "combined_count_separate": {"right": (18, 16, 7), "phantoms": (0, 0, 0)},
    "combined_count_continuous": {"right": (20, 17, 14), "phantoms": (0, 1, 0)},
    "combined_count_shared": {"right": (20, 18, 14), "phantoms": (0, 1, 0)},
    "combined_count_signed": {"right": (20, 19, 16), "phantoms": (0, 0, 0)},
    "combined_count_small": {"right": (20, 20, 20), "phantoms": (0, 0, 0)},
}


@pytest.fixture(scope="module", params=list(MEASURED))
def sweep(request, tmp_path_factory):
    res = run_sweep(ROOT / "configs" / "sweeps" / f"{request.param}.yaml",
                    tmp_path_factory.mktemp("count") / "out", workers=2, progress=False)
    assert not res["failed"] and len(res["rows"]) == 60
    return request.param, res["rows"]


def _mine(rows, n):
    mine = [r for r in rows if r["point.n_bodies"] == n]
    assert len(mine) == 20
    # the truth is each scene's own: n bodies, every one on at least 3 % of the image
    assert all(r["n_true"] == n and r["min_visible_px"] >= 0.03 * 128 * 128 for r in mine)
    return mine


def _expect_failure_where_measured(request, name, n, key, met):
    measured = MEASURED[name][key][n - 1]
    if not met(measured):
        request.applymarker(pytest.mark.xfail(
            strict=True, reason=f"measured (2026-12-18): {name}, {n} bodies: {key} "
                                f"{measured} (docs/combined.md)"))


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 2, 3])
def test_no_body_is_found_twice_and_none_is_a_phantom(request, sweep, n):
    # backward masking: a body's records, once claimed, vote for no later body
    name, rows = sweep
    _expect_failure_where_measured(request, name, n, "phantoms", lambda k: k == 0)
    mine = _mine(rows, n)
    assert all(r["n_found"] + r["missed"] == n + r["phantoms"] + r["duplicates"] for r in mine)
    assert sum(r["duplicates"] for r in mine) == 0 and sum(r["phantoms"] for r in mine) == 0


@pytest.mark.slow
@pytest.mark.parametrize("n", [1, 2, 3])
def test_the_body_count_is_right_in_19_of_20_random_scenes(request, sweep, n):
    name, rows = sweep
    _expect_failure_where_measured(request, name, n, "right", lambda k: k >= 19)
    mine = _mine(rows, n)
    assert sum(bool(r["count_ok"]) for r in mine) >= 19
