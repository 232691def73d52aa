"""The combined networks fit a scene of any size and focal length: the 3-d flow units
take the stimulus's focal length (``focal_length: focal_length``) and the members' value
populations one bin per pixel (``bins: width * height``), so no override is needed, and a
stimulus without a focal length is refused in one line (the brief's first rule: a network
that works only on its shipped stimulus is a demo)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy import ndimage

import netsim
from netsim.paper.combined import exact_flow

ONE = "configs/combined_one_body.yaml"
SIZED = ["stimulus.image_size=[48, 64]", "stimulus.focal_length=50", "run.steps=3"]


@pytest.mark.parametrize("network, members", [
    ("combined", ["members"]),
    ("combined_bodies", ["members_1", "members_4"]),
    ("combined_bodies_frozen_fill", []),
    ("combined_bodies_regions", ["members_2"]),
])
def test_the_networks_take_the_focal_length_and_size_from_the_stimulus(network, members):
    sim = netsim.load(ONE, [*SIZED, f"network=../networks/{network}.yaml"])
    assert sim.model.populations["rec0"].params["focal_length"] == 50.0
    for name in members:
        pop = sim.model.populations[name]
        assert pop.shape == (48 * 64,)
        assert tuple(pop.axes[0]["range"]) == (0.0, 48 * 64 - 1.0)


def _velocity_error(overrides) -> np.ndarray:
    """Relative error of rec0's 3-d velocities on the body (eroded by 2 px) against the
    scene's rigid motion v = v_T + Omega x (x - x_b), from the exact optic flow."""
    sim = netsim.load(ONE, [*SIZED, *overrides])
    exact_flow(sim)
    sim.step(3)
    rec, body = sim["rec0"], sim.stimulus.meta["bodies"][0]
    x = np.stack([rec.field(f) for f in "xyz"], -1)
    v = np.stack([rec.field(f) for f in ("vx", "vy", "vz")], -1)
    want = np.asarray(body["v_T"]).reshape(-1, 3)[0] + np.cross(
        np.asarray(body["Omega"]), x - np.asarray(body["x_b"]).reshape(-1, 3)[0])
    inside = ndimage.binary_erosion(np.asarray(sim.stimulus.meta["labels"][0]) == 1,
                                    iterations=2) & (rec.field("confidence") > 0)
    assert inside.sum() > 300
    scale = np.sqrt(np.mean(np.sum(want[inside] ** 2, -1)))
    return np.linalg.norm(v - want, axis=-1)[inside] / scale


def test_3d_flow_at_another_size_and_focal_length_is_the_scenes():
    # 48 x 64 px at f = 50 px: measured median 0.9 %, 90th percentile 5.2 % (v_z from
    # the depth sampled along the flow); with the shipped scenes' 128 px in its place,
    # as the networks declared it before, 59 %.
    err = _velocity_error([])
    assert np.median(err) < 0.02 and np.quantile(err, 0.9) < 0.1
    wrong = _velocity_error(["populations.rec0.unit.focal_length=128"])
    assert np.median(wrong) > 0.3


def test_a_stimulus_without_a_focal_length_is_refused_in_one_line(tmp_path):
    rng = np.random.default_rng(0)
    np.savez(tmp_path / "scene.npz", frames=rng.random((4, 32, 32)),
             depth=np.full((4, 32, 32), -4.0))
    net = (netsim.shipped.shipped_dir() / "networks" / "combined.yaml").as_posix()
    (tmp_path / "cfg.yaml").write_text(
        f"network: {net}\nstimulus: {{kind: npz, path: scene.npz}}\n"
        "input: {population: image, fields: [f0, f1, f2, f3], "
        "depth_fields: [z0, z1, z2, z3]}\nrun: {steps: 2}\n")
    out = subprocess.run([sys.executable, "-m", "netsim", "run", "cfg.yaml", "--out", "r"],
                         cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr
    assert "populations.rec0.unit.focal_length" in lines[0]
    assert "no focal_length" in lines[0]
    assert not (tmp_path / "r").exists()
