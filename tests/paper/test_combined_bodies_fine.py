"""networks/combined_bodies_fine.yaml and combined_bodies_core.yaml: per-body fine omega,
(|Omega|, v_Tk) spaces about the voters' centroid with fine spaces, the estimate carried to
the viewer's origin by a rigid_estimate link (issue 10 acceptance line 2;
docs/combined.md, "Per-body accuracy").

The oracle runs write the scene's exact flow into flow0 (netsim.paper.combined.exact_flow):
what the voting stages do with perfect flow.  There the refined network holds every
body within the issue's tolerances and combined_bodies.yaml does not (its (|Omega|, v_Tk)
spaces about the viewer's origin): the structure is what does the work.  From the
network's own (warped Horn-Schunck) flow the targets are not all met: strict xfails with
the numbers measured.
"""

from __future__ import annotations

import numpy as np
import pytest

import netsim
from netsim.analysis.scenes import _network_estimate
from netsim.paper.combined import SMALL_FINE, bodies_errors, exact_flow

TWO = "configs/combined_two_bodies.yaml"
GRAVEL = "stimulus.textures=[gravel, gravel]"
STEPS = 300


def _net(name: str) -> str:
    return f"network=../networks/{name}.yaml"


_RUNS: dict = {}


def _run(network: str, exact: bool, steps: int = STEPS) -> dict:
    """One run per (network, flow), made the first time a test asks for it."""
    key = (network, exact, steps)
    if key not in _RUNS:
        _RUNS[key] = _measure(network, exact, steps)
    return _RUNS[key]


def _measure(network: str, exact: bool, steps: int) -> dict:
    sim = netsim.load(TWO, [_net(network), GRAVEL])
    if exact:
        exact_flow(sim)
    sim.step(steps)
    out = bodies_errors(sim)
    print(network, "exact" if exact else "own flow", out)   # pytest -s: the numbers
    return out


def _within(b: dict) -> bool:
    return bool(b["axis_deg"] <= 2.0 and b["magnitude_rel"] <= 0.03 and b["v_T_rel"] <= 0.03
                and b["iou"] >= 0.9)


@pytest.mark.slow
def test_the_estimate_is_network_state_carried_to_the_viewers_origin():
    # 32 x 32, exact flow, 20 steps (14 s at load 5): motion_<b> holds v_T at the
    # viewer's origin, the velocity voted at the centroid carried by (2.5):
    # v_T = v_c + Omega x (0 - c)
    sim = netsim.load(TWO, SMALL_FINE + [_net("combined_bodies_fine"), GRAVEL])
    exact_flow(sim)
    sim.step(20)
    est = _network_estimate(sim, "_1")
    assert est is not None and est.Omega is not None
    carried = est.v_origin + np.cross(est.Omega, -est.origin)
    assert np.allclose(est.v_T, carried, atol=1e-12)
    # the centroid is of the records that voted, not the viewer's origin
    assert np.linalg.norm(est.origin) > 0.5


@pytest.mark.slow
def test_from_the_exact_flow_every_body_is_within_the_tolerances():
    # measured (128 x 128, 300 steps, 6-8 s): sphere 0.06 deg, |Omega| 0.1 %, v_T 0.4 %,
    # IoU 0.957; box 0.24 deg, 0.3 %, 1.1 %, IoU 0.902
    r = _run("combined_bodies_fine", exact=True)
    assert r["count_ok"], r
    assert all(_within(b) for b in r["bodies"]), r["bodies"]


@pytest.mark.slow
def test_from_the_exact_flow_the_viewer_origin_spaces_miss_v_T():
    # the same oracle through combined_bodies.yaml (its (|Omega|, v_Tk) spaces about the
    # viewer's origin, 3.5 units from the box, no fine spaces); measured: sphere |Omega|
    # 2.4 %, v_T 4.6 %; box 0.55 deg, 4.7 %, 18.0 %
    r = _run("combined_bodies", exact=True)
    assert r["count_ok"], r
    assert max(b["v_T_rel"] for b in r["bodies"]) > 0.10


@pytest.mark.slow
def test_core_from_its_own_flow_the_sphere_within_the_tolerances():
    # combined_bodies_core.yaml (the fine axis from the 2 px eroded gate), own flow;
    # measured: 2 of 2 found; sphere 1.29 deg, |Omega| 1.2 %, v_T 2.8 %, IoU 0.951
    r = _run("combined_bodies_core", exact=False)
    assert r["count_ok"], r
    sphere = [b for b in r["bodies"] if b["truth"] == 2]
    assert len(sphere) == 1 and _within(sphere[0]), r["bodies"]


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (combined_bodies_core, two_bodies gravel, own "
                   "flow, 300 steps): 2 of 2 found; sphere 1.29 deg, |Omega| 1.2 %, v_T 2.8 %, "
                   "IoU 0.951; box 1.22 deg, 2.3 %, v_T 9.5 %, IoU 0.858")
def test_from_its_own_flow_every_body_is_within_the_tolerances():
    r = _run("combined_bodies_core", exact=False)
    assert r["count_ok"], r
    assert all(_within(b) for b in r["bodies"]), r["bodies"]
