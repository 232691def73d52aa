"""Experiments 1 and 2 through the network: the issue's acceptance targets.

omega within 0.1 deg, |Omega| within 0.5 %, v_T within 0.5 % of the body's RMS point
speed (v_T of the body point at the origin the network advanced by (4.2), truth from
netsim.rigid.motion.change_origin), and for Experiment 2 recursive filtering with
precision and recall >= 0.99 against the generator's labels.  The shipped configs plus
random motions (axes uniform on the sphere, magnitudes, speeds and positions): a fast
subset of 5 motions per experiment by default, 20 more each marked slow.
"""

from __future__ import annotations

import numpy as np
import pytest
from _rigid_motions import overrides, random_motion

from netsim.paper import EXPERIMENTS, run_rigid

FAST = [None, 0, 1, 2, 3]  # None: the config as shipped
SLOW = list(range(4, 24))


def _check(run, noise: bool) -> dict:
    e = run.errors()
    assert e["sign_ok"]
    assert e["omega_deg"] < 0.1, e["omega_deg"]
    assert abs(e["magnitude_rel"]) < 0.005, e["magnitude_rel"]
    assert e["v_T_rel"] < 0.005, e["v_T_rel"]
    # The truth the errors are measured against is independent of the network: the
    # generator's parameters moved to the network's origin.
    st = run.stimulus
    assert e["truth"]["magnitude"] == pytest.approx(
        np.linalg.norm(st.meta["truth"]["Omega"][-1]))
    if noise:
        assert st.meta["n_noise"] == st.meta["n_body"]
    assert e["precision"] >= 0.99 and e["recall"] >= 0.99, (e["precision"], e["recall"])
    return e


def _run(name: str, seed):
    ov = [] if seed is None else overrides(random_motion(seed))
    return run_rigid(EXPERIMENTS[name], ov)


@pytest.mark.parametrize("seed", FAST)
def test_experiment1(seed):
    _check(_run("experiment1", seed), noise=False)


@pytest.mark.parametrize("seed", FAST)
def test_experiment2(seed):
    _check(_run("experiment2", seed), noise=True)


@pytest.mark.slow
@pytest.mark.parametrize("seed", SLOW)
def test_experiment1_more_motions(seed):
    _check(_run("experiment1", seed), noise=False)


@pytest.mark.slow
@pytest.mark.parametrize("seed", SLOW)
def test_experiment2_more_motions(seed):
    _check(_run("experiment2", seed), noise=True)


@pytest.mark.parametrize("network", ["rigid_motion_great_circle",
                                     "rigid_motion_velocity_pairs"])
def test_axis_variants_meet_the_targets(network):
    run = run_rigid(EXPERIMENTS["experiment2"], [f"network=../networks/{network}.yaml"])
    _check(run, noise=True)


def test_velocity_pairs_survive_velocity_noise_the_pair_method_does_not():
    """The noise study's finding as a test: 0.5 % Gaussian velocity noise."""
    noisy = ["stimulus.velocity_noise=0.005"]
    pair = run_rigid(EXPERIMENTS["experiment1"], noisy).errors()
    vel = run_rigid(EXPERIMENTS["experiment1"],
                    noisy + ["network=../networks/rigid_motion_velocity_pairs.yaml"]).errors()
    assert vel["omega_deg"] < 0.5 < 2.0 < pair["omega_deg"]


def test_first_triple_gives_one_maximum():
    """Figure 7a: noise-free pairs from the first three frames agree on one bin."""
    run = _run("experiment1", None)
    third = run.frames[2]
    h = third.spaces["omega"]
    assert np.count_nonzero(h) == 1 and h.max() == pytest.approx(1.0)
    assert run.frames[1].estimate.omega_folded is None  # two frames: no axis yet


@pytest.mark.slow
def test_netsim_figures_writes_everything(tmp_path):
    import time

    from netsim.cli.main import main

    start = time.perf_counter()
    assert main(["figures", "--out", str(tmp_path), "--no-progress"]) == 0
    assert time.perf_counter() - start < 120
    for n in (4, *range(6, 13)):
        assert (tmp_path / f"figure{n}.png").stat().st_size > 10_000
    report = (tmp_path / "report.md").read_text()
    assert report.count("| parameter | truth | estimate | error |") == 2
    assert "FAILS" not in report and "figure12.png" in report


def test_image_depth_scene_through_the_network():
    """The 'more complete experiment': 3-d flow from rendered depth and exact optic flow
    (2.2), (4.1), points followed along the flow, then the same network; Experiment 2's
    noise (1:1) added to those tracks."""
    from netsim.paper.image_tracks import add_noise, image_tracks
    from netsim.paper.noise_study import ESTIMATE_LINKS
    from netsim.rigid.motion import change_origin, rigid_velocity
    from netsim.rigid.rotation import axis_angle
    from netsim.stimuli.rigid import rigid_images

    seq = rigid_images(image_size=(64, 64), focal_length=64.0, n_frames=10, x_b="centre",
                       angular_velocity=(0.02, -0.05, 0.03), v_b=(0.005, 0.0, -0.004), rng=3)
    clean = image_tracks(seq)
    truth = clean.meta["truth"]
    # The records are the rigid field (secant angular velocity at the midpoint times).
    v = rigid_velocity(clean.positions[0], truth["x_b"][0], truth["v_b"][0],
                       truth["Omega"][0])
    err = np.linalg.norm(v - clean.velocities[0], axis=1) / clean.meta["rms_speed"]
    assert np.median(err) < 1e-4 and clean.n_points > 150
    tracks = add_noise(clean, 1.0, rng=0)
    p = [0.0, 0.0, -3.0]
    links = ["Tx_votes", "Ty_votes", "Tz_votes", "Tx_fine_votes", "Ty_fine_votes",
             "Tz_fine_votes", "Tx_frames_votes", "Ty_frames_votes", "Tz_frames_votes",
             "member_votes"]
    run = run_rigid(EXPERIMENTS["experiment1"],
                    [f"links.{n}.params.origin0={p}" for n in links]
                    + [f"links.{n}.origin0={p}" for n in ESTIMATE_LINKS], tracks=tracks)
    est = run.final.estimate
    W = truth["Omega"][-1]
    assert axis_angle(est.omega, W) < 0.1 and est.omega @ W > 0
    assert abs(est.magnitude / np.linalg.norm(W) - 1) < 0.005
    v_p = change_origin(truth["x_b"][-1], truth["v_b"][-1], W, np.array(p))
    assert np.linalg.norm(est.v_T - v_p) / clean.meta["rms_speed"] < 0.005
    # Recursive filtering keeps 97.9 % of these body tracks (interpolation along the flow
    # leaves a few with errors above the 2 % tolerance) and no noise vector.
    members = run.final.members > 0.5
    assert members[:clean.n_points].mean() > 0.97 and not members[clean.n_points:].any()
