"""`netsim run` of an image network (networks/combined*.yaml) says what it found: the
bodies and their motions in physical units, with the errors against a rendered scene's
truth beside them, the numbers `python -m netsim.paper.combined` reports.  The tests
recompute each error here from the reported estimate and the scene's own truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

import netsim
from netsim.analysis.answer import answer
from netsim.paper.combined import SMALL, SMALL_FINE, exact_flow

TWO = "configs/combined_two_bodies.yaml"
SEQUENTIAL = "network=../networks/combined_bodies_sequential.yaml"


def _angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = abs(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return float(np.degrees(np.arccos(min(1.0, c))))


@pytest.fixture(scope="module")
def found_run():
    # The scene's exact flow in flow0 (the oracle of docs/combined.md): at 32 x 32 px the
    # first body is found by step 20.
    sim = netsim.load(TWO, [*SMALL_FINE, SEQUENTIAL, "stimulus.textures=[gravel, gravel]"])
    exact_flow(sim)
    sim.step(40)
    return sim


def test_the_bodies_answer_is_the_networks_state_with_its_errors(found_run):
    sim = found_run
    a = answer(sim)
    bodies, errors = a["estimate"]["bodies"], a["errors"]["bodies"]
    gates = [b for b in (1, 2, 3, 4) if sim[f"gate_{b}"].field("found").max() > 0.5]
    assert bodies["n_bodies"] == len(gates) == errors["n_found"] >= 1
    assert errors["n_true"] == 2
    labels = sim.stimulus.meta["labels"][0].ravel()
    truth = sim.stimulus.meta["bodies"]
    for body, row in zip(bodies["bodies"], errors["bodies"]):
        b = body["body"]
        assert b in gates and row["body"] == b
        members = np.asarray(body["members"], int)
        # the members are members_<b>'s units, pixel indices of frame 0 in C order
        np.testing.assert_array_equal(
            members, np.flatnonzero(sim[f"members_{b}"].field("output").ravel() > 0.5))
        j = int(np.bincount(labels[members][labels[members] > 0]).argmax())
        assert row["truth"] == j
        assert row["axis_deg"] == pytest.approx(_angle_deg(body["omega"], truth[j - 1]["omega"]),
                                                abs=1e-6)
        assert row["magnitude_rel"] == pytest.approx(
            abs(body["magnitude"] - truth[j - 1]["Omega_norm"]) / truth[j - 1]["Omega_norm"],
            rel=1e-6)
        mine = labels == j
        hit = np.isin(np.arange(labels.size), members)
        assert row["iou"] == pytest.approx((hit & mine).sum() / (hit | mine).sum())
        # |Omega| and the axis are one vector: Omega = |Omega| omega
        np.testing.assert_allclose(body["Omega"], body["magnitude"] * np.asarray(body["omega"]),
                                   atol=1e-9)
    assert set(a["errors"]["flow"]) >= {"band", "interior"}
    assert a["errors"]["flow"]["interior"] < 1e-6   # the exact flow is in flow0


def test_a_combined_bodies_run_prints_and_saves_its_bodies(cli, tmp_path):
    rc, out, err = cli("run", TWO, "--out", tmp_path / "r", "--steps", "3",
                       *sum((["--set", s] for s in [*SMALL_FINE, SEQUENTIAL]), []))
    assert rc == 0, err
    assert "bodies: 0 found (at most 4)" in out
    assert "against the truth: 2 bodies; 0 duplicate, 0 phantom, 2 missed" in out
    assert "flow0 endpoint error against the exact flow" in out
    res = json.loads((tmp_path / "r" / "result.json").read_text())
    assert res["estimate"]["bodies"]["max_bodies"] == 4
    assert res["errors"]["bodies"]["missed"] == 2
    # the spaces of bodies not yet searched are empty by design: no warning about them
    assert not any(w["population"].startswith(("omega_", "T")) for w in res["warnings"])
    assert (tmp_path / "r" / "bodies.png").stat().st_size > 10_000


def test_the_one_body_network_reports_the_readouts_motion_and_says_where_it_came_from():
    sim = netsim.load("configs/combined_one_body.yaml", SMALL)
    exact_flow(sim)
    sim.step(30)
    a = answer(sim)
    est, err = a["estimate"]["rigid"], a["errors"]["rigid"]
    assert est["found"] == "motion"
    truth = sim.stimulus.meta["bodies"][0]
    assert err["axis_deg"] == pytest.approx(_angle_deg(est["omega"], truth["omega"]), abs=1e-6)
    assert err["magnitude_rel"] == pytest.approx(
        abs(abs(est["magnitude"]) - truth["Omega_norm"]) / truth["Omega_norm"], rel=1e-6)
    # combined.yaml declares no estimate link: the answer says it was combined in Python
    assert [w["kind"] for w in a["warnings"] if w["kind"] == "estimate"] == ["estimate"]
    assert est["n_members"] == int((sim["members"].field("output") > 0.5).sum())


def test_a_moving_prior_that_admits_the_background_is_warned_of():
    # Camera noise gives the still wall a Horn-Schunck flow above the prior's threshold:
    # its records vote for body 1.  The answer says so and names the threshold; with the
    # threshold raised above the wall's speed, or without the noise, nothing is said.
    def warnings(extra):
        sim = netsim.load(TWO, [*SMALL_FINE, SEQUENTIAL, "stimulus.textures=[gravel, gravel]",
                                *extra])
        sim.step(40)
        admitted = float((sim["moving"].field("output") > 0).mean())
        return admitted, [w for w in answer(sim)["warnings"] if w["kind"] == "prior"]

    admitted, noisy = warnings(["stimulus.noise=6"])
    assert admitted > 0.9 and len(noisy) == 1
    assert "populations.moving.unit.threshold" in noisy[0]["message"]
    assert f"admits {100 * admitted:.0f} %" in noisy[0]["message"]
    admitted, clean = warnings([])
    assert admitted < 0.5 and clean == []
    admitted, raised = warnings(["stimulus.noise=6", "populations.moving.unit.threshold=1.0"])
    assert admitted < 0.5 and raised == []
