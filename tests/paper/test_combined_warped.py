"""networks/combined_warped.yaml: the velocity-pairs combined network from its own
Horn-Schunck flow, linearised about a slowly following copy of that flow (warping, issue 10
acceptance line 2; docs/combined.md, "From its own flow").

Slow (128 x 128, 300 steps, minutes each): what holds is asserted (the warped relaxation
lowers the flow error the network computes from, and the axis and the segmentation are far
closer than combined_velocity_pairs.yaml's 24.6 deg and IoU 0.006), and the acceptance as
stated is marked xfail(strict) with the numbers measured, so the day it holds the mark must
go.
"""

from __future__ import annotations

import pytest

import netsim
from netsim.paper.combined import FEEDBACK_OFF, flow_errors, motion_errors, segmentation_iou

ONE = "configs/combined_one_body.yaml"
WARPED = "network=../networks/combined_warped.yaml"
GRAVEL = "stimulus.texture=gravel"   # the richer texture on the box (docs/combined.md)
STEPS = 300


def _runs(extra: list[str]) -> dict:
    r = {}
    for key, more in (("feedback", []), ("no_feedback", [FEEDBACK_OFF])):
        sim = netsim.load(ONE, [WARPED] + extra + more)
        sim.step(STEPS)
        r[key] = dict(flow_errors(sim), iou=segmentation_iou(sim), **motion_errors(sim))
    r["band_change"] = r["feedback"]["band"] / r["no_feedback"]["band"] - 1.0
    r["interior_change"] = r["feedback"]["interior"] / r["no_feedback"]["interior"] - 1.0
    return r


@pytest.fixture(scope="module")
def one_body():
    r = {}
    for key, extra in (("feedback", [WARPED]), ("no_feedback", [WARPED, FEEDBACK_OFF]),
                       ("plain_flow", [FEEDBACK_OFF])):  # combined.yaml: flow without warping
        sim = netsim.load(ONE, extra)
        sim.step(STEPS)
        r[key] = dict(flow_errors(sim), iou=segmentation_iou(sim), **motion_errors(sim))
    r["band_change"] = r["feedback"]["band"] / r["no_feedback"]["band"] - 1.0
    r["interior_change"] = r["feedback"]["interior"] / r["no_feedback"]["interior"] - 1.0
    return r


@pytest.mark.slow
def test_warping_lowers_the_interior_flow_error_the_network_computes_from(one_body):
    # measured: interior 0.324 px plain (lambda 10), 0.20-0.21 px warped (lambda 3)
    assert one_body["no_feedback"]["interior"] <= 0.75 * one_body["plain_flow"]["interior"]


@pytest.mark.slow
def test_the_axis_and_the_segmentation_from_warped_flow(one_body):
    m = one_body["feedback"]
    # measured: axis 11.1 deg (velocity pairs without warping: 24.6), IoU 0.76 (0.006)
    assert m["axis_deg"] <= 15.0
    assert m["iou"] >= 0.6
    # and the feedback does it: without it the static wall's fringe wins (62.8 deg, IoU 0)
    off = one_body["no_feedback"]
    assert off["axis_deg"] >= 30.0 and off["iou"] <= 0.1


ACCEPTANCE_XFAIL = ("measured (docs/combined.md, one_body, 300 steps): axis 11.1 deg, "
                    "|Omega| 10.5 %, v_T 41 % of the RMS point speed, IoU 0.76; band error "
                    "with feedback against without +1.5 % (target -30 %), interior +8.4 % "
                    "(target <= +2 %)")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=ACCEPTANCE_XFAIL)
def test_warped_motion_is_within_the_issue_tolerances(one_body):
    m = one_body["feedback"]
    assert m["axis_deg"] <= 2.0
    assert m["magnitude_rel"] <= 0.03
    assert m["v_T_rel"] <= 0.03
    assert m["iou"] >= 0.9


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=ACCEPTANCE_XFAIL)
def test_warped_feedback_lowers_the_boundary_error_by_30_percent(one_body):
    assert one_body["band_change"] <= -0.30
    assert one_body["interior_change"] <= 0.02
