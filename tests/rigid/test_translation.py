"""Magnitude and translation (4.7)-(4.9): each record's line in (|Omega|, v_T) passes through
the true parameters, and the components' magnitudes agree.
"""

from __future__ import annotations

import numpy as np
import pytest
from _rigid_motions import MOTIONS

from netsim.rigid import (
    agree_magnitudes,
    fold_hemisphere,
    line_coefficients,
    predicted_velocity,
    resolve_sign,
    translation_lines,
)
from netsim.stimuli.rigid import rigid_tracks

# ------------------------------------------------------------------ magnitude, translation


@pytest.mark.parametrize("k", range(0, 20, 4))
def test_translation_lines_meet_at_the_true_parameters(k):
    tr = rigid_tracks(**MOTIONS[k], n_frames=3, rng=k)
    truth = tr.meta["truth"]
    rho = tr.positions[2] - truth["x_b"][2]
    W = truth["Omega"][2]
    speed = np.linalg.norm(W)
    omega = W / speed
    folded, sign = fold_hemisphere(omega)
    mags = np.array([-speed, 0.5 * speed, speed])
    lines = translation_lines(rho, tr.velocities[2], folded, mags)
    assert lines.shape == (tr.n_points, 3, 3)
    true_column = 0 if sign < 0 else 2  # folded = -omega puts the meeting at -|Omega|
    np.testing.assert_allclose(lines[:, true_column], np.broadcast_to(truth["v_b"][2],
                                                                      (tr.n_points, 3)),
                               atol=1e-12)
    assert np.ptp(lines[:, 1], axis=0).max() > 1e-3  # elsewhere the lines do not meet
    b, m = line_coefficients(rho, tr.velocities[2], folded)
    np.testing.assert_allclose(b + mags[1] * m, lines[:, 1])
    found = mags[true_column]
    signed, magnitude = resolve_sign(folded, found)
    np.testing.assert_allclose(signed * magnitude, W, atol=1e-12)
    np.testing.assert_allclose(predicted_velocity(rho, signed, magnitude, truth["v_b"][2]),
                               tr.velocities[2], atol=1e-12)


def test_agree_magnitudes():
    mean, spread, agree = agree_magnitudes([0.2, 0.2, 0.26], weights=[1, 1, 2])
    assert mean == pytest.approx(0.23) and spread == pytest.approx(0.06) and not agree
    assert agree_magnitudes([0.2, 0.21, 0.2], tolerance=0.02)[2]
