"""Noise on the frames and holes in the depth, for any image stimulus
(netsim.stimuli.degrade), and what the combined network makes of a depth with holes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import netsim
from netsim.errors import NetsimError
from netsim.stimuli import make_stimulus
from netsim.stimuli.degrade import degrade


@pytest.fixture(scope="module")
def scene():
    return make_stimulus("two_bodies", image_size=(40, 48), focal_length=40.0, n_frames=3)


@settings(max_examples=15, deadline=None)
@given(noise=st.floats(0.5, 8.0), holes=st.floats(0.01, 0.5), size=st.floats(0.0, 5.0))
def test_the_noise_and_the_holes_are_what_was_asked(scene, noise, holes, size):
    frames0, depth0 = scene.frames.copy(), scene.depth.copy()
    d = degrade(scene, noise=noise, depth_holes=holes, hole_size=size, degrade_seed=3)
    # the input is not changed
    np.testing.assert_array_equal(scene.frames, frames0)
    np.testing.assert_array_equal(scene.depth, depth0)
    diff = d.frames - scene.frames
    assert abs(diff.std() / noise - 1) < 0.05 and abs(diff.mean()) < 0.05 * noise
    nan = np.isnan(d.depth)
    # the same holes in every frame, the asked fraction of the pixels (quantile: +-1 px)
    assert (nan == nan[0]).all()
    assert abs(nan[0].sum() - holes * nan[0].size) <= 1
    np.testing.assert_array_equal(d.depth[~nan], scene.depth[~nan])
    np.testing.assert_array_equal(d.meta["depth_holes"], nan[0])
    # the truth is the clean scene's
    assert d.flow is scene.flow and d.meta["labels"] is scene.meta["labels"]


def test_holes_are_blobs_whose_scale_is_hole_size(scene):
    from scipy import ndimage

    def mean_blob(size):
        holes = degrade(scene, depth_holes=0.2, hole_size=size).meta["depth_holes"]
        n = ndimage.label(holes)[1]
        return holes.sum() / n

    assert mean_blob(0.0) < 3 < 30 < mean_blob(4.0)


def test_the_same_seed_gives_the_same_bits_another_seed_others(scene):
    a, b = (degrade(scene, noise=2.0, depth_holes=0.1, degrade_seed=s) for s in (1, 1))
    c = degrade(scene, noise=2.0, depth_holes=0.1, degrade_seed=2)
    np.testing.assert_array_equal(a.frames, b.frames)
    np.testing.assert_array_equal(np.isnan(a.depth), np.isnan(b.depth))
    assert not np.array_equal(a.frames, c.frames)


@pytest.mark.parametrize("key, value, message", [
    ("noise", -1.0, "expected a number >= 0"),
    ("depth_holes", 1.0, "expected a fraction below 1"),
    ("hole_size", float("nan"), "expected a number >= 0"),
    ("degrade_seed", -2, "expected an integer >= 0"),
])
def test_bad_values_are_refused_by_name(scene, key, value, message):
    with pytest.raises(NetsimError, match=message) as exc:
        degrade(scene, **{key: value})
    assert exc.value.key == key


def test_a_config_degrades_any_image_stimulus_and_refuses_tracks(cli, tmp_path):
    seq = netsim.load("configs/combined_one_body.yaml",
                      ["stimulus.image_size=[24, 24]", "stimulus.focal_length=24",
                       "stimulus.noise=3", "stimulus.depth_holes=0.1"]).stimulus
    assert seq.meta["degrade"]["noise"] == 3.0 and np.isnan(seq.depth).any()
    rc, out, err = cli("run", "experiment1", "--out", tmp_path / "r", "--steps", "1",
                       "--set", "stimulus.noise=1")
    assert rc == 2 and "stimulus.noise: unknown key" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "r").exists()


def test_records_in_a_depth_hole_cast_no_vote_and_the_rest_stay_finite():
    # The combined network on a scene with 10 % of its depth unknown: the 3-d flow
    # records there have confidence 0 (no 3-d velocity without a depth), and no NaN
    # reaches the flow, the votes or the estimate.
    over = ["stimulus.image_size=[32, 32]", "stimulus.focal_length=32",
            "stimulus.depth_holes=0.1", "stimulus.textures=[gravel, gravel]",
            "network=../networks/combined_bodies_sequential.yaml"]
    sim = netsim.load("configs/combined_two_bodies.yaml", over)
    sim.step(30)
    holes = sim.stimulus.meta["depth_holes"]
    conf = sim["rec0"].field("confidence")
    assert holes.sum() > 50 and (conf[holes] == 0).all() and (conf[~holes] > 0).mean() > 0.8
    for name in ("flow0", "omega_1", "Tx_1", "motion_1", "gate_1"):
        pop = sim.model.populations[name]
        assert np.isfinite(pop.state).all(), name
