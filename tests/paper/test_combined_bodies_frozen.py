"""networks/combined_bodies_frozen_fill.yaml (docs/combined.md, "Three bodies found and
kept" and "Random scenes"): which regions move, and, slow, the shipped scenes.

A region moves by its records' image flow: half of them at 0.1 px/frame or more.  The
3-d speed threshold it replaces (combined_bodies_frozen.yaml: a quarter of the records at
0.03 length units per frame) is a property of the scene's scale: a slow body did not move
under it and was never found.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from _combined_runs import LazyRuns

import netsim
from netsim.paper.combined import bodies_errors, feedback_off, flow_errors
from netsim.stimuli.scenes3d import random_bodies

THREE = "configs/combined_three_bodies.yaml"
FROZEN = "network=../networks/combined_bodies_frozen.yaml"
FILL = "network=../networks/combined_bodies_frozen_fill.yaml"


def _slow_near_body() -> str:
    # random_bodies(1) of seed 8 (the sweep's draw): an ellipsoid 3.7 units before the
    # viewer turning 2.3 deg a frame, 1,643 px, image flow 0.47 px/frame (median)
    bodies = [dict(b, texture="gravel") for b in random_bodies(1, np.random.default_rng([8, 0]))]
    return "stimulus=" + json.dumps({"kind": "scene3d", "n_frames": 4, "bodies": bodies})


def _moving_share(network: str, steps: int = 40) -> tuple[float, float]:
    sim = netsim.load(THREE, [network, _slow_near_body()])
    sim.step(steps)
    mv = sim.model.populations["moving"]
    moving = mv.state[mv.index["output"]] > 0
    labels = np.asarray(sim.stimulus.meta["labels"][0])
    return float(moving[labels == 1].mean()), float(moving[labels == 0].mean())


def test_a_slow_near_body_moves_by_its_image_flow_and_not_by_its_3d_speed():
    body, wall = _moving_share(FILL)
    assert body >= 0.95 and wall <= 0.05  # measured at step 40: 1.0 and 0.0
    body3d, wall3d = _moving_share(FROZEN)
    assert body3d <= 0.05 and wall3d <= 0.05  # measured: 0.0006 (1 record) and 0


# ------------------------------------------------------------------ the shipped scenes, slow

TWO = "configs/combined_two_bodies.yaml"
ONE = "configs/combined_one_body.yaml"
STEPS = 300


@pytest.fixture(scope="module")
def runs():
    """Frozen_fill on the shipped scenes, gravel on every body, feedback on and off
    (tests/_combined_runs.py; about 1.5 min a run at 128 x 128 on 2 cores)."""
    three = "stimulus.textures=[gravel, gravel, gravel]"
    two = "stimulus.textures=[gravel, gravel]"
    return LazyRuns({
        "three": (THREE, [FILL, three]), "three_off": (THREE, [FILL, three]),
        "two": (TWO, [FILL, two]), "two_off": (TWO, [FILL, two]),
        "one": (ONE, [FILL, "stimulus.texture=gravel"]),
        "one_off": (ONE, [FILL, "stimulus.texture=gravel"]),
    }, STEPS, lambda sim: dict(flow_errors(sim), **bodies_errors(sim)), extra=feedback_off)


def _within(b: dict) -> bool:
    """Issue 10's line 2 for one body."""
    return (b["axis_deg"] <= 2.0 and b["magnitude_rel"] <= 0.03 and b["v_T_rel"] <= 0.03
            and b["iou"] >= 0.9)


@pytest.mark.slow
@pytest.mark.parametrize("scene", ["three", "two", "one"])
def test_every_body_is_found_once_and_the_cut_lowers_the_band_error(runs, scene):
    # measured (docs/combined.md): 3 of 3, 2 of 2, 1 of 1, no duplicate, no phantom; band
    # -33.9 %, -32.3 %, -25.1 %; interior -24 %, -8.9 %, -13 %
    assert runs[scene]["count_ok"], runs[scene]
    assert runs.change(scene, f"{scene}_off", "band") <= -0.20
    assert runs.change(scene, f"{scene}_off", "interior") <= 0.02


@pytest.mark.slow
@pytest.mark.parametrize("scene", ["three", "two"])
def test_the_band_error_falls_by_30_percent_with_several_bodies(runs, scene):
    # issue 10's line 1 (measured: -33.9 % and -32.3 %)
    assert runs.change(scene, f"{scene}_off", "band") <= -0.30


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (one_body gravel, 300 steps): band error "
                   "with feedback against without -25.1 % (0.515 against 0.688 px; target "
                   "-30 %)")
def test_the_band_error_falls_by_30_percent_on_one_body(runs):
    assert runs.change("one", "one_off", "band") <= -0.30


@pytest.mark.slow
def test_one_body_of_each_several_body_scene_is_within_every_tolerance(runs):
    # measured: the three-body ellipsoid (truth 3) 0.07 deg, |Omega| 0.5 %, v_T 1.6 %, IoU
    # 0.912; the two-body sphere (truth 2) 1.25 deg, 1.2 %, 2.5 %, IoU 0.931
    three = {b["truth"]: b for b in runs["three"]["bodies"]}
    two = {b["truth"]: b for b in runs["two"]["bodies"]}
    assert _within(three[3]) and _within(two[2])


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (300 steps, gravel): three_bodies sphere "
                   "7.27 deg, box 4.36 deg, |Omega| 9.0 %, IoU 0.544; two_bodies box 41.1 "
                   "deg, IoU 0.391; one_body box 2.19 deg, v_T 7.7 %, IoU 0.843")
def test_every_body_is_within_every_tolerance(runs):
    for scene in ("three", "two", "one"):
        assert all(_within(b) for b in runs[scene]["bodies"]), scene
