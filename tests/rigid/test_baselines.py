"""The baselines the paper's network is measured against: least squares on the design
matrix (exact on noise-free records) and RANSAC among one-to-one noise.
"""

from __future__ import annotations

import numpy as np
import pytest
from _rigid_motions import MOTIONS

from netsim.rigid import (
    design_matrix,
    least_squares_motion,
    ransac_motion,
)
from netsim.stimuli.rigid import rigid_tracks

# ------------------------------------------------------------------ baselines


def test_design_matrix_is_the_cross_product():
    rng = np.random.default_rng(9)
    rho = rng.normal(size=(8, 3))
    p = rng.normal(size=6)
    np.testing.assert_allclose(design_matrix(rho) @ p, (p[:3] + np.cross(p[3:], rho)).ravel())


@pytest.mark.parametrize("k", range(len(MOTIONS)))
def test_least_squares_is_exact_on_noise_free_records(k):
    tr = rigid_tracks(**MOTIONS[k], n_frames=2, rng=k)
    truth = tr.meta["truth"]
    rho = tr.positions[1] - truth["x_b"][1]
    v_b, W, residuals = least_squares_motion(rho, tr.velocities[1])
    scale = np.sqrt(np.mean(np.sum(tr.velocities[1] ** 2, -1)))
    np.testing.assert_allclose(v_b, truth["v_b"][1], atol=1e-10 * scale)
    np.testing.assert_allclose(W, truth["Omega"][1], atol=1e-10 * np.linalg.norm(W))
    assert residuals.max() < 1e-10 * scale


@pytest.mark.parametrize("k", range(0, 20, 2))
def test_ransac_recovers_the_motion_among_one_to_one_noise(k):
    tr = rigid_tracks(**MOTIONS[k], n_frames=1, noise_ratio=1.0, n_points=150, rng=k)
    truth = tr.meta["truth"]
    rho = tr.positions[0] - truth["x_b"][0]
    scale = np.sqrt(np.mean(np.sum(tr.velocities[0][tr.labels == 0] ** 2, -1)))
    v_b, W, inliers = ransac_motion(rho, tr.velocities[0], 1e-6 * scale, rng=k)
    np.testing.assert_allclose(v_b, truth["v_b"][0], atol=1e-9 * scale)
    np.testing.assert_allclose(W, truth["Omega"][0], atol=1e-9 * np.linalg.norm(W))
    np.testing.assert_array_equal(inliers, tr.labels == 0)
    # Least squares is pulled away by the same noise.
    v_ls, W_ls, _ = least_squares_motion(rho, tr.velocities[0])
    assert np.linalg.norm(W_ls - W) > 1e-3 * np.linalg.norm(W)
