"""The one-body rigid estimate is network state (issue 10, item 6).

The shipped one-body networks (``networks/rigid_motion*.yaml``) hold their answer in a
``motion`` value population fed by a ``rigid_estimate`` link (and the nine-frame sums' in
``motion_frames``).  What ``netsim run`` and ``netsim figures`` report is read from it; the
Python combination of the readouts after the run (``snapshot(..., python=True)``, the
fallback for networks without the population) must give the same numbers, frame by frame,
on Experiments 1 and 2, the axis variants and random motions the networks were not made
for.  Without the link the run says where its answer came from.
"""

from __future__ import annotations

import numpy as np
import pytest
from _estimate_networks import estimate_network
from _rigid_motions import overrides, random_motion
from conftest import ROOT, write

import netsim
from netsim.analysis.answer import answer
from netsim.analysis.rigid import (
    estimate_dict,
    estimate_link,
    estimate_source,
    motion_errors,
    snapshot,
)
from netsim.builder.links.estimate import ESTIMATE_FIELDS
from netsim.errors import NetsimError

EXP1, EXP2 = ROOT / "configs" / "experiment1.yaml", ROOT / "configs" / "experiment2.yaml"
EVERY = 7


def _numbers(d: dict) -> dict:
    return {k: np.asarray(v, float) for k, v in d.items()
            if isinstance(v, (int, float, list)) and not isinstance(v, bool)}


def _same(a: dict, b: dict, what: str) -> None:
    assert a.keys() == b.keys(), what
    na, nb = _numbers(a), _numbers(b)
    for key in na:
        np.testing.assert_allclose(na[key], nb[key], rtol=1e-12, atol=1e-12,
                                   err_msg=f"{what}: {key}")


def _compare(config, sets) -> dict:
    """Run ``config`` frame by frame; at every frame end the network's estimate equals the
    fallback's (the readouts combined in Python).  Returns the last frame's errors."""
    sim = netsim.load(config, sets)
    assert estimate_source(sim.model) == ("network:motion", "")
    moved = 0
    for k in range(sim.stimulus.n_frames):
        sim.step(EVERY)
        net, py = snapshot(sim, k), snapshot(sim, k, python=True)
        assert (net.source, py.source) == ("network:motion", "python")
        _same(estimate_dict(net), estimate_dict(py), f"frame {k}")
        assert (net.v_b_frames is None) == (py.v_b_frames is None), k
        if net.v_b_frames is not None:
            np.testing.assert_allclose(net.v_b_frames, py.v_b_frames, rtol=0, atol=1e-12)
            np.testing.assert_allclose(net.magnitude_frames, py.magnitude_frames,
                                       rtol=0, atol=1e-12)
        if net.estimate.Omega is not None:
            moved += 1
            np.testing.assert_allclose(net.estimate.omega_folded, py.estimate.omega_folded,
                                       rtol=0, atol=1e-12)
            _same(motion_errors(net, sim.stimulus), motion_errors(py, sim.stimulus),
                  f"errors at frame {k}")
    assert moved >= sim.stimulus.n_frames - 2  # from the third frame on: a motion
    return motion_errors(net, sim.stimulus)


@pytest.mark.parametrize("config", [EXP1, EXP2], ids=["experiment1", "experiment2"])
def test_network_estimate_equals_the_python_one_on_the_experiments(config):
    e = _compare(config, [])
    # ... and Experiments 1 and 2 keep their accuracy (tests/paper/test_experiments.py).
    assert e["sign_ok"] and e["omega_deg"] < 0.1 and abs(e["magnitude_rel"]) < 0.005
    assert e["v_T_rel"] < 0.005 and e["precision"] >= 0.99 and e["recall"] >= 0.99


@pytest.mark.parametrize("config,seed", [(EXP1, 0), (EXP2, 1), (EXP2, 2)],
                         ids=["experiment1-motion0", "experiment2-motion1",
                              "experiment2-motion2"])
def test_network_estimate_equals_the_python_one_on_random_motions(config, seed):
    e = _compare(config, overrides(random_motion(seed)))
    assert e["omega_deg"] < 0.1 and abs(e["magnitude_rel"]) < 0.005 and e["v_T_rel"] < 0.005


@pytest.mark.slow
@pytest.mark.parametrize("network", ["rigid_motion_great_circle",
                                     "rigid_motion_velocity_pairs"])
def test_network_estimate_equals_the_python_one_on_the_axis_variants(network):
    _compare(EXP2, [f"network=../networks/{network}.yaml"])


def _motion(sim, name="motion") -> dict:
    pop = sim.model.populations[name]
    return {f: float(pop.state[pop.index[f]].reshape(-1)[0]) for f in pop.fields}


def test_the_answer_is_read_from_the_motion_population():
    """Change the population's state and the reported answer changes with it: the run
    reports what the network holds, nothing recomputed."""
    sim = netsim.load(EXP1, ["stimulus.n_frames=3"])
    sim.step(3 * EVERY)
    before = answer(sim)["estimate"]["rigid"]
    held = _motion(sim)
    assert held["found"] == 2.0 and list(sim.model.populations["motion"].fields) == \
        list(ESTIMATE_FIELDS)
    assert before["Omega"] == pytest.approx([held[f"Omega_{c}"] for c in "xyz"], rel=1e-12)
    assert before["x_b"] == pytest.approx([held[f"xb_{c}"] for c in "xyz"], rel=1e-12)
    assert before["v_origin"] == pytest.approx([held[f"vorigin_{c}"] for c in "xyz"], rel=1e-12)
    pop = sim.model.populations["motion"]
    for c in "xyz":
        pop.state[pop.index[f"Omega_{c}"]] *= 2.0
        pop.state[pop.index[f"xb_{c}"]] += 1.0
    after = answer(sim)["estimate"]["rigid"]
    assert after["magnitude"] == pytest.approx(2 * before["magnitude"], rel=1e-12)
    assert np.subtract(after["x_b"], before["x_b"]) == pytest.approx([1.0, 1.0, 1.0])
    assert not any(w["kind"] == "estimate" for w in answer(sim)["warnings"])


def test_motion_frames_holds_the_nine_frame_estimate_a_frame_later():
    """The nine-frame sums integrate on the frame's last step; the snapshot reads what
    motion_frames's link delivers then, which the population (a frame_delay on the same
    phase, issue 14) holds at the next frame's last step, and not before."""
    sim = netsim.load(EXP1, ["stimulus.n_frames=4"])
    sim.step(4 * EVERY)
    f = snapshot(sim, 3)
    pending = estimate_link(sim.model, "motion_frames").value()
    assert pending[0] == 2.0
    before = _motion(sim, "motion_frames")
    sim.step(EVERY - 1)  # no new frame: the input holds
    np.testing.assert_array_equal([before[n] for n in ESTIMATE_FIELDS],  # held until
                                  [_motion(sim, "motion_frames")[n] for n in ESTIMATE_FIELDS])
    assert before["found"] != pending[0] or before["vorigin_x"] != pending[20]
    sim.step(1)
    held = _motion(sim, "motion_frames")
    np.testing.assert_array_equal([held[n] for n in ESTIMATE_FIELDS], pending)
    np.testing.assert_array_equal(f.v_b_frames, [held[f"vorigin_{c}"] for c in "xyz"])
    np.testing.assert_array_equal(f.magnitude_frames, [held[f"mag_{c}"] for c in "xyz"])
    # Voted about the moving screw point: no fixed origin, x_b or v_b to report.
    assert all(np.isnan(held[n]) for n in ("xb_x", "vb_y", "vT_z", "origin_x"))


@pytest.mark.parametrize("name", ["rigid_motion", "rigid_motion_great_circle",
                                  "rigid_motion_velocity_pairs"])
def test_every_shipped_one_body_network_holds_its_estimate(name):
    sim = netsim.load(EXP1, [f"network=../networks/{name}.yaml"])
    assert estimate_source(sim.model) == ("network:motion", "")
    link = estimate_link(sim.model)
    assert (link.magnitude, link.origin) == (("spin_star",), "centroid")
    assert estimate_link(sim.model, "motion_frames") is not None


@pytest.mark.parametrize("cut,why", [
    ("links: {motion_hold: null}", "population 'motion' is fed by no rigid_estimate link"),
    ("populations: {motion: null}\nlinks: {motion_hold: null}",
     "the network has no population 'motion'")])
def test_without_the_motion_link_the_run_says_where_the_answer_came_from(tmp_path, cut,
                                                                         why):
    variant = write(tmp_path / "cut.yaml", f"extends: {ROOT / 'networks' / 'rigid_motion.yaml'}"
                    f"\nname: rigid_motion_cut\n{cut}\n")
    sim = netsim.load(EXP1, ["stimulus.n_frames=3", f"network={variant}"])
    source, reason = estimate_source(sim.model)
    assert source == "python" and reason.startswith(why)
    sim.step(3 * EVERY)
    assert snapshot(sim, 2).source == "python"
    ans = answer(sim)
    warned = [w for w in ans["warnings"] if w["kind"] == "estimate"]
    assert len(warned) == 1 and warned[0]["message"].startswith(why)
    assert "combined from the readouts in Python" in warned[0]["message"]
    # The fallback still answers (user networks without the population keep working).
    assert ans["estimate"]["rigid"]["found"] == "motion"
    if "motion" in sim.model.populations:  # unfed: it holds nothing
        assert _motion(sim)["found"] == 0.0


def _estimate_net(tmp_path, extra: str):
    return write(tmp_path / "n.yaml", f"""
        name: e
        retina: [1, 3]
        populations:
          records: {{kind: retinotopic, fields: [x, y, z, t]}}
          w: {{kind: parameter, axes: [{{name: a, range: [-1, 1], bins: 5}},
                                       {{name: b, range: [-1, 1], bins: 5}}]}}
          motion: {{kind: value, axis: {{name: e, range: [0, 1], bins: 1}},
                   fields: {list(ESTIMATE_FIELDS)}, unit: {{function: delay}},
                   sites: {{input: {{}}}}}}
        links:
          w_star: {{kind: readout, from: w, refine: none}}
          est: {{kind: rigid_estimate, from: records, to: motion.input, readouts: [w_star],
                omega: [w_star], {extra}}}
        """)


@pytest.mark.parametrize("extra,message", [
    ("magnitude: [spin_star]", "links.est.magnitude.0: 'spin_star' is not among this "
                               "link's readouts; expected one of w_star"),
    ("origin: screw", "links.est.origin: origin 'screw' moves with the body, so the ridge "
                      "has no fixed point"),
    ("origin: nowhere", "links.est.origin: "),
    ("combine: median", "links.est.combine: "),
    ("sign: fit", "links.est.sign: sign 'fit' compares the two senses about the point the "
                  "spaces voted around, where v_T does not depend on them; expected origin: "
                  "centroid, found 'fixed'"),
    ("sign: fit, origin: centroid", "links.est.sign: sign 'fit' reads the records' "
                                    "velocities, but population 'records' has no field "
                                    "'vx', 'vy', 'vz'")])
def test_rigid_estimate_options_are_checked_in_one_line(tmp_path, extra, message):
    from netsim.spec.config import load_network

    with pytest.raises(NetsimError) as info:
        load_network(_estimate_net(tmp_path, extra))
    text = str(info.value)
    assert message in text and "\n" not in text


def test_the_estimate_must_be_voted_about_the_same_origin_as_its_spaces():
    """Moving the origin of the translation spaces alone would leave the estimate carrying
    v_T to the old one: refused in one line, and accepted when both say the same."""
    with pytest.raises(NetsimError) as info:
        netsim.load(EXP1, ["links.Tx_votes.params.origin0=[0, 0, -3]"])
    text = str(info.value)
    assert "links.motion_hold.origin0: [0.0, 0.0, 0.0] but link 'Tx_votes', which votes " \
           "the space 'Tx'" in text and "\n" not in text
    with pytest.raises(NetsimError, match="links.motion_hold.origin: 'fixed' but link "
                                          "'Tx_votes'"):
        netsim.load(EXP1, ["links.motion_hold.origin=fixed"])
    from netsim.paper.noise_study import ESTIMATE_LINKS, T_LINKS

    p = [0.0, 0.0, -3.0]
    sim = netsim.load(EXP1, [f"links.{n}.params.origin0={p}" for n in T_LINKS]
                      + [f"links.{n}.origin0={p}" for n in ESTIMATE_LINKS])
    assert estimate_link(sim.model).origin0.tolist() == p


def _small(origin: str, combine: str = "ridge", origin0=(0.5, 0.0, -1.0)):
    """Axis (1, 0, 0), every (|Omega|, v_Tk) space's peak at (0.3, 0.2), four records at t = 2."""
    from netsim.builder.builder import build
    from netsim.simulate.simulator import Simulator

    model = build(estimate_network(["x", "y", "z", "t"], origin0, origin=origin,
                                   combine=combine))
    P = model.populations
    P["w"].state[P["w"].index["output"], 10, 10] = 1.0
    for k in "xyz":
        P[f"T{k}"].state[P[f"T{k}"].index["output"], 13, 12] = 1.0
    x = np.array([[1.0, 0.0, -3.0], [0.0, 1.0, -3.0], [0.0, 0.0, -2.0], [1.0, 1.0, -4.0]])
    rec = P["records"]
    rec.state[:3, 0, :] = x.T
    rec.state[3] = 2.0
    Simulator(model).step(2)
    return {f: float(P["motion"].state[P["motion"].index[f]].reshape(-1)[0])
            for f in ESTIMATE_FIELDS}, x


def _vec(m, p):
    return np.array([m[f"{p}_{c}"] for c in "xyz"])


@pytest.mark.parametrize("combine", ["ridge", "slope_spread"])
def test_rigid_estimate_about_the_centroid_carries_v_T_to_the_origin_and_advances_it(
        combine):
    m, x = _small("centroid", combine)
    origin0, W = np.array([0.5, 0.0, -1.0]), np.array([0.3, 0.0, 0.0])
    c = x.mean(axis=0)
    assert m["found"] == 2.0 and m["t"] == 2.0
    np.testing.assert_allclose(_vec(m, "Omega"), W)
    np.testing.assert_allclose(_vec(m, "origin"), c)
    np.testing.assert_allclose(_vec(m, "vorigin"), [0.2, 0.2, 0.2])
    # (2.5): the body point at origin0 moves with v_c + Omega x (origin0 - c) ...
    v0 = np.array([0.2, 0.2, 0.2]) + np.cross(W, origin0 - c)
    np.testing.assert_allclose(_vec(m, "vT"), v0)
    # ... and (4.2): x_b(2) = origin0 + 2 v_b, the body's velocity at origin0 from v_b.
    x_b, v_b = _vec(m, "xb"), _vec(m, "vb")
    np.testing.assert_allclose(x_b, origin0 + 2.0 * v_b)
    np.testing.assert_allclose(v_b + np.cross(W, origin0 - x_b), v0, atol=1e-12)
    np.testing.assert_allclose(_vec(m, "mag"), [0.3, 0.3, 0.3])


def test_rigid_estimate_advanced_and_screw_origins():
    origin0, W = np.array([0.5, 0.0, -1.0]), np.array([0.3, 0.0, 0.0])
    m, _ = _small("advanced", "slope_spread")
    v_b = np.array([0.2, 0.2, 0.2])  # voted about x_b(t): their v_T is v_b
    np.testing.assert_allclose(_vec(m, "vb"), v_b)
    np.testing.assert_allclose(_vec(m, "xb"), origin0 + 2.0 * v_b)
    np.testing.assert_allclose(_vec(m, "vT"), v_b + np.cross(W, origin0 - _vec(m, "xb")))
    m, _ = _small("screw", "slope_spread")
    np.testing.assert_allclose(_vec(m, "vorigin"), [0.2, 0.2, 0.2])
    np.testing.assert_allclose(_vec(m, "Omega"), W)
    assert np.isnan(_vec(m, "xb")).all() and np.isnan(_vec(m, "vT")).all()


def _sensed(turn: float, sign: str):
    """_small's spaces (Omega (0.3, 0, 0) about the centroid, v_c = (0.2, 0.2, 0.2)) with
    records that move with v_c + turn * Omega x (x - c)."""
    from netsim.builder.builder import build
    from netsim.simulate.simulator import Simulator

    model = build(estimate_network(["x", "y", "z", "t", "vx", "vy", "vz"], (0.5, 0.0, -1.0),
                                   origin="centroid", combine="slope_spread", sign=sign))
    P = model.populations
    P["w"].state[P["w"].index["output"], 10, 10] = 1.0
    for k in "xyz":
        P[f"T{k}"].state[P[f"T{k}"].index["output"], 13, 12] = 1.0
    x = np.array([[1.0, 0.0, -3.0], [0.0, 1.0, -3.0], [0.0, 0.0, -2.0], [1.0, 1.0, -4.0]])
    c = x.mean(axis=0)
    v = 0.2 + turn * np.cross([0.3, 0.0, 0.0], x - c)
    rec = P["records"]
    rec.state[:3, 0, :] = x.T
    rec.state[3] = 2.0
    rec.state[4:7, 0, :] = v.T
    Simulator(model).step(2)
    return {f: float(P["motion"].state[P["motion"].index[f]].reshape(-1)[0])
            for f in ESTIMATE_FIELDS}, c


def test_sign_fit_takes_the_sense_of_rotation_the_records_turn_with():
    origin0 = np.array([0.5, 0.0, -1.0])
    # records turning as the spaces say: fit changes nothing, bit for bit
    peak, _ = _sensed(1.0, "peak")
    fit, _ = _sensed(1.0, "fit")
    assert {k: (peak[k], fit[k]) for k in peak if peak[k] != fit[k]} == {}
    np.testing.assert_allclose(_vec(fit, "Omega"), [0.3, 0.0, 0.0])
    # records turning the other way (the spaces voted with the axis end for end): peak
    # keeps the spaces' sense, fit the records'; the velocity at the centroid is the same
    peak, _ = _sensed(-1.0, "peak")
    fit, c = _sensed(-1.0, "fit")
    np.testing.assert_allclose(_vec(peak, "Omega"), [0.3, 0.0, 0.0])
    np.testing.assert_allclose(_vec(fit, "Omega"), [-0.3, 0.0, 0.0])
    np.testing.assert_allclose(_vec(fit, "omega"), [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(_vec(fit, "vorigin"), [0.2, 0.2, 0.2])
    np.testing.assert_allclose(_vec(fit, "vT"), 0.2 + np.cross([-0.3, 0.0, 0.0], origin0 - c))
    # (4.2) from the fitted sense: v_b with x_b(2) gives that v_T at origin0
    x_b, v_b = _vec(fit, "xb"), _vec(fit, "vb")
    np.testing.assert_allclose(v_b + np.cross([-0.3, 0.0, 0.0], origin0 - x_b), _vec(fit, "vT"),
                               atol=1e-12)
