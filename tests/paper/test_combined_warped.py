"""networks/combined_warped.yaml: the velocity-pairs combined network from its own
Horn-Schunck flow, linearised about a slowly following copy of that flow (warping), with
rim-weighted axis votes and the smoothing cut at the members grown over continuous depth
(issue 10 acceptance lines 1 and 2; docs/combined.md, "From its own flow").

Slow (128 x 128, 300 steps, minutes each; a feedback-off run, where every record votes, is
the slowest): what holds is asserted, and the acceptance as stated is marked
xfail(strict) with the numbers measured where it fails, so the day it holds the mark must
go.  Two textures on one_body's box: the default brick (nearly flat faces at this scale,
median brightness gradient 1.8 grey levels per px) and gravel (7.6; stimulus.texture).
"""

from __future__ import annotations

import pytest
from _combined_runs import LazyRuns

from netsim.paper.combined import FEEDBACK_OFF, flow_errors, motion_errors, segmentation_iou

ONE = "configs/combined_one_body.yaml"
WARPED = "network=../networks/combined_warped.yaml"
GRAVEL = "stimulus.texture=gravel"
STEPS = 300


#: The runs by key (tests/_combined_runs.py): each run the first time a test asks for it.
RUNS = {"feedback": (ONE, [WARPED]), "no_feedback": (ONE, [WARPED, FEEDBACK_OFF]),
        "plain_flow": (ONE, [FEEDBACK_OFF]),           # combined.yaml: flow without warping
        "gravel": (ONE, [WARPED, GRAVEL]),
        "gravel_no_feedback": (ONE, [WARPED, GRAVEL, FEEDBACK_OFF])}


def _score(sim) -> dict:
    return dict(flow_errors(sim), iou=segmentation_iou(sim), **motion_errors(sim))


@pytest.fixture(scope="module")
def one_body():
    return LazyRuns(RUNS, STEPS, _score)


@pytest.mark.slow
def test_warping_lowers_the_interior_flow_error_the_network_computes_from(one_body):
    # measured: interior 0.324 px plain (lambda 10), 0.19 px warped (lambda 3)
    assert one_body["no_feedback"]["interior"] <= 0.75 * one_body["plain_flow"]["interior"]


@pytest.mark.slow
def test_the_axis_and_the_segmentation_from_warped_flow(one_body):
    m = one_body["feedback"]
    # measured: axis 9.2 deg (velocity pairs without warping: 24.6), IoU 0.855 (0.006)
    assert m["axis_deg"] <= 12.0
    assert m["iou"] >= 0.75
    # and the feedback does it: without it the static wall's fringe wins (67 deg, IoU 0)
    off = one_body["no_feedback"]
    assert off["axis_deg"] >= 30.0 and off["iou"] <= 0.1


@pytest.mark.slow
def test_the_grown_cut_lowers_the_boundary_error(one_body):
    # measured: band -16.4 % (0.609 against 0.729 px), interior -6.8 %; the members' own
    # cut (before segment) gave +0.3 % and +10 %
    assert one_body.change("feedback", "no_feedback", "band") <= -0.10
    assert one_body.change("feedback", "no_feedback", "interior") <= 0.02


@pytest.mark.slow
def test_gravel_texture_axis_magnitude_and_segmentation(one_body):
    m = one_body["gravel"]
    # measured: axis 1.39 deg, |Omega| 1.0 %, IoU 0.942 (v_T 7.3 %: the xfail below)
    assert m["axis_deg"] <= 2.0
    assert m["magnitude_rel"] <= 0.03
    assert m["iou"] >= 0.9


@pytest.mark.slow
def test_gravel_texture_grown_cut_lowers_both_errors(one_body):
    # measured: band -19.8 % (0.552 against 0.688 px), interior -15.4 %
    assert one_body.change("gravel", "gravel_no_feedback", "band") <= -0.12
    assert one_body.change("gravel", "gravel_no_feedback", "interior") <= 0.02


BRICK_XFAIL = ("measured (docs/combined.md, one_body brick, 300 steps): axis 9.2 deg, "
               "|Omega| 1.3 %, v_T 9.5 % of the RMS point speed, IoU 0.855")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=BRICK_XFAIL)
def test_warped_motion_is_within_the_issue_tolerances(one_body):
    m = one_body["feedback"]
    assert m["axis_deg"] <= 2.0
    assert m["magnitude_rel"] <= 0.03
    assert m["v_T_rel"] <= 0.03
    assert m["iou"] >= 0.9


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (one_body gravel, 300 steps): v_T 7.3 % of "
                   "the RMS point speed (v_T at the viewer's origin, 4 units away: the 1.4 "
                   "deg axis error alone moves it by about 7 %)")
def test_gravel_v_T_is_within_the_issue_tolerance(one_body):
    assert one_body["gravel"]["v_T_rel"] <= 0.03


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (one_body, 300 steps): band error with "
                   "feedback against without -16.4 % brick, -19.8 % gravel (target -30 %; the "
                   "oracle cut on the true labels gives -17.5 % on brick)")
def test_warped_feedback_lowers_the_boundary_error_by_30_percent(one_body):
    assert one_body.change("feedback", "no_feedback", "band") <= -0.30
    assert one_body.change("gravel", "gravel_no_feedback", "band") <= -0.30
