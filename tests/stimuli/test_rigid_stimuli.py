"""The rigid-body stimulus generator: tracks (Experiments 1, 2) and image + depth sequences."""

from __future__ import annotations

import os

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial.distance import pdist

from netsim.errors import NetsimError
from netsim.rigid import back_project, retinal_coordinates, rigid_acceleration, rigid_velocity
from netsim.stimuli import load_tracks, save_tracks
from netsim.stimuli.rigid import body_points, rigid_images, rigid_tracks, tracks_frames

# ------------------------------------------------------------------ tracks


@pytest.mark.parametrize("shape", ["sphere", "box", "cloud"])
@pytest.mark.parametrize("x_b", ["viewer", "centre"])
def test_exact_tracks_are_rigid_and_follow_the_motion(shape, x_b):
    tr = rigid_tracks(shape=shape, x_b=x_b, n_points=60, n_frames=6, dt=0.7, rng=1,
                      angular_velocity=(0.2, -0.1, 0.3))
    truth = tr.meta["truth"]
    assert tr.positions.shape == (6, 60, 3) and (tr.labels == 0).all()
    # Rigid: all pairwise distances are preserved.
    d0 = pdist(tr.positions[0])
    for t in range(1, 6):
        np.testing.assert_allclose(pdist(tr.positions[t]), d0, rtol=1e-10)
    # Velocities are the rigid field of the stated parameters at every frame.
    for t in range(6):
        np.testing.assert_allclose(
            tr.velocities[t],
            rigid_velocity(tr.positions[t], truth["x_b"][t], truth["v_b"][t], truth["Omega"][t]),
            atol=1e-12,
        )
    np.testing.assert_allclose(truth["x_b"][0], 0.0 if x_b == "viewer" else tr.meta["centre"])
    np.testing.assert_allclose(truth["x_b"], truth["x_b"][0] + np.arange(6)[:, None] * 0.7
                               * np.asarray(truth["v_b"][0]), atol=1e-12)


def test_exact_tracks_are_material_points_with_instantaneous_velocities():
    # Sampled finely, the positions' central differences are the stored velocities;
    # also with a_b and a turning axis (the generator integrates the orientation).
    h = 1e-3
    tr = rigid_tracks(n_points=20, n_frames=3, dt=h, rng=2, a_b=(0.01, 0.0, -0.02),
                      angular_acceleration=(0.03, 0.0, 0.05))
    v_fd = (tr.positions[2] - tr.positions[0]) / (2 * h)
    np.testing.assert_allclose(v_fd, tr.velocities[1], atol=1e-7)
    a_fd = (tr.positions[2] - 2 * tr.positions[1] + tr.positions[0]) / h**2
    truth = tr.meta["truth"]
    a = rigid_acceleration(tr.positions[1], truth["x_b"][1], truth["Omega"][1], truth["a_b"],
                           truth["dOmega"])
    np.testing.assert_allclose(a_fd, a, atol=1e-5)


def test_shapes():
    rng = np.random.default_rng(0)
    sphere = body_points("sphere", 2.0, 500, rng)
    np.testing.assert_allclose(np.linalg.norm(sphere, axis=1), 2.0)
    box = body_points("box", [1.0, 2.0, 3.0], 3000, rng)
    ratio = np.abs(box) / [1.0, 2.0, 3.0]
    np.testing.assert_allclose(ratio.max(axis=1), 1.0)
    assert (ratio <= 1 + 1e-12).all()
    # Area-weighted faces: the two z faces (2 x 4 each) hold 16 / 88 of the area.
    on_z = np.isclose(ratio[:, 2], 1.0).mean()
    assert abs(on_z - 16 / 88) < 0.02
    cloud = body_points("cloud", 1.5, 4000, rng)
    r = np.linalg.norm(cloud, axis=1)
    assert r.max() <= 1.5 and abs(np.mean(r**3) - 1.5**3 / 2) < 0.1  # uniform in volume


def test_euler_sampling_is_the_papers_step():
    tr = rigid_tracks(sampling="euler", n_frames=5, dt=0.5, n_points=30, rng=3,
                      angular_velocity=(0.0, 0.0, 0.4), x_b="centre", v_b=(0.0, 0.0, 0.0))
    np.testing.assert_allclose(tr.positions[1:], tr.positions[:-1] + 0.5 * tr.velocities[:-1])
    truth = tr.meta["truth"]
    r = np.linalg.norm((tr.positions - truth["x_b"][:, None])[..., :2], axis=-1)
    # Each Euler step moves a point off its circle by sqrt(1 + (|Omega| dt)^2).
    np.testing.assert_allclose(r[1:] / r[:-1], np.sqrt(1 + 0.2**2), rtol=1e-12)
    for t in range(5):
        np.testing.assert_allclose(tr.velocities[t], rigid_velocity(
            tr.positions[t], truth["x_b"][t], truth["v_b"][t], truth["Omega"][t]), atol=1e-12)


def test_experiment_2_noise_vectors():
    tr = rigid_tracks(n_points=300, noise_ratio=1.0, n_frames=4, rng=4)
    body, noise = tr.labels == 0, tr.labels == -1
    assert body.sum() == 300 and noise.sum() == 300 and tr.meta["n_noise"] == 300
    for t in range(4):
        for key in ("positions", "velocities"):
            b, n = getattr(tr, key)[t][body], getattr(tr, key)[t][noise]
            assert (n >= b.min(axis=0)).all() and (n <= b.max(axis=0)).all()
            # Uniform in the box: the mean is near its centre.
            centre, half = (b.max(0) + b.min(0)) / 2, (b.max(0) - b.min(0)) / 2
            assert (np.abs(n.mean(0) - centre) < 0.15 * half).all()
    # Redrawn every frame, not tracks.
    assert not np.allclose(tr.positions[0][noise], tr.positions[1][noise], atol=1e-3)
    assert rigid_tracks(n_points=10, noise_ratio=2.5, n_frames=1, rng=0).n_points == 35


def test_gaussian_velocity_noise():
    clean = rigid_tracks(n_points=3000, n_frames=2, rng=5)
    noisy = rigid_tracks(n_points=3000, n_frames=2, rng=5, velocity_noise=0.01)
    rms = np.sqrt(np.mean(np.sum(clean.velocities**2, -1)))
    assert noisy.meta["rms_speed"] == pytest.approx(rms)
    assert noisy.meta["velocity_sigma"] == pytest.approx(0.01 * rms)
    np.testing.assert_allclose(noisy.positions, clean.positions)
    diff = noisy.velocities - clean.velocities
    assert abs(diff.std() / (0.01 * rms) - 1) < 0.03 and abs(diff.mean()) < 0.1 * 0.01 * rms


def test_seeding_and_npz_round_trip(tmp_path):
    a = rigid_tracks(rng=np.random.default_rng(8), noise_ratio=1.0)
    b = rigid_tracks(rng=np.random.default_rng(8), noise_ratio=1.0)
    c = rigid_tracks(rng=9, noise_ratio=1.0)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    assert not np.allclose(a.positions, c.positions)
    path = os.path.join(tmp_path, "rigid.npz")
    save_tracks(a, path)
    back = load_tracks(path)
    np.testing.assert_array_equal(back.positions, a.positions)
    np.testing.assert_array_equal(back.labels, a.labels)


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"shape": "cube"}, "shape"),
        ({"v_b": (1.0, 2.0)}, "v_b"),
        ({"angular_velocity": "fast"}, "angular_velocity"),
        ({"x_b": "middle"}, "x_b"),
        ({"sampling": "rk4"}, "sampling"),
        ({"noise_ratio": -1.0}, "noise_ratio"),
        ({"n_frames": 0}, "n_frames"),
        ({"size": [1.0, 2.0, 3.0]}, "size"),  # three sizes only for a box
        ({"dt": 0.0}, "dt"),
    ],
)
def test_bad_parameters_name_their_key(kwargs, key):
    with pytest.raises(NetsimError) as info:
        rigid_tracks(**kwargs)
    assert info.value.key == key


# ------------------------------------------------------------------ images


def _surface_points(seq, convention, t):
    f = seq.focal_length
    s = seq.meta["pixel_size"]
    fw = f * s if convention == "paper" else f
    xp, yp = retinal_coordinates(seq.shape, pixel_size=s if convention == "paper" else 1.0)
    return back_project(xp, yp, seq.depth[t], fw, convention)


@pytest.mark.parametrize("convention", ["paper", "pinhole"])
@pytest.mark.parametrize("shape", ["sphere", "box"])
def test_ray_cast_depth_lies_on_the_moving_body(convention, shape):
    seq = rigid_images(shape=shape, size=1.0 if shape == "sphere" else [0.8, 0.6, 0.7],
                       convention=convention, n_frames=3, rng=0)
    truth, mask = seq.meta["truth"], seq.meta["body_mask"]
    from netsim.rigid import rigid_poses

    poses = rigid_poses(truth["times"], truth["x_b"][0], truth["v_b"][0], truth["Omega"][0])
    centre0 = seq.meta["centre"]
    for t in range(3):
        X = _surface_points(seq, convention, t)[mask[t]]
        local = (X - truth["x_b"][t]) @ poses.rotations[t] - (centre0 - truth["x_b"][0])
        if shape == "sphere":
            np.testing.assert_allclose(np.linalg.norm(local, axis=1), 1.0, rtol=1e-10)
        else:
            np.testing.assert_allclose(np.max(np.abs(local) / [0.8, 0.6, 0.7], axis=1), 1.0,
                                       rtol=1e-10)
        assert 100 < mask[t].sum() < mask[t].size - 100
    wall = seq.depth[0][~mask[0]]
    np.testing.assert_allclose(wall, (1.0 - 8.0) if convention == "paper" else 8.0)


@pytest.mark.parametrize("convention", ["paper", "pinhole"])
def test_image_flow_is_the_displacement_of_the_seen_point(convention):
    seq = rigid_images(convention=convention, n_frames=2, rng=1, x_b="centre",
                       v_b=(0.03, -0.02, 0.05), angular_velocity=(0.05, 0.08, -0.04))
    truth, mask = seq.meta["truth"], seq.meta["body_mask"]
    from scipy.spatial.transform import Rotation

    X0 = _surface_points(seq, convention, 0)
    R = Rotation.from_rotvec(truth["Omega"][0]).as_matrix()
    X1 = truth["x_b"][1] + (X0 - truth["x_b"][0]) @ R.T
    f = seq.focal_length
    d = (1.0 - X1[..., 2]) if convention == "paper" else X1[..., 2]
    cols = X1[..., 0] * f / d + (seq.shape[1] - 1) / 2
    rows = X1[..., 1] * f / d + (seq.shape[0] - 1) / 2
    grid_r, grid_c = np.mgrid[0 : seq.shape[0], 0 : seq.shape[1]]
    np.testing.assert_allclose(seq.flow[0][..., 0][mask[0]], (cols - grid_c)[mask[0]],
                               atol=1e-9)
    np.testing.assert_allclose(seq.flow[0][..., 1][mask[0]], (rows - grid_r)[mask[0]],
                               atol=1e-9)
    assert (seq.flow[0][~mask[0]] == 0).all()
    # The texture moves with the body: brightness is (nearly) constant along the flow
    # for interior pixels still visible in the next frame.
    inner = ndimage.binary_erosion(mask[0], iterations=3)
    r_end = grid_r + seq.flow[0][..., 1]
    c_end = grid_c + seq.flow[0][..., 0]
    inner &= ndimage.map_coordinates(ndimage.binary_erosion(mask[1], iterations=2).astype(float),
                                     [r_end, c_end], order=0) > 0
    warped = ndimage.map_coordinates(seq.frames[1], [r_end, c_end], order=3)
    residual = np.abs(warped - seq.frames[0])[inner]
    assert inner.sum() > 100
    change = np.abs(seq.frames[1] - seq.frames[0])[mask[0]]
    assert np.median(residual) < 1.0 and np.median(change) > 10 * np.median(residual)


def test_cloud_images_and_defaults():
    seq = rigid_images(shape="cloud", rng=2, image_size=(48, 40), focal_length=40.0)
    assert seq.frames.shape == (3, 48, 40) and seq.depth.shape == (3, 48, 40)
    mask = seq.meta["body_mask"]
    assert mask.mean() > 0.1
    body_depth = seq.depth[0][mask[0]]
    # The front half of the unit ball around z = -3.
    assert body_depth.max() <= -3.0 + 1.0 + 1e-9 and body_depth.min() >= -3.0 - 1e-9 - 1.0
    assert seq.meta["convention"] == "paper" and seq.meta["pixel_size"] == 1 / 40.0
    with pytest.raises(NetsimError) as info:
        rigid_images(convention="fisheye")
    assert info.value.key == "convention"


def test_tracks_frames_channels():
    tr = rigid_tracks(n_points=5, n_frames=4, dt=0.5, noise_ratio=1.0, rng=3)
    f = tracks_frames(tr, ["vy", "label", "t", "z"])
    assert f.shape == (4, 4, 1, 10)
    np.testing.assert_array_equal(f[2, 0, 0], tr.velocities[2, :, 1])
    np.testing.assert_array_equal(f[0, 1, 0], tr.labels)
    np.testing.assert_array_equal(f[3, 2, 0], 1.5)
    np.testing.assert_array_equal(f[1, 3, 0], tr.positions[1, :, 2])
