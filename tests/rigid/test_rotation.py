"""The rotation axis (4.3)-(4.5): accelerations perpendicular to it, the pair method, the
hemisphere fold and its plane, great circles and the axial mean.
"""

from __future__ import annotations

import numpy as np
import pytest
from _rigid_motions import MOTIONS, unit_vector
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.rigid import (
    accelerations,
    axial_mean,
    axis_angle,
    fold_hemisphere,
    great_circle,
    great_circle_plane,
    normal_axis,
    omega_to_plane,
    pair_axes,
    pair_axes_paper,
    pair_votes,
    plane_to_omega,
)
from netsim.stimuli.rigid import rigid_tracks

vectors = st.lists(st.floats(-10, 10), min_size=3, max_size=3).map(np.array)


# ------------------------------------------------------------------ rotation direction


@pytest.mark.parametrize("sampling", ["exact", "euler"])
def test_finite_difference_accelerations_are_exactly_perpendicular(sampling):
    # The subtlety: with a_b = 0, dOmega = 0 the omega-component of every body velocity is
    # omega . v_b, so any finite difference is perpendicular to omega whatever dt is.
    rng = np.random.default_rng(11)
    for motion in MOTIONS[:10]:
        dt = float(rng.uniform(0.5, 3.0))
        tr = rigid_tracks(**motion, dt=dt, sampling=sampling, n_frames=5, rng=rng)
        W = np.asarray(motion["angular_velocity"])
        omega = W / np.linalg.norm(W)
        acc = accelerations(tr.velocities, dt)
        cosine = np.abs(acc @ omega) / np.linalg.norm(acc, axis=-1)
        assert cosine.max() < 1e-10
        a1, a2 = acc[:-1], acc[1:]
        _, weight = pair_axes(a1, a2)
        theta = np.linalg.norm(W) * dt
        if sampling == "exact":  # a2 = R(theta) a1
            np.testing.assert_allclose(weight, np.sin(theta), rtol=1e-8)
            np.testing.assert_allclose(np.linalg.norm(a2, axis=-1), np.linalg.norm(a1, axis=-1),
                                       rtol=1e-9)
        else:  # a2 = a1 + dt Omega x a1
            np.testing.assert_allclose(weight, np.sin(np.arctan(theta)), rtol=1e-8)
            np.testing.assert_allclose(np.linalg.norm(a2, axis=-1) / np.linalg.norm(a1, axis=-1),
                                       np.sqrt(1 + theta**2), rtol=1e-9)
        # The unfolded cross product carries the sign of omega.
        raw, _ = pair_axes(a1, a2)
        assert (raw @ omega > 0.999999).all()


def test_perpendicularity_needs_a_fixed_axis_and_no_axial_a_b():
    W = np.array([0.1, 0.2, -0.15])
    omega = W / np.linalg.norm(W)
    base = {"angular_velocity": tuple(W), "n_frames": 4, "rng": 0}
    # dOmega parallel to Omega: still exact.
    acc = accelerations(rigid_tracks(**base, angular_acceleration=tuple(0.01 * omega)).velocities)
    assert np.abs(acc @ omega).max() < 1e-12
    # a_b perpendicular to omega: still exact; a_b along omega: omega . a = omega . a_b.
    perp = np.cross(omega, [1.0, 0, 0]) * 0.01
    acc = accelerations(rigid_tracks(**base, a_b=tuple(perp)).velocities)
    assert np.abs(acc @ omega).max() < 1e-12
    acc = accelerations(rigid_tracks(**base, a_b=tuple(0.01 * omega)).velocities)
    np.testing.assert_allclose(acc @ omega, 0.01, atol=1e-12)
    # A turning axis breaks it.
    acc = accelerations(rigid_tracks(**base, angular_acceleration=(0.0, 0.0, 0.02)).velocities)
    assert np.abs(acc @ omega).max() > 1e-3


@pytest.mark.parametrize("k", range(len(MOTIONS)))
def test_pair_method_recovers_the_axis_of_random_motions(k):
    tr = rigid_tracks(**MOTIONS[k], n_frames=9, rng=k)
    omega, weight = pair_votes(tr.velocities, tr.meta["dt"])
    truth = np.asarray(MOTIONS[k]["angular_velocity"])
    assert omega.shape == (7, tr.n_points, 3) and (omega[..., 0] >= 0).all()
    np.testing.assert_allclose(np.linalg.norm(omega, axis=-1), 1.0, rtol=1e-12)
    assert axis_angle(axial_mean(omega, weight), truth) < 0.1
    assert axis_angle(omega, truth).max() < 0.1  # every single pair, too
    # The alternative constraint: every great circle passes through the axis.
    acc = accelerations(tr.velocities)[0]
    assert axis_angle(normal_axis(acc), truth) < 0.1


def test_paper_4_4_is_not_a_unit_vector():
    rng = np.random.default_rng(0)
    a1 = rng.normal(size=(50, 3))
    a2 = a1 + 0.1 * rng.normal(size=(50, 3))  # nearly parallel, as successive accelerations
    printed = pair_axes_paper(a1, a2)
    omega, weight = pair_axes(a1, a2)
    angle = np.arccos(np.sum(a1 * a2, -1) / np.linalg.norm(a1, axis=-1)
                      / np.linalg.norm(a2, axis=-1))
    np.testing.assert_allclose(np.linalg.norm(printed, axis=-1), np.sin(angle), rtol=1e-9)
    np.testing.assert_allclose(weight, np.sin(angle), rtol=1e-9)
    np.testing.assert_allclose(omega, printed / np.sin(angle)[:, None], rtol=1e-9)
    # Degenerate pairs vote with weight zero, not NaN.
    omega, weight = pair_axes([[1.0, 0, 0], [0, 0, 0]], [[2.0, 0, 0], [1.0, 0, 0]])
    assert (weight == 0).all() and np.isfinite(omega).all()


@settings(max_examples=200, deadline=None)
@given(w=vectors)
def test_hemisphere_fold_and_plane_round_trip(w):
    if np.linalg.norm(w) < 1e-3:
        return
    w = w / np.linalg.norm(w)
    folded, sign = fold_hemisphere(w)
    assert folded[0] >= 0
    np.testing.assert_allclose(folded, sign * w)
    again, _ = fold_hemisphere(-w)
    if w[0] != 0:
        np.testing.assert_allclose(again, folded)
    plane = omega_to_plane(w)
    assert plane @ plane <= 1 + 1e-12
    back, inside = plane_to_omega(plane)
    assert inside
    np.testing.assert_allclose(back, folded, atol=1e-7)


def test_rim_ties_and_outside_points():
    folded, _ = fold_hemisphere([[0.0, -0.6, 0.8], [0.0, 0.0, -1.0], [0.0, 0.6, -0.8]])
    np.testing.assert_allclose(folded, [[0.0, 0.6, -0.8], [0.0, 0.0, 1.0], [0.0, 0.6, -0.8]])
    omega, inside = plane_to_omega([[0.9, 0.9], [0.0, 0.0]])
    assert not inside[0] and inside[1]
    np.testing.assert_allclose(np.linalg.norm(omega, axis=-1), 1.0)
    np.testing.assert_allclose(omega[1], [1.0, 0.0, 0.0])


def test_great_circle_is_the_set_of_perpendicular_axes():
    rng = np.random.default_rng(4)
    a = rng.normal(size=(6, 3))
    n = 180
    circle = great_circle(a, n)
    assert circle.shape == (6, n, 3) and (circle[..., 0] >= 0).all()
    np.testing.assert_allclose(np.linalg.norm(circle, axis=-1), 1.0)
    np.testing.assert_allclose(np.einsum("kni,ki->kn", circle, a), 0.0, atol=1e-12)
    # Dense: any perpendicular axis is within half a step (pi / (2 n)) of a sample.
    for k in range(6):
        for _ in range(20):
            p = np.cross(a[k], rng.normal(size=3))
            assert axis_angle(circle[k], p).min() <= np.degrees(np.pi / (2 * n)) + 1e-9
    np.testing.assert_allclose(great_circle_plane(a, n), circle[..., 1:])


def test_axial_mean_is_sign_blind_and_weighted():
    rng = np.random.default_rng(7)
    truth = unit_vector(rng)
    samples = truth + 0.01 * rng.normal(size=(500, 3))
    samples *= rng.choice([-1.0, 1.0], size=(500, 1))
    assert axis_angle(axial_mean(samples), truth) < 0.2
    # A heavily weighted outlier dominates; zero weight removes it.
    outlier = np.cross(truth, [1.0, 0, 0])
    mixed = np.vstack([samples, outlier])
    weights = np.r_[np.ones(500), 0.0]
    assert axis_angle(axial_mean(mixed, weights), truth) < 0.2
    weights[-1] = 1e6
    assert axis_angle(axial_mean(mixed, weights), outlier) < 0.2
