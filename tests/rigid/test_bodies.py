"""Several bodies by backward masking (Section 6): ``networks/rigid_bodies.yaml``.

The scenes are random motions drawn here (:func:`netsim.stimuli.bodies.random_motions`,
the texture of :data:`netsim.stimuli.bodies.TEXTURE`: spheres of radius 0.6-1.0 with 150
points 2.5-4.5 focal lengths away, |Omega| 1.7-5.7 degrees per frame about random axes at
least 20 degrees apart, |v_b| components up to 0.04 per frame, exact 3-d flow, three
frames), handed to the network as ``stimulus.bodies``.  The network is never told how
many bodies there are; the truth is the labels and each body's motion.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ROOT, write

import netsim
from netsim.analysis.bodies import body_errors, read_bodies
from netsim.stimuli.bodies import random_motions

CONFIG = ROOT / "configs" / "bodies_three.yaml"
STEPS = 84  # three frames of 28 steps: the network settles within each (in 24)


def _run(bodies: list[dict], network=None, noise_ratio: float = 0.0):
    sets = [f"stimulus.bodies={json.dumps(bodies)}", f"stimulus.noise_ratio={noise_ratio}"]
    if network is not None:
        sets.append(f"network={network}")
    sim = netsim.load(CONFIG, sets)
    sim.step(STEPS)
    found = read_bodies(sim.model)
    return found, body_errors(found, sim.stimulus)


@pytest.fixture(scope="module")
def two_bodies():
    bodies = random_motions(2, np.random.default_rng(20261217))
    return bodies, _run(bodies)


def test_two_bodies_each_with_its_own_parameters_and_segment(two_bodies):
    _, (found, err) = two_bodies
    assert found["n_bodies"] == 2 and err["count_ok"], err
    assert sorted(r["truth"] for r in err["bodies"]) == [0, 1]  # one each, no duplicate
    for r in err["bodies"]:
        assert r["omega_deg"] < 0.2
        assert abs(r["magnitude_rel"]) < 0.01
        assert r["v_T_rel"] < 0.01
        assert r["iou"] == 1.0
        assert r["screw_distance"] < 0.05
    # The two segments are disjoint: a record claimed once is not claimed again.
    a, b = (set(body["members"]) for body in found["bodies"])
    assert not a & b


def test_without_backward_masking_the_second_body_is_missed_or_duplicated(two_bodies,
                                                                         tmp_path):
    bodies, _ = two_bodies
    cut = {f"{kind}_{b}": None for kind in ("omega_mask", "omega_fine_mask")
           for b in range(1, 5)}
    variant = write(tmp_path / "unmasked.yaml", f"""
        extends: {ROOT / 'networks' / 'rigid_bodies.yaml'}
        name: rigid_bodies_unmasked
        links: {json.dumps(cut)}
        """)
    found, err = _run(bodies, network=variant)
    assert not err["count_ok"]
    assert err["missed"] >= 1 or err["duplicates"] >= 1
    # The first body is still found: the cut links are what finds the second.
    assert err["bodies"] and err["bodies"][0]["omega_deg"] < 0.2


@pytest.mark.slow
@pytest.mark.parametrize("n_bodies", [1, 2, 3])
def test_number_of_bodies_found_in_19_of_20_random_scenes(n_bodies):
    rng = np.random.default_rng(1000 + n_bodies)
    right, wrong = 0, []
    for scene in range(20):
        bodies = random_motions(n_bodies, rng)
        found, err = _run(bodies)
        if err["count_ok"]:
            right += 1
        else:
            wrong.append((scene, err["n_found"], err["duplicates"], err["phantoms"]))
    assert right >= 19, wrong


@pytest.mark.slow
def test_three_bodies_among_as_many_noise_records():
    """Experiment 2's noise (uniform in the bodies' position and velocity boxes, one noise
    record per body record, drawn afresh each frame): no phantom, segments kept clean."""
    rng = np.random.default_rng(77)
    for _ in range(5):
        found, err = _run(random_motions(3, rng), noise_ratio=1.0)
        assert err["count_ok"], err
        assert found["residue"] == 450  # the noise records: claimed by no body
        for r in err["bodies"]:
            assert r["omega_deg"] < 0.2 and r["precision"] >= 0.98 and r["recall"] == 1.0


@pytest.mark.slow
def test_netsim_run_writes_every_body_and_its_errors(cli, tmp_path):
    out = tmp_path / "three"
    rc, stdout, err = cli("run", CONFIG, "--out", out)
    assert rc == 0, err
    assert "bodies: 3 found (at most 4)" in stdout
    result = json.loads((out / "result.json").read_text())
    est, errors = result["estimate"]["bodies"], result["errors"]["bodies"]
    assert result["figures"] == ["bodies.png"] and (out / "bodies.png").stat().st_size > 10_000
    assert est["n_bodies"] == 3 and errors["count_ok"]
    assert sorted(r["truth"] for r in errors["bodies"]) == [0, 1, 2]
    for body, r in zip(est["bodies"], errors["bodies"]):
        assert body["n_members"] == 150 and r["iou"] == 1.0
        assert r["omega_deg"] < 0.2 and abs(r["magnitude_rel"]) < 0.01
