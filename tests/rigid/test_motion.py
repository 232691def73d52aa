"""The rigid-body motion model (2.3)-(2.8), (4.2), (4.6): velocities and accelerations, the
integrated rotation, the screw axis, and the change of origin.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from netsim.rigid import (
    advance_origin,
    change_origin,
    least_squares_motion,
    origin_track,
    rigid_acceleration,
    rigid_poses,
    rigid_velocity,
    screw_axis,
)
from netsim.stimuli.rigid import rigid_tracks

vectors = st.lists(st.floats(-10, 10), min_size=3, max_size=3).map(np.array)


# ------------------------------------------------------------------ motion model


def test_velocity_and_acceleration_match_derivatives_of_the_trajectory():
    # General case: dOmega not parallel to Omega (integrated), a_b != 0.  The analytic
    # (2.5) and (2.8) must equal central differences of the sampled positions.
    rng = np.random.default_rng(5)
    x_b0, v_b, W = rng.normal(size=3), rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.3
    a_b, dW = rng.normal(size=3) * 0.05, rng.normal(size=3) * 0.05
    rho0 = rng.normal(size=(7, 3))
    t, h = 1.7, 1e-3
    poses = rigid_poses([t - h, t, t + h], x_b0, v_b, W, a_b, dW)
    x = poses.positions(rho0)
    v_fd = (x[2] - x[0]) / (2 * h)
    a_fd = (x[2] - 2 * x[1] + x[0]) / h**2
    v = rigid_velocity(x[1], poses.origins[1], poses.v_b[1], poses.Omega[1])
    a = rigid_acceleration(x[1], poses.origins[1], poses.Omega[1], a_b, dW)
    np.testing.assert_allclose(v, v_fd, atol=1e-6)
    np.testing.assert_allclose(poses.velocities(rho0)[1], v, atol=1e-12)
    np.testing.assert_allclose(a, a_fd, atol=1e-5)


def test_integrated_rotation_matches_composed_small_rotations():
    # Independent integration: 20000 midpoint steps of exp([Omega(t)] h) composed.
    W, dW = np.array([0.2, -0.1, 0.3]), np.array([0.05, 0.1, -0.02])
    T, n = 3.0, 20000
    h = T / n
    steps = Rotation.from_rotvec((W + dW * ((np.arange(n) + 0.5) * h)[:, None]) * h).as_matrix()
    R = np.eye(3)
    for step in steps:
        R = step @ R
    got = rigid_poses([0.0, T], np.zeros(3), np.zeros(3), W, None, dW).rotations[1]
    np.testing.assert_allclose(got, R, atol=1e-7)
    # Parallel dOmega: the closed form is a rotation by the integral of the magnitude.
    axis = np.array([0.0, 0.6, 0.8])
    got = rigid_poses([2.0], np.zeros(3), np.zeros(3), 0.1 * axis, None, 0.05 * axis).rotations[0]
    np.testing.assert_allclose(got, Rotation.from_rotvec(axis * (0.2 + 0.1)).as_matrix())


@settings(max_examples=200, deadline=None)
@given(x_b=vectors, v_b=vectors, W=vectors)
def test_screw_axis_velocity_is_parallel_to_omega(x_b, v_b, W):
    speed = np.linalg.norm(W)
    if speed < 1e-2:
        return
    axis = screw_axis(x_b, v_b, W)
    scale = np.linalg.norm(v_b) + speed * (np.linalg.norm(x_b) + 1)
    for s in (0.0, 1.0, -3.5):  # every point of the line, not only p
        q = axis.point + s * axis.direction
        vq = rigid_velocity(q, x_b, v_b, W)
        assert np.linalg.norm(np.cross(vq, axis.direction)) <= 1e-9 * scale
        np.testing.assert_allclose(vq @ axis.direction, axis.translation, atol=1e-9 * scale)
    # p is the axis point nearest x_b; the along-axis speed is common to all points.
    assert abs((axis.point - x_b) @ W) <= 1e-9 * scale * speed
    np.testing.assert_allclose(axis.translation, v_b @ W / speed, atol=1e-12 * scale)
    # Same axis from another origin.
    other = x_b + np.array([1.0, -2.0, 0.5])
    axis2 = screw_axis(other, change_origin(x_b, v_b, W, other), W)
    assert np.linalg.norm(np.cross(axis2.point - axis.point, W)) <= 1e-8 * scale * speed
    np.testing.assert_allclose(axis2.translation, axis.translation, atol=1e-9 * scale)


def test_screw_axis_of_pure_translation_is_undefined():
    axis = screw_axis([0, 0, 0], [3.0, 4.0, 0], [0, 0, 0])
    assert np.isnan(axis.point).all() and np.isnan(axis.direction).all()
    assert axis.translation == 5.0


def test_change_origin_describes_the_same_field_and_origin_track_is_4_2():
    rng = np.random.default_rng(2)
    x_b, v_b, W = rng.normal(size=(3, 3))
    new = rng.normal(size=3)
    x = rng.normal(size=(10, 3))
    np.testing.assert_allclose(
        rigid_velocity(x, new, change_origin(x_b, v_b, W, new), W), rigid_velocity(x, x_b, v_b, W)
    )
    v_est = rng.normal(size=(5, 3))
    track = origin_track(v_est, 0.5, x_b0=[1.0, 2.0, 3.0])
    expected = [np.array([1.0, 2.0, 3.0])]
    for k in range(4):
        expected.append(advance_origin(expected[-1], v_est[k], 0.5))
    np.testing.assert_allclose(track, expected)


def test_4_6_holds_exactly_at_the_origins_produced_by_4_2():
    # A body spinning about its own centre, described from the viewer's origin advanced by
    # (4.2) with the per-frame v_T: the origin leaves the body-fixed point (Euler step of a
    # circle), but (4.6) stays exact with v_T = the field's velocity at the new origin.
    tr = rigid_tracks(x_b="centre", n_frames=6, rng=3, angular_velocity=(0.1, 0.2, -0.1))
    truth = tr.meta["truth"]
    x_b = np.zeros(3)
    for k in range(tr.n_frames):
        v_T = change_origin(truth["x_b"][k], truth["v_b"][k], truth["Omega"][k], x_b)
        est_v, est_W, res = least_squares_motion(tr.positions[k] - x_b, tr.velocities[k])
        np.testing.assert_allclose(est_v, v_T, atol=1e-10)
        np.testing.assert_allclose(est_W, truth["Omega"][k], atol=1e-10)
        x_b = advance_origin(x_b, est_v, tr.meta["dt"])
