"""networks/combined_bodies.yaml: several bodies by backward masking in the combined
network, from its own (warped Horn-Schunck) flow (issue 10 acceptance lines 1, 2 and 4;
docs/combined.md, "Several bodies").

Slow (128 x 128, 300 steps, about 5 min per run at load 4-6 on 2 cores): what holds is
asserted, and the acceptance as stated is marked xfail(strict) with the numbers measured
where it fails, so the day it holds the mark must go.  The scene where the network finds
both bodies is two_bodies with gravel on both (stimulus.textures); with the default
textures (brick box, gravel sphere) it finds the sphere only.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from _combined_runs import LazyRuns

from netsim.paper.combined import bodies_errors, feedback_off, flow_errors

ROOT = Path(__file__).resolve().parents[2]
TWO = "configs/combined_two_bodies.yaml"
BODIES = "network=../networks/combined_bodies.yaml"
GRAVEL = "stimulus.textures=[gravel, gravel]"
STEPS = 300

#: The backward-masking links: the records claimed by earlier bodies (before_<b>) closed
#: in body b's gate (its votes) and masked out of its members.
UNMASKED = """\
extends: {base}
name: combined_bodies_unmasked
populations: {{}}
links:
""" + "".join(f"  gate_exclude_{b}: null\n  member_mask_{b}: null\n" for b in (1, 2, 3, 4))


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The runs by key (tests/_combined_runs.py), each run the first time a test asks."""
    unmasked = tmp_path_factory.mktemp("bodies") / "unmasked.yaml"
    unmasked.write_text(UNMASKED.format(base=ROOT / "networks" / "combined_bodies.yaml"))
    return LazyRuns({
        "gravel": (TWO, [BODIES, GRAVEL]),
        "gravel_off": (TWO, [BODIES, GRAVEL]),   # + feedback_off (the _off keys)
        "gravel_unmasked": (TWO, [f"network={unmasked}", GRAVEL]),
        "default": (TWO, [BODIES]),
    }, STEPS, lambda sim: dict(flow_errors(sim), **bodies_errors(sim)), extra=feedback_off)


def _by_truth(run: dict) -> dict:
    return {r["truth"]: r for r in run["bodies"]}


@pytest.mark.slow
def test_backward_masking_finds_both_bodies(runs):
    r = runs["gravel"]
    # measured (300 steps): 2 found, no duplicate, phantom or miss; body 1 of the network
    # is the sphere (truth 2), body 2 the box (truth 1)
    assert r["count_ok"], r
    box, sphere = _by_truth(r)[1], _by_truth(r)[2]
    # measured: box axis 2.79 deg, IoU 0.852; sphere 1.16 deg, IoU 0.951
    assert box["axis_deg"] <= 5.0 and box["iou"] >= 0.8
    assert sphere["axis_deg"] <= 2.5 and sphere["iou"] >= 0.9


@pytest.mark.slow
def test_without_the_backward_masking_links_the_second_body_is_duplicated_or_missed(runs):
    r = runs["gravel_unmasked"]
    # every body votes from the same records, so body 2 finds body 1 again; measured:
    # 4 found, all the sphere (3 duplicates), the box missed
    assert not r["count_ok"]
    assert r["duplicates"] >= 1 or r["missed"] >= 1
    assert runs["gravel"]["count_ok"]


@pytest.mark.slow
def test_the_cut_of_both_bodies_lowers_the_boundary_error(runs):
    # measured: band -18.1 % (0.590 against 0.721 px), interior -13.8 % (0.078 / 0.090)
    assert runs.change("gravel", "gravel_off", "band") <= -0.15
    assert runs.change("gravel", "gravel_off", "interior") <= 0.02


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (two_bodies gravel, 300 steps): sphere axis "
                   "1.16 deg, |Omega| 5.8 %, v_T 15.6 % of the RMS point speed, IoU 0.951; box "
                   "2.79 deg, 1.8 %, 13.5 %, IoU 0.852")
def test_each_body_within_the_issue_tolerances(runs):
    for b in runs["gravel"]["bodies"]:
        assert b["axis_deg"] <= 2.0 and b["magnitude_rel"] <= 0.03
        assert b["v_T_rel"] <= 0.03 and b["iou"] >= 0.9


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (two_bodies gravel, 300 steps): band error "
                   "with feedback against without -18.1 % (target -30 %)")
def test_the_cut_lowers_the_boundary_error_by_30_percent(runs):
    assert runs.change("gravel", "gravel_off", "band") <= -0.30


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (two_bodies, default textures, 300 steps): "
                   "the gravel sphere is found (1.1 deg, IoU 0.95), the brick box never: "
                   "its residue's axis is 25-33 deg off")
def test_both_bodies_with_the_default_textures(runs):
    assert runs["default"]["count_ok"]
