"""Focus of expansion and time to adjacency (Section 3) as networks, against exact truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

import netsim
from netsim.analysis.foe import flow_lines, foe_least_squares, foe_ransac, with_outliers
from netsim.relations import RELATIONS, Axis, Sources, Space
from netsim.rundir import run_experiment
from netsim.spec.config import load_config
from netsim.stimuli.scenes import plane_approach, random_points, translation_flow

CONFIGS = ["configs/foe_plane.yaml", "configs/foe_points.yaml", "configs/foe_motorcycle.yaml"]


def run_foe(config, flow=None, steps=5):
    """FOE readout after the network's 5-step pipeline; ``flow`` replaces the input."""
    sim = netsim.load(config)
    if flow is not None:
        pop = sim.model.populations["flow"]
        pop.state[0], pop.state[1] = flow[..., 0], flow[..., 1]
    sim.step(steps)
    best = sim.model.readouts["foe_star"].read().best
    truth = sim.stimulus.meta["truth"]
    return sim, best, float(np.hypot(best[0] - truth["foe_x"], best[1] - truth["foe_y"]))


def _theta_axis(n=360):
    return Axis("theta", -np.pi / 2, np.pi / 2 - np.pi / n, n)


def test_angle_convention_theta_is_the_normal():
    rng = np.random.default_rng(0)
    x, y = rng.uniform(0, 100, 50), rng.uniform(0, 100, 50)
    u, v = rng.normal(size=50), rng.normal(size=50)
    space = Space((Axis("r", -200, 200, 801), _theta_axis()))
    src = Sources((u, v), (x, y), np.ones(50), np.arange(50))
    params = {"origin": [0.0, 0.0], "min_speed": 1e-9}
    votes = RELATIONS["flow_line"].fn(src, space, params)
    r, theta = votes.points[0][:, 0], votes.points[1][:, 0]
    # (cos, sin) of theta is perpendicular to the flow: tan(theta) = -u/v ...
    assert np.allclose(u * np.cos(theta) + v * np.sin(theta), 0.0, atol=1e-12)
    assert np.allclose(np.tan(theta), -u / v)
    # ... so r = x cos + y sin is the signed distance of the line through (x, y).
    assert np.allclose(r, x * np.cos(theta) + y * np.sin(theta))
    # theta lies in the axis's half-open period [lo - step/2, lo - step/2 + pi).
    step = np.pi / 360
    assert np.all(theta >= -np.pi / 2 - step / 2) and np.all(theta < np.pi / 2 - step / 2)
    # The paper's tan(theta) = u/v would make (cos, sin) the direction, not the normal.
    paper = np.arctan(u / v)
    assert not np.allclose(u * np.cos(paper) + v * np.sin(paper), 0.0)


def test_radial_flow_puts_lines_on_the_circle_through_the_origin():
    seq = random_points(n_points=300, size=64, foe=(20.0, 40.0))
    lines = flow_lines(seq.flow[0])
    theta = np.arctan2(lines[:, 1], lines[:, 0])
    r = lines[:, 2]
    # r = 2a cos + 2b sin with (2a, 2b) the FOE: feet of the normals on the circle.
    assert np.allclose(r, 20.0 * np.cos(theta) + 40.0 * np.sin(theta), atol=1e-9)
    feet = r[:, None] * np.stack([np.cos(theta), np.sin(theta)], 1)
    assert np.allclose(np.hypot(*(feet - [10.0, 20.0]).T), np.hypot(10.0, 20.0))


def test_ab_parametrisation_is_the_papers_half_foe():
    space_px = Space((Axis("foe_x", 0, 100, 201), Axis("foe_y", 0, 100, 201)))
    space_ab = Space((Axis("a", 0, 50, 201), Axis("b", 0, 50, 201)))
    theta = np.linspace(-1.5, 1.5, 40)
    r = 30.0 * np.cos(theta) + 70.0 * np.sin(theta)  # lines through (30, 70)
    src = Sources((), (r, theta), np.ones(40), np.arange(40))
    fn = RELATIONS["foe_from_lines"].fn
    px = fn(src, space_px, {"origin": [0.0, 0.0], "parametrisation": "foe"})
    ab = fn(src, space_ab, {"origin": [0.0, 0.0], "parametrisation": "ab"})
    assert sum(len(g.rows) for g in px) == 40
    for gp, ga in zip(px, ab):  # the same lines, enumerated along the same axis
        assert np.array_equal(gp.rows, ga.rows)
        for vp, va in zip(gp.points, ga.points):
            vp, va = np.broadcast_arrays(vp, va)
            assert np.allclose(vp / 2, va, atol=1e-9)
        # The (a, b) lines r/2 = a cos + b sin all pass through (15, 35).
        a, b = np.broadcast_arrays(*ga.points)
        t = theta[ga.rows][:, None]
        res = a * np.cos(t) + b * np.sin(t) - (r[ga.rows] / 2)[:, None]
        assert np.allclose(res, 0.0, atol=1e-9)


@pytest.mark.parametrize("config", CONFIGS)
def test_foe_from_exact_flow_within_half_a_pixel(config):
    _, _, err = run_foe(config)
    assert err <= 0.5


@pytest.mark.parametrize("config", CONFIGS)
def test_foe_with_half_the_vectors_random_within_one_pixel(config):
    sim = netsim.load(config)
    flow = with_outliers(sim.stimulus.flow[0], 0.5, seed=1)
    _, _, err = run_foe(config, flow)
    assert err <= 1.0


def test_baselines_find_the_foe_on_clean_data_and_least_squares_breaks_on_outliers():
    seq = plane_approach(size=64, foe=(30.0, 25.0))
    clean = flow_lines(seq.flow[0], min_speed=1e-6)
    assert np.allclose(foe_least_squares(clean), [30.0, 25.0], atol=1e-6)
    noisy = flow_lines(with_outliers(seq.flow[0], 0.5, seed=2), min_speed=1e-6)
    assert np.hypot(*(foe_least_squares(noisy) - [30.0, 25.0])) > 1.0
    assert np.hypot(*(foe_ransac(noisy) - [30.0, 25.0])) < 0.5


def test_time_to_adjacency_within_two_percent_for_the_plane():
    sim = netsim.load("configs/tta_plane.yaml")
    sim.step(7)
    t = sim.model.readouts["tta_star"].read().best[0]
    truth = sim.stimulus.meta["truth"]["t"]
    assert truth == pytest.approx((1000.0 - 20.0) / 20.0)
    assert abs(t - truth) <= 0.02 * truth
    # Every vector predicts the same t: one bin holds (nearly) all the votes.
    h = np.array(sim["tta"].field("potential"))
    assert h.max() >= 0.9 * h.sum()


def test_time_to_adjacency_of_the_plane_is_constant_in_the_exact_flow():
    seq = plane_approach(size=32, depth=500.0, speed=10.0, foe=(10.0, 20.0))
    f = seq.flow[0]
    y, x = np.mgrid[0:32, 0:32]
    d = np.hypot(x - 10.0, y - 20.0)
    s = np.hypot(f[..., 0], f[..., 1])
    ok = d > 1
    assert np.allclose(d[ok] / s[ok], (500.0 - 10.0) / 10.0)
    # and radial from the FOE for any depth map
    z = np.random.default_rng(0).uniform(200, 900, (16, 16))
    g = translation_flow(z, 50.0, (0.2, -0.1, 1.0), principal=(7.5, 7.5))
    fx, fy = 7.5 + 50.0 * 0.2, 7.5 - 50.0 * 0.1
    yy, xx = np.mgrid[0:16, 0:16]
    assert np.allclose((xx - fx) * g[..., 1] - (yy - fy) * g[..., 0], 0.0, atol=1e-9)


def test_run_directory_reports_the_foe_error(tmp_path):
    exp = load_config("configs/foe_points.yaml", ["figures=[]"])
    result = run_experiment(exp, tmp_path / "run", progress=False)
    entry = result["readouts"]["foe_star"]
    assert entry["axes"] == ["foe_x", "foe_y"]
    assert entry["error_norm"] <= 0.5
    saved = json.loads((tmp_path / "run" / "result.json").read_text())
    assert saved["readouts"]["foe_star"]["truth"] == {"foe_x": 50.0, "foe_y": 75.0}


@pytest.mark.slow
def test_foe_from_horn_schunck_flow_on_the_motorcycle_within_two_pixels():
    sim = netsim.load("configs/foe_motorcycle_hs.yaml")
    sim.run(205)
    best = sim.model.readouts["foe_star"].read().best
    truth = sim.stimulus.meta["truth"]
    assert np.hypot(best[0] - truth["foe_x"], best[1] - truth["foe_y"]) <= 2.0


@pytest.mark.parametrize("theta_bins", [64, 90])
def test_widened_flow_line_votes_wrap_around_the_theta_period(theta_bins):
    """delta 1.5 gives every vector a 3 x 3 box of (r, theta) votes; at theta = -pi/2 the
    box continues at the other end of the period with r negated (the same line), so an
    edge vector casts as many votes as a vector in the middle, mirrored in r."""
    from netsim.builder.builder import build
    from netsim.spec.network import network_from_data

    def votes(u, v):
        spec = network_from_data({"name": "wrap", "retina": [5, 5], "populations": {
            "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
            "lines": {"kind": "parameter", "axes": [
                {"name": "r", "range": [-10, 10], "bins": 41},
                {"name": "theta", "range": [-np.pi / 2, np.pi / 2 - np.pi / theta_bins],
                 "bins": theta_bins}],
                "unit": {"function": "accumulator", "normalise": False},
                "sites": {"votes": {"function": "sum"}}}},
            "links": {"l": {"kind": "constraint", "from": "flow", "fields": ["u", "v"],
                            "to": "lines.votes", "relation": "flow_line", "delta": 1.5}}})
        model = build(spec, kernels="numpy")
        flow = model.populations["flow"]
        flow.state[:] = 0.0
        flow.state[0, 2, 3], flow.state[1, 2, 3] = u, v  # pixel (x, y) = (3, 2)
        return model.links["l"].votes()

    edge = votes(1.0, 0.0)  # theta = atan2(-1, 0) = -pi/2: the first theta bin
    middle = votes(0.0, 1.0)  # theta = 0
    assert edge.sum() == middle.sum() == 9
    cols = np.flatnonzero(edge.sum(axis=0))
    assert sorted(cols.tolist()) == [0, 1, theta_bins - 1]
    # r = x cos + y sin = -2 at theta = -pi/2 (bin 16 of -10..10 step 0.5); wrapped: +2
    r_bins = {c: np.flatnonzero(edge[:, c]).tolist() for c in cols}
    assert r_bins[0] == [15, 16, 17]
    assert r_bins[theta_bins - 1] == [23, 24, 25]  # around r = +2 (bin 24), mirrored
