"""The combined flow-and-motion network (networks/combined.yaml, issue 10 items 3 and 5).

Fast tests run a 32 x 32 one_body scene: every stage steps from the first steps on, the
point-following is the bilinear sample of the previous step's fields, the feedback switch
turns every mask off.  The slow tests run the 128 x 128 scenes of docs/combined.md: the
smoothing cut with the true labels' marks lowers the boundary error and removing the cut
brings it back; the acceptance of issue 10 (feedback against none, the motion errors) is
asserted as it stands and marked xfail(strict) with the numbers measured, so the day it
holds the marks must go.
"""

from __future__ import annotations

import numpy as np
import pytest

import netsim
from netsim.paper.combined import (
    FEEDBACK_OFF,
    SMALL,
    compare_feedback,
    deleted_links,
    flow_errors,
    motion_errors,
    oracle_cut,
)

ONE = "configs/combined_one_body.yaml"
TWO = "configs/combined_two_bodies.yaml"


def units(sim):
    return [n for n, p in sim.model.populations.items() if p.unit is not None]


def test_every_population_steps_from_the_first_steps_no_stage_waits_for_convergence():
    sim = netsim.load(ONE, SMALL)
    first = {}
    for step in range(1, 13):
        sim.step()
        for name in sim.last_evaluated:
            first.setdefault(name, step)
    # The longest chain image -> gradient -> flow -> rec -> follow -> accel -> omega ->
    # T -> members -> gate is ten populations; each starts the step after its input.
    assert set(first) == set(units(sim))
    assert max(first.values()) <= 10, first
    # and keeps stepping while the flow relaxes (nothing is run to convergence first):
    sim.step()
    assert {"flow0", "flow1", "flow2", "rec0", "follow1", "follow2", "accel", "omega",
            "Tx"} <= set(sim.last_evaluated)


def test_point_following_is_the_bilinear_sample_of_the_previous_step():
    from scipy import ndimage

    sim = netsim.load(ONE, SMALL)
    sim.step(20)
    pops = sim.model.populations
    before = {n: p.state.copy() for n, p in pops.items()}

    def field(pop, f):
        return before[pop][pops[pop].index[f]]

    sim.step()
    H, W = pops["flow0"].shape
    rows, cols = np.indices((H, W), dtype=float)
    r1, c1 = rows + field("flow0", "v"), cols + field("flow0", "u")
    inside = (r1 >= 0) & (r1 <= H - 1) & (c1 >= 0) & (c1 <= W - 1)
    for f in ("vx", "vy", "vz"):
        want = ndimage.map_coordinates(field("rec1", f), [r1, c1], order=1, mode="nearest")
        np.testing.assert_allclose(sim["follow1"].field(f), want, atol=1e-12)
    np.testing.assert_array_equal(sim["follow1"].field("inside"), inside)
    # the second displacement: flow1 at x + d1, and v3 = rec2 at x + d1 + d2
    d2u = ndimage.map_coordinates(field("flow1", "u"), [r1, c1], order=1, mode="nearest")
    np.testing.assert_allclose(sim["path1"].field("u"), d2u, atol=1e-12)
    r2 = rows + field("flow0", "v") + field("path1", "v")
    c2 = cols + field("flow0", "u") + field("path1", "u")
    want = ndimage.map_coordinates(field("rec2", "vx"), [r2, c2], order=1, mode="nearest")
    np.testing.assert_allclose(sim["follow2"].field("vx"), want, atol=1e-12)
    # a1 = v2 - v1, a2 = v3 - v2 of the previous step's records, where all three are sure
    valid = sim["accel"].field("valid") > 0
    a1 = field("follow1", "vx") - field("rec0", "vx")
    a2 = field("follow2", "vx") - field("follow1", "vx")
    assert valid.sum() > 0.5 * valid.size
    np.testing.assert_allclose(sim["accel"].field("a1x")[valid], a1[valid], atol=1e-12)
    np.testing.assert_allclose(sim["accel"].field("a2x")[valid], a2[valid], atol=1e-12)


def test_the_feedback_switch_turns_every_mask_off_and_changes_nothing_else():
    on = netsim.load(ONE, SMALL)
    off = netsim.load(ONE, SMALL + [FEEDBACK_OFF])
    a, b = on.experiment.network, off.experiment.network
    assert set(a.populations) == set(b.populations) and set(a.links) == set(b.links)
    differ = [n for n in a.populations if a.populations[n] != b.populations[n]]
    assert differ == ["gate"]
    ua, ub = a.populations["gate"].unit, b.populations["gate"].unit
    assert ua.function == ub.function and ua.params["enabled"] and not ub.params["enabled"]
    assert dict(ua.params, enabled=False) == dict(ub.params)
    assert all(a.links[n] == b.links[n] for n in a.links)
    masked = [m.family.name for m in off.model.masks]
    assert sorted(masked) == ["Tx_votes", "Ty_votes", "Tz_votes", "avg0", "avg1", "avg2",
                              "omega_votes"]
    cut_on = 0
    for _ in range(40):
        on.step()
        off.step()
        for m in off.model.masks:  # every link that exists and every source enabled
            fam = m.family
            assert (fam.enabled | ~getattr(fam, "exists", True)).all(), fam.name
        cut_on = max(cut_on, deleted_links(on))
    assert deleted_links(off) == 0
    assert cut_on > 0  # with the switch on the same steps delete links


def test_depth_fields_need_a_stimulus_with_depth_and_a_window_as_long(cli, tmp_path):
    rc, out, err = cli("validate", ONE, "--set", "stimulus={kind: sinusoid1, n_frames: 4}")
    assert rc == 2 and "has no depth" in err and len(err.strip().splitlines()) == 1
    rc, out, err = cli("run", ONE, "--out", tmp_path / "r", "--set",
                       "input.depth_fields=[z0, z1]")
    assert rc == 2 and "2 depth fields for a window of 4 frames" in err
    assert not (tmp_path / "r").exists() or not any((tmp_path / "r").iterdir())


def test_frames_and_depth_arrive_together():
    sim = netsim.load(ONE, SMALL)
    seq = sim.stimulus
    img = sim["image"]
    for k in range(4):
        np.testing.assert_array_equal(img.field(f"f{k}"), seq.frames[k])
        np.testing.assert_array_equal(img.field(f"z{k}"), seq.depth[k])


# ------------------------------------------------------------------ 128 x 128 scenes

STEPS = 300


def _run(config, extra=(), oracle=False, drop_cut=False):
    sim = netsim.load(config, list(extra))
    if oracle:
        oracle_cut(sim, body=1)
    if drop_cut:  # the smoothing masks removed: every smoothing link back, masks gone
        sim.model.masks[:] = [m for m in sim.model.masks if m.per_source]
        for k in range(3):
            fam = sim.model.links[f"avg{k}"]
            fam.set_enabled(np.ones_like(fam.enabled))
    sim.step(STEPS)
    return dict(flow_errors(sim), deleted=deleted_links(sim), **motion_errors(sim))


@pytest.fixture(scope="module")
def one_body_oracle():
    return {"off": _run(ONE, [FEEDBACK_OFF]), "oracle": _run(ONE, oracle=True),
            "oracle_no_cut": _run(ONE, oracle=True, drop_cut=True)}


@pytest.mark.slow
def test_cutting_smoothing_links_at_the_true_boundary_lowers_the_boundary_error(
        one_body_oracle):
    r = one_body_oracle
    # measured (300 steps, lambda 10): band 0.758 px off, 0.604 px cut; interior 0.324, 0.299
    assert r["oracle"]["deleted"] > 1000
    assert r["oracle"]["band"] <= 0.85 * r["off"]["band"]
    assert r["oracle"]["interior"] <= 1.02 * r["off"]["interior"]


@pytest.mark.slow
def test_removing_the_smoothing_mask_brings_the_boundary_error_back(one_body_oracle):
    r = one_body_oracle
    assert r["oracle_no_cut"]["deleted"] == 0
    assert r["oracle_no_cut"]["band"] >= 1.15 * r["oracle"]["band"]


ACCEPTANCE_XFAIL = (
    "measured (docs/combined.md, 300 steps): band error with feedback -0.9 % (one_body), "
    "+4.0 % (two_bodies), target -30 %; the acceleration axis from Horn-Schunck flow 60 deg "
    "and 72 deg off, |Omega| 86 % and 41 % off, v_T 2.2 and 3.5 RMS point speeds off, so the "
    "members are not the body")


@pytest.fixture(scope="module")
def feedback_runs():
    return {name: compare_feedback(cfg, STEPS) for name, cfg in (("one", ONE), ("two", TWO))}


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=ACCEPTANCE_XFAIL)
@pytest.mark.parametrize("scene", ["one", "two"])
def test_feedback_lowers_the_boundary_error_by_30_percent(feedback_runs, scene):
    r = feedback_runs[scene]
    assert r["band_change"] <= -0.30
    assert r["interior_change"] <= 0.02


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=ACCEPTANCE_XFAIL)
@pytest.mark.parametrize("scene", ["one", "two"])
def test_motion_from_image_derived_flow_is_within_the_issue_tolerances(feedback_runs, scene):
    m = feedback_runs[scene]["feedback"]
    assert m["axis_deg"] <= 2.0
    assert m["magnitude_rel"] <= 0.03
    assert m["v_T_rel"] <= 0.03


@pytest.mark.parametrize("argv, named", [
    (["one_body", "--set", "stimulus.textures=[gravel]"], "stimulus.textures"),
    (["no_such_scene"], "combined_no_such_scene.yaml"),
])
def test_a_mistake_on_its_command_line_is_one_line_and_exit_2(argv, named):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "netsim.paper.combined", *argv, "--small",
                           "--steps", "1", "--runs", "feedback"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert named in proc.stderr
