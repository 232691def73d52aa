"""Recursive filtering (Experiment 2): residuals against the true motion, the tolerance's
chi law, the default scale, and precision / recall.
"""

from __future__ import annotations

import numpy as np
import pytest
from _rigid_motions import MOTIONS
from scipy import stats

from netsim.rigid import (
    consistent,
    precision_recall,
    rigid_residuals,
    velocity_spread,
)
from netsim.stimuli.rigid import rigid_tracks

# ------------------------------------------------------------------ recursive filtering


@pytest.mark.parametrize("k", range(len(MOTIONS)))
def test_recursive_filtering_with_true_parameters_and_one_to_one_noise(k):
    tr = rigid_tracks(**MOTIONS[k], n_frames=3, noise_ratio=1.0, rng=k)
    truth = tr.meta["truth"]
    for t in range(tr.n_frames):
        mask = consistent(tr.positions[t], tr.velocities[t], truth["x_b"][t], truth["v_b"][t],
                          truth["Omega"][t])
        precision, recall = precision_recall(mask, tr.labels)
        assert precision >= 0.99 and recall >= 0.99


def test_filtering_tolerance_matches_the_documented_chi_law():
    # Velocity noise sigma per component: the body's residuals are sigma * chi_3, so a
    # tolerance of c sigma / scale keeps P(chi_3 <= c) of them.
    sigma_fraction = 0.01
    tr = rigid_tracks(n_points=4000, n_frames=1, velocity_noise=sigma_fraction, rng=1)
    truth = tr.meta["truth"]
    sigma, rms = tr.meta["velocity_sigma"], tr.meta["rms_speed"]
    res = rigid_residuals(tr.positions[0], tr.velocities[0], truth["x_b"][0], truth["v_b"][0],
                          truth["Omega"][0])
    np.testing.assert_allclose(np.std(res) / sigma, stats.chi(3).std(), rtol=0.05)
    for c in (1.5, 3.4):
        mask = consistent(tr.positions[0], tr.velocities[0], truth["x_b"][0], truth["v_b"][0],
                          truth["Omega"][0], tolerance=c * sigma / rms, scale=rms)
        _, recall = precision_recall(mask, tr.labels)
        assert abs(recall - stats.chi(3).cdf(c)) < 0.02
    # Zero-confidence records are never marked.
    conf = np.zeros(tr.n_points)
    assert not consistent(tr.positions[0], tr.velocities[0], truth["x_b"][0], truth["v_b"][0],
                          truth["Omega"][0], confidence=conf).any()


def test_default_filter_scale_ignores_a_common_translation():
    # The default scale is the spread of the predicted velocities, so adding a large
    # common velocity to the motion and to every record changes nothing; a
    # speed-relative scale would let noise vectors through.
    tr = rigid_tracks(n_points=400, n_frames=1, noise_ratio=1.0, rng=6)
    truth = tr.meta["truth"]
    args = (truth["x_b"][0], truth["v_b"][0], truth["Omega"][0])
    mask = consistent(tr.positions[0], tr.velocities[0], *args)
    shift = np.array([50.0, -20.0, 30.0])
    shifted = consistent(tr.positions[0], tr.velocities[0] + shift, args[0], args[1] + shift,
                         args[2])
    np.testing.assert_array_equal(mask, shifted)
    assert precision_recall(mask, tr.labels) == (1.0, 1.0)
    rms = np.sqrt(np.mean(np.sum((tr.velocities[0] + shift) ** 2, -1)))
    loose = consistent(tr.positions[0], tr.velocities[0] + shift, args[0], args[1] + shift,
                       args[2], scale=rms)
    assert precision_recall(loose, tr.labels)[0] < 0.9
    np.testing.assert_allclose(velocity_spread(tr.velocities[0][tr.labels == 0] + shift),
                               velocity_spread(tr.velocities[0][tr.labels == 0]))


def test_precision_recall_edge_cases():
    assert precision_recall([False, False], [0, -1]) == (1.0, 0.0)
    assert precision_recall([True, False], [1, 1], body=1) == (1.0, 0.5)
    assert precision_recall([False], [-1]) == (1.0, 1.0)
