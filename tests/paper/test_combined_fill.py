"""networks/combined_fill.yaml and combined_bodies_fill.yaml: filling-in at the cut
(beyond the paper, docs/combined.md "Filling in at the cut").  The records within reach px
of the smoothing cut send no brightness constraint (a mask on the grad links, driven by the
``edge`` population's state), so Horn-Schunck fills their flow in from their own side.

Fast: on a 32 x 32 scene the mask follows the network state step by step, and with the
feedback off nothing is masked (combined_warped's flow, bit for bit).  Slow (128 x 128, 300
steps): issue 10's acceptance line 1 on one_body.
"""

from __future__ import annotations

import numpy as np
import pytest
from _combined_runs import LazyRuns

import netsim
from netsim.builder.units.marks import label_boundary
from netsim.paper.combined import (
    FEEDBACK_OFF,
    SMALL,
    SMALL_BODIES,
    bodies_errors,
    feedback_off,
    flow_errors,
    motion_errors,
)

ONE = "configs/combined_one_body.yaml"
TWO = "configs/combined_two_bodies.yaml"
FILL = "network=../networks/combined_fill.yaml"
WARPED = "network=../networks/combined_warped.yaml"


def test_the_mask_follows_the_edge_units_and_the_cut():
    """Each step the grad0 links of exactly the records edge marked in the step before
    are disabled, and edge marks the records within reach of a change of the segment's
    marks of the step before that: the mask is network state, not Python."""
    sim = netsim.load(ONE, SMALL + [FILL])
    reach = int(sim.model.populations["edge"].params["reach"])
    grad0 = sim.model.links["grad0"]
    prev_edge = prev_seg = None
    masked_steps = 0
    for _ in range(60):
        sim.step()
        edge = sim["edge"].field("output") >= 0.5
        seg = sim["segment"].field("output")
        if prev_edge is not None:
            np.testing.assert_array_equal(grad0.enabled.reshape(edge.shape), ~prev_edge)
            np.testing.assert_array_equal(edge, label_boundary(prev_seg, reach))
        masked_steps += bool((~grad0.enabled).any())
        prev_edge, prev_seg = edge, seg.copy()
    assert masked_steps >= 5  # the body was found and cut in some of these steps


@pytest.mark.parametrize("config, small, fill, base", [
    (ONE, SMALL, FILL, WARPED),
    (TWO, SMALL_BODIES, "network=../networks/combined_bodies_fill.yaml",
     "network=../networks/combined_bodies.yaml")])
def test_with_the_feedback_off_nothing_is_masked_and_the_flow_is_the_bases(config, small,
                                                                           fill, base):
    runs = []
    for net in (fill, base):
        over = [*small, net]
        sim = netsim.load(config, over + feedback_off(config, over))
        sim.step(12)
        runs.append(sim)
    filled, plain = runs
    assert filled.model.links["grad0"].enabled.all()
    for f in ("u", "v"):
        assert filled["flow0"].field(f).tobytes() == plain["flow0"].field(f).tobytes()


STEPS = 300


ONE_BODY_RUNS = {"fill": (ONE, [FILL]), "fill_off": (ONE, [FILL, FEEDBACK_OFF]),
                 "cut_only": (ONE, [WARPED]),
                 "gravel": (ONE, [FILL, "stimulus.texture=gravel"]),
                 "gravel_off": (ONE, [FILL, "stimulus.texture=gravel", FEEDBACK_OFF])}


@pytest.fixture(scope="module")
def one_body():
    return LazyRuns(ONE_BODY_RUNS, STEPS, lambda sim: dict(flow_errors(sim),
                                                           **motion_errors(sim)))


@pytest.mark.slow
def test_filling_in_at_the_cut_lowers_the_boundary_error_by_30_percent(one_body):
    """Issue 10, line 1, on one_body (brick and gravel box): band error with the feedback
    against without at least 30 % lower, interior no worse than +2 %."""
    for on, off in (("fill", "fill_off"), ("gravel", "gravel_off")):
        assert one_body.change(on, off, "band") <= -0.30, (on, one_body[on], one_body[off])
        assert one_body.change(on, off, "interior") <= 0.02, (on, one_body[on])


@pytest.mark.slow
def test_without_the_fill_mask_the_boundary_error_goes_back_up(one_body):
    """The cut alone (combined_warped: the same network without edge and trust<k>) leaves
    the band error well above the filled network's: the mask does the work."""
    assert one_body["cut_only"]["band"] > 1.2 * one_body["fill"]["band"]


@pytest.mark.slow
def test_several_bodies_filled_in_both_found_and_the_band_down_30_percent():
    """two_bodies, gravel on both bodies, combined_bodies_fill (reach 1): both bodies found
    once, as without the fill, and the band error at least 30 % below the feedback-off
    run's (measured -36.9 %), the interior no worse than +2 % (-17.8 %)."""
    over = ["network=../networks/combined_bodies_fill.yaml", "stimulus.textures=[gravel, gravel]"]
    runs = {}
    for key, extra in (("on", []), ("off", feedback_off(TWO, over))):
        sim = netsim.load(TWO, over + extra)
        sim.step(STEPS)
        runs[key] = dict(flow_errors(sim), **bodies_errors(sim))
        print(key, runs[key])
    on, off = runs["on"], runs["off"]
    assert on["count_ok"] and on["n_found"] == 2, on
    assert on["band"] / off["band"] - 1.0 <= -0.30, (on["band"], off["band"])
    assert on["interior"] / off["interior"] - 1.0 <= 0.02, (on["interior"], off["interior"])
