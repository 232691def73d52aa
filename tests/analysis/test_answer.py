"""`netsim run` says its answer in physical units, writes it to result.json with errors
against the truth, and warns when a space cannot hold the answer."""

from __future__ import annotations

import json

import numpy as np
import pytest

from netsim.analysis.rigid import motion_errors, snapshot


def _result(out):
    return json.loads((out / "result.json").read_text())


def test_foe_run_prints_and_saves_the_foe_in_pixels(cli, tmp_path):
    rc, out, err = cli("run", "foe_points", "--out", tmp_path / "r")
    assert rc == 0, err
    line = next(l for l in out.splitlines() if l.startswith("foe_star:"))
    assert "foe_x = " in line and " px" in line and " px against the truth" in line
    res = _result(tmp_path / "r")
    est = res["estimate"]["foe_star"]
    assert est["units"] == ["px", "px"]
    assert np.hypot(est["values"]["foe_x"] - 50.0, est["values"]["foe_y"] - 75.0) < 0.05
    assert res["errors"]["foe_star"]["error_norm"] == pytest.approx(
        np.hypot(est["values"]["foe_x"] - 50.0, est["values"]["foe_y"] - 75.0))
    assert res["warnings"] == []
    assert list(res["estimate"]) == ["foe_star"]  # the coarse readout is not an answer


def test_rigid_run_reports_the_motion_with_the_paper_reproductions_numbers(cli, tmp_path):
    import netsim
    from netsim.paper.experiments import run_rigid

    rc, out, err = cli("run", "experiment2", "--out", tmp_path / "r")
    assert rc == 0, err
    assert "rigid motion: axis omega = (" in out and "rad/frame" in out
    res = _result(tmp_path / "r")
    rigid = res["estimate"]["rigid"]
    assert rigid["found"] == "motion" and rigid["n_members"] == 200
    run = run_rigid(netsim.shipped.resolve("experiment2", ("configs",)))
    want = run.errors()
    got = res["errors"]["rigid"]
    for key in ("omega_deg", "magnitude_rel", "v_T_rel", "precision", "recall"):
        assert got[key] == pytest.approx(want[key], rel=1e-9, abs=1e-12), key
    assert got["omega_deg"] < 0.1 and abs(got["magnitude_rel"]) < 0.005
    assert got["v_T_rel"] < 0.005 and got["precision"] >= 0.99 and got["recall"] >= 0.99
    assert rigid["magnitude"] == pytest.approx(want["estimate"]["magnitude"])


def test_rigid_estimate_without_truth_is_still_an_estimate(tmp_path):
    import netsim
    from netsim.analysis.answer import answer
    from netsim.stimuli.npz import save_tracks

    sim = netsim.load("configs/experiment1.yaml")
    path = tmp_path / "tracks.npz"
    from netsim.stimuli.tracks import Tracks

    st = sim.stimulus
    save_tracks(Tracks(st.positions, st.velocities), path)  # no labels, no truth
    sim = netsim.load("configs/experiment1.yaml", [f"stimulus={{kind: npz, path: {path}}}"])
    sim.step(54)
    a = answer(sim)
    assert "rigid" not in a["errors"]
    assert a["estimate"]["rigid"]["found"] == "motion"
    again = netsim.load("configs/experiment1.yaml")
    again.step(54)
    truth = motion_errors(snapshot(again, 8), again.stimulus)
    assert a["estimate"]["rigid"]["magnitude"] == pytest.approx(truth["estimate"]["magnitude"])


def test_a_range_too_small_by_hand_gets_the_edge_warning(cli, tmp_path):
    rc, out, err = cli("run", "foe_points", "--out", tmp_path / "r",
                       "--set", "populations.foe.axes.0.range=[0, 40]",
                       "--set", "populations.foe_peaks.axes.0.range=[0, 40]")
    assert rc == 0
    assert "warning: the winner of 'foe_peaks'" in err and "high edge of axis foe_x" in err
    assert "populations.foe_peaks.axes.0.range" in err
    warnings = _result(tmp_path / "r")["warnings"]
    assert ("edge", "foe_peaks", "foe_x", "high") in [
        (w["kind"], w["population"], w["axis"], w.get("side")) for w in warnings]


def test_a_space_left_empty_gets_the_empty_warning(cli, tmp_path):
    rc, out, err = cli("run", "foe_points", "--out", tmp_path / "r",
                       "--set", "links.foe_fine_votes.params.min_speed=1e9")
    assert rc == 0
    assert "warning: space 'foe_fine' (readout foe_star) holds no votes" in err
    assert "foe_star: no winner" in out
    kinds = [(w["kind"], w["population"]) for w in _result(tmp_path / "r")["warnings"]]
    assert ("empty", "foe_fine") in kinds


def test_noise_declared_to_the_pair_method_is_a_warning(cli, tmp_path):
    """Experiment 2's tracks with 1 % velocity noise declared to the pair network, whose
    axis votes carry no band: the run warns on the terminal and in result.json and names
    the network that carries it (docs/rigid-body.md: 1 of 40 noisy motions against the
    velocity pairs' 38; noise_warnings' examples check all three networks)."""
    out = tmp_path / "r"
    rc, stdout, err = cli("run", "experiment2", "--out", out, "--no-progress",
                          "--set", "measurement.velocity_noise=0.01",
                          "--set", "stimulus.n_points=60")
    assert rc == 0, err
    noise = [w for w in _result(out)["warnings"] if w["kind"] == "noise"]
    assert len(noise) == 1 and noise[0]["population"] == "omega"
    assert "network=rigid_motion_velocity_pairs" in noise[0]["message"]
    assert "omega_votes" in noise[0]["message"]
    assert "velocity noise 0.01" in err + stdout
    rc, _, err = cli("run", "experiment2", "--out", tmp_path / "exact", "--no-progress",
                     "--set", "stimulus.n_points=60")
    assert rc == 0, err
    assert not [w for w in _result(tmp_path / "exact")["warnings"] if w["kind"] == "noise"]


def _random_motion_run(k: int, tmp_path, extra: tuple[str, ...] = ()):
    """Motion ``k`` of tests/rigid/test_random_motions.py (an independent generator)
    through the shipped rigid network, stepped to its last frame."""
    import netsim
    from tests.rigid.test_random_motions import motion, tracks

    P, V, labels, _ = tracks(motion(k), k)
    npz = tmp_path / f"m{k}.npz"
    np.savez(npz, positions=P, velocities=V, labels=labels)
    sim = netsim.load("configs/experiment2.yaml",
                      [f"stimulus={{kind: npz, path: {npz}}}", *extra])
    sim.step(sim.stimulus.n_frames * int(sim.experiment.config["input"]["every"]))
    return sim


def test_no_edge_warning_along_a_ridge(tmp_path):
    """Motion 10: the y components of (omega x rho) are ~0, so Ty_fine's lines are flat
    along d_magnitude (every bin of the ridge holds the winner's votes, and the first wins,
    on the edge); the estimate takes |Omega| from the other spaces and is exact, so an
    edge warning would send the user widening a range for nothing."""
    from netsim.analysis.answer import _ridge, space_warnings
    from netsim.analysis.rigid import estimate_dict

    sim = _random_motion_run(10, tmp_path)
    pop = sim.model.populations["Ty_fine"]
    H = pop.state[pop.index["potential"]]
    r = sim.model.readouts["Ty_fine_star"].read()
    assert r.bins[0][0] == 0  # the winner is on the low edge of d_magnitude ...
    assert H[:, r.bins[0][1]].min() == H.max()  # ... of a perfect ridge
    assert _ridge(H, r.bins[0], 0, 0.5) and not _ridge(H, r.bins[0], 1, 0.5)
    assert space_warnings(sim.model) == []
    from tests.rigid.test_random_motions import motion

    mag = np.linalg.norm(motion(10)["Omega"])
    est = estimate_dict(snapshot(sim, sim.stimulus.n_frames - 1))
    assert est["magnitude"] == pytest.approx(mag, rel=1e-3)
    # With the ridge rule off the same space is reported: the rule is what silences it.
    assert [(w["population"], w["axis"]) for w in space_warnings(sim.model, ridge=2.0)] \
        == [("Ty_fine", "d_magnitude")]


def test_no_edge_warning_at_the_rim_of_the_axis_hemisphere(tmp_path):
    """Motion 3's axis is near the fold (omega_x ~ 0), so the omega winner is at
    |omega_y| ~ 1, the edge of [-1, 1]: that range is every unit axis (the relation
    declares the domain), so nothing lies outside it.  A tangent-offset space (omega_fine)
    declares none, nor does an omega range narrowed by hand (it no longer holds every
    axis)."""
    from netsim.analysis.answer import _covered_axes, space_warnings

    sim = _random_motion_run(3, tmp_path)
    model = sim.model
    r = model.readouts["omega_star"].read()
    assert r.bins[0][0] >= model.populations["omega"].axes[0]["bins"] - 2
    assert _covered_axes(model, model.populations["omega"]) == {0, 1}
    assert _covered_axes(model, model.populations["omega_fine"]) == set()
    assert _covered_axes(model, model.populations["Tx"]) == set()
    assert space_warnings(model) == []
    import netsim

    narrow = netsim.load("configs/experiment2.yaml",
                         ["populations.omega.axes.0.range=[-0.5, 0.5]"]).model
    assert _covered_axes(narrow, narrow.populations["omega"]) == {1}
