"""The studies' point functions: the baselines behave as the docs say, and a cell of the
committed tables is what the shipped sweep file computes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, write

from netsim.spec.config import load_config
from netsim.sweep.runner import run_sweep
from netsim.sweep.studies import foe_outliers, rigid_noise


def _rigid(method, ratio=0.0, sigma=0.0, seed=0):
    return rigid_noise(None, Path("."), {"method": method, "ratio": ratio, "sigma": sigma,
                                         "scene": "tracks"}, seed)


def test_least_squares_breaks_with_noise_vectors_and_ransac_does_not():
    for seed in range(3):
        clean = _rigid("lstsq", seed=seed)
        assert clean["omega_deg"] < 1e-9 and clean["v_T_rel"] < 1e-9  # exact data
        noisy = _rigid("lstsq", ratio=1.0, seed=seed)
        assert noisy["omega_deg"] > 0.5 and noisy["v_T_rel"] > 0.1
        robust = _rigid("ransac", ratio=1.0, seed=seed)
        assert robust["omega_deg"] < 1e-9 and robust["magnitude_rel"] < 1e-9
    # Gaussian noise: both move off zero, by a similar amount
    a, b = _rigid("lstsq", sigma=0.01, seed=1), _rigid("ransac", sigma=0.01, seed=1)
    assert 1e-3 < a["omega_deg"] < 1 and 1e-3 < b["omega_deg"] < 1


def test_foe_baselines_on_exact_and_corrupted_flow():
    exp = load_config(ROOT / "configs" / "foe_plane.yaml")
    params = {"flow": "truth"}
    ls0 = foe_outliers(exp, Path("."), {**params, "method": "least_squares", "fraction": 0.0}, 0)
    ls = foe_outliers(exp, Path("."), {**params, "method": "least_squares", "fraction": 0.5}, 0)
    rs = foe_outliers(exp, Path("."), {**params, "method": "ransac", "fraction": 0.5}, 0)
    net = foe_outliers(exp, Path("."), {**params, "method": "network", "fraction": 0.5}, 0)
    assert ls0["error_px"] < 1e-9 and ls["error_px"] > 1.0
    assert rs["error_px"] < 0.05 and net["error_px"] < 0.05  # docs: <= 0.0162 px, 5 seeds


@pytest.mark.slow
def test_a_cell_of_the_committed_noise_table_is_the_sweeps(tmp_path):
    """The 4:1 velocity-pairs cell of docs/figures/rigid/noise_ratio.md, from the shipped
    sweep file cut down to that cell (5 network runs, about 15 s)."""
    text = (ROOT / "configs" / "sweeps" / "noise_ratio.yaml").read_text()
    text = text.replace("config: ../experiment1.yaml",
                        f"config: {ROOT / 'configs' / 'experiment1.yaml'}")
    text = text.replace("point.ratio: [0.0, 0.5, 1.0, 2.0, 4.0]", "point.ratio: [4.0]")
    text = text.replace("point.method: [pair, great_circle, velocity_pairs, lstsq, ransac]",
                        "point.method: [velocity_pairs]")
    path = write(tmp_path / "cell.yaml", text)
    res = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    vals = [r["omega_deg"] for r in res["rows"]]
    assert len(vals) == 5
    cell = f"{np.median(vals):.3g} ({np.max(vals):.3g})"
    table = (ROOT / "docs" / "figures" / "rigid" / "noise_ratio.md").read_text()
    row = next(ln for ln in table.splitlines() if ln.startswith("| 4:1 |"))
    assert row.split("|")[4].strip() == cell == "5.44 (30.3)"


def _count_point(min_visible, seed, steps=0, max_draws=50):
    from netsim.paper.combined import SMALL_FINE
    from netsim.sweep.studies import combined_count

    exp = load_config(ROOT / "configs" / "combined_two_bodies.yaml", SMALL_FINE + [
        "network=../networks/combined_bodies_frozen_fill.yaml"])
    return combined_count(exp, Path("."), {"n_bodies": 2, "steps": steps, "texture": "gravel",
                                           "min_visible": min_visible,
                                           "max_draws": max_draws}, seed)


def test_the_count_point_redraws_until_every_body_is_visible():
    # seeds whose first draw has a body under 10 % of the image take more draws, and the
    # scene kept has every body on at least that share (counted independently here from
    # a fresh render of the same draw)
    from netsim.stimuli.scenes3d import random_bodies, render_scene

    draws = []
    for seed in range(6):
        m = _count_point(0.10, seed)
        assert m["min_visible_px"] >= 0.10 * 32 * 32
        bodies = random_bodies(2, np.random.default_rng([seed, m["draws"] - 1]))
        labels = render_scene(bodies, n_frames=2, image_size=(32, 32),
                              focal_length=32.0).meta["labels"][0]
        assert np.bincount(labels.ravel(), minlength=3)[1:].min() == m["min_visible_px"]
        assert m["n_true"] == 2 and m["n_found"] == 0 and not m["count_ok"]  # 0 steps
        draws.append(m["draws"])
    assert max(draws) > 1  # the rule was exercised
    from netsim.errors import NetsimError

    with pytest.raises(NetsimError, match="max_draws"):
        _count_point(0.9, 0, max_draws=3)  # no two bodies each cover 90 % of an image
