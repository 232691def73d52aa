"""Stimulus generators (sinusoids, square, camera textures) against exact formulas,
ImageSequence validation, the registry (make_stimulus) and its user errors.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, small_image_sequence
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from netsim.errors import NetsimError
from netsim.stimuli import (
    STIMULI,
    ImageSequence,
    Tracks,
    camera_rotate,
    camera_texture,
    camera_translate,
    camera_zoom,
    interval_coverage,
    make_stimulus,
    pattern_velocity,
    save_image_sequence,
    sinusoid,
    sinusoid1,
    sinusoid2,
    square,
)

# ---------------------------------------------------------------- sinusoids


def _plaid(x, y, t, wavelength, components, mean=127.5, amplitude=127.5):
    """The documented formula, written independently of the module."""
    total = np.full(np.broadcast(x, y).shape, mean)
    for s, angle in components:
        a = np.deg2rad(angle)
        phase = 2 * np.pi / wavelength * (np.cos(a) * x + np.sin(a) * y - s * t)
        total = total + amplitude / len(components) * np.sin(phase)
    return total


def test_sinusoid1_velocity_solves_normal_speed_system():
    a = np.deg2rad([54.0, -27.0])
    normals = np.stack([np.cos(a), np.sin(a)], axis=1)
    expected = np.linalg.solve(normals, [1.63, 1.02])
    seq = sinusoid1()
    np.testing.assert_allclose(expected, [1.585, 0.863], atol=1e-3)
    np.testing.assert_allclose(seq.meta["velocity"], expected, atol=1e-12)
    assert seq.flow.shape == (1, 100, 100, 2)
    np.testing.assert_allclose(seq.flow.reshape(-1, 2), np.tile(expected, (100 * 100, 1)))
    # Each component's normal speed is recovered from the stored velocity.
    np.testing.assert_allclose(normals @ seq.flow[0, 0, 0], [1.63, 1.02], atol=1e-12)


@pytest.mark.parametrize(
    ("make", "wavelength", "components"),
    [
        (sinusoid1, 6.0, ((1.63, 54.0), (1.02, -27.0))),
        (sinusoid2, 16.0, None),
    ],
)
def test_sinusoid_brightness_constancy_is_exact(make, wavelength, components):
    seq = make(shape=(40, 50), n_frames=3)
    components = components or seq.meta["normal_speeds_deg"]
    u, v = seq.meta["velocity"]
    y, x = np.mgrid[0:40, 0:50].astype(float)
    np.testing.assert_allclose(seq.frames[0], _plaid(x, y, 0, wavelength, components), atol=1e-9)
    for t in (1, 2):
        # frame_t(x) == frame_0(x - t v), evaluated analytically.
        back = _plaid(x - t * u, y - t * v, 0, wavelength, components)
        np.testing.assert_allclose(seq.frames[t], back, atol=1e-9)
    assert seq.frames.min() >= 0.0 and seq.frames.max() <= 255.0
    assert seq.frames.max() - seq.frames.min() > 200  # uses most of 0..255


def test_sinusoid2_velocity_is_one_one():
    seq = sinusoid2()
    np.testing.assert_allclose(seq.flow[0, 5, 7], [1.0, 1.0], atol=1e-12)
    assert seq.meta["wavelength"] == 16.0


def test_single_component_gives_normal_velocity():
    u, v = pattern_velocity(((2.0, 90.0),))  # normal points down (+y)
    np.testing.assert_allclose([u, v], [0.0, 2.0], atol=1e-12)
    seq = sinusoid((10, 12), 8.0, ((2.0, 90.0),))
    np.testing.assert_allclose(seq.frames[1][2:, :], seq.frames[0][:-2, :], atol=1e-9)


def test_inconsistent_components_are_rejected():
    with pytest.raises(NetsimError) as info:
        pattern_velocity(((1.0, 0.0), (1.0, 90.0), (5.0, 45.0)))
    assert info.value.key == "normal_speeds_deg"
    with pytest.raises(NetsimError, match="n_frames"):
        sinusoid1(n_frames=1)


# ---------------------------------------------------------------- square


def test_interval_coverage_is_exact_box_integral():
    cover = interval_coverage(5, 0.75, 2.25)
    np.testing.assert_allclose(cover, [0.0, 0.75, 0.75, 0.0, 0.0])
    np.testing.assert_allclose(interval_coverage(4, 1.2, 1.4), [0, 0.2, 0, 0], atol=1e-15)


@settings(max_examples=40, deadline=None)
@given(
    cx=st.floats(15.0, 48.0),
    cy=st.floats(15.0, 48.0),
    side=st.floats(1.0, 20.0),
)
def test_square_coverage_sums_to_side_squared(cx, cy, side):
    seq = square(side=side, velocity=(0.37, -0.61), n_frames=3, centre=(cx, cy))
    for t in range(3):
        assert seq.frames[t].sum() / 255.0 == pytest.approx(side**2, rel=1e-12)
    assert seq.frames.min() >= 0.0 and seq.frames.max() <= 255.0


def test_square_default_edges_and_flow():
    seq = square()
    assert seq.frames.shape == (2, 64, 64)
    # Frame 0: centre (31.5, 31.5), side 20 -> pixels 22..41 fully covered, crisp.
    assert set(np.unique(seq.frames[0])) == {0.0, 255.0}
    assert np.count_nonzero(seq.frames[0]) == 400
    # Frame 1: left/top edge at 21.5 + 4/3; pixel 23 spans [22.5, 23.5] -> 2/3 covered.
    assert seq.frames[1][23, 23] == pytest.approx(255.0 * (2 / 3) ** 2, rel=1e-12)
    assert seq.frames[1][30, 23] == pytest.approx(255.0 * 2 / 3, rel=1e-12)
    assert seq.frames[1][30, 22] == 0.0
    # Right edge at 41.5 + 4/3 = 42.83: pixel 43 spans [42.5, 43.5] -> 1/3 covered.
    assert seq.frames[1][30, 43] == pytest.approx(255.0 / 3, rel=1e-12)
    moving = np.all(seq.flow[0] == (4 / 3, 4 / 3), axis=-1)
    assert np.count_nonzero(moving) == 400
    assert moving[22:42, 22:42].all()
    assert np.all(seq.flow[0][~moving] == 0.0)


def test_square_leaving_image_is_an_error():
    with pytest.raises(NetsimError) as info:
        square(velocity=(4.0, 0.0), n_frames=10)
    assert info.value.key == "n_frames"


# ---------------------------------------------------------------- texture


def _warp_back(seq, t):
    """frame_{t+1}(x + flow(x)), sampled independently of the module."""
    h, w = seq.shape
    y, x = np.mgrid[0:h, 0:w].astype(float)
    flow = seq.flow[t]
    coords = [y + flow[..., 1], x + flow[..., 0]]
    return ndimage.map_coordinates(seq.frames[t + 1], coords, order=3, mode="mirror")


TEXTURES = [
    (camera_translate, {"shift": (0.5, 0.25)}),
    (camera_translate, {"shift": (2.3, -1.7)}),
    (camera_rotate, {"angle_deg": 1.0}),
    (camera_rotate, {"angle_deg": -3.0}),
    (camera_zoom, {"scale": 1.02}),
    (camera_zoom, {"scale": 0.97}),
]


@pytest.mark.parametrize(("make", "params"), TEXTURES)
def test_texture_round_trip_smooth(make, params):
    seq = make(n_frames=3, size=128, sigma=1.5, **params)
    b = 12
    for t in range(2):
        diff = np.abs(_warp_back(seq, t) - seq.frames[t])[b:-b, b:-b]
        assert diff.max() < 0.6 and diff.mean() < 0.03
        # The same check with the flow reversed must fail clearly.
        reversed_seq = ImageSequence(seq.frames, flow=-seq.flow)
        wrong = np.abs(_warp_back(reversed_seq, t) - seq.frames[t])[b:-b, b:-b]
        assert wrong.mean() > 20 * diff.mean()


@pytest.mark.parametrize(("make", "params"), TEXTURES[::2])
def test_texture_round_trip_raw_camera(make, params):
    # Unsmoothed camera: re-interpolation error at its step edges dominates, so only the
    # typical (median) pixel is held tight.
    seq = make(size=256, **params)
    diff = np.abs(_warp_back(seq, 0) - seq.frames[0])[16:-16, 16:-16]
    assert np.median(diff) < 0.7 and diff.mean() < 2.0


def test_texture_flow_formulas():
    h = w = 64
    y, x = np.mgrid[0:h, 0:w].astype(float)
    cx, cy = (w - 1) / 2, (h - 1) / 2
    a = np.deg2rad(2.0)
    rot = camera_rotate(2.0, size=64)
    expected_u = np.cos(a) * (x - cx) - np.sin(a) * (y - cy) + cx - x
    expected_v = np.sin(a) * (x - cx) + np.cos(a) * (y - cy) + cy - y
    np.testing.assert_allclose(rot.flow[0, ..., 0], expected_u, atol=1e-12)
    np.testing.assert_allclose(rot.flow[0, ..., 1], expected_v, atol=1e-12)
    zoom = camera_zoom(1.05, size=64)
    np.testing.assert_allclose(zoom.flow[0, ..., 0], 0.05 * (x - cx), atol=1e-12)
    np.testing.assert_allclose(zoom.flow[0, ..., 1], 0.05 * (y - cy), atol=1e-12)
    assert zoom.meta["centre"] == (31.5, 31.5)
    shifted = camera_translate((0.5, 0.25), size=64).flow[0]
    np.testing.assert_array_equal(shifted.reshape(-1, 2), np.tile([0.5, 0.25], (64 * 64, 1)))


def test_texture_frame0_is_source_and_range():
    src = camera_texture(256)
    assert src.shape == (256, 256) and src.dtype == np.float64
    assert 0.0 <= src.min() and src.max() <= 255.0 and src.max() > 200
    # The cubic spline interpolates its samples, so the identity resampling is the source.
    np.testing.assert_allclose(camera_rotate(size=256).frames[0], src, atol=1e-9)
    assert camera_texture(100).shape == (100, 100)
    with pytest.raises(NetsimError, match="size"):
        camera_texture(1000)


# ---------------------------------------------------------------- ImageSequence / Tracks


def test_image_sequence_validates_on_construction():
    with pytest.raises(NetsimError) as info:
        ImageSequence(np.zeros((2, 4, 4)), depth=np.zeros((3, 4, 4)))
    assert info.value.key == "depth"
    assert "(3, 4, 4)" in str(info.value) and "(2, 4, 4)" in str(info.value)
    flow = np.zeros((1, 4, 4, 2))
    flow[0, 1, 1, 0] = np.inf
    with pytest.raises(NetsimError, match="infinite") as info:
        ImageSequence(np.zeros((2, 4, 4)), flow=flow)
    assert info.value.key == "flow"
    # NaN marks an unknown value in flow or depth (issue 11); in frames it is refused.
    flow[0, 1, 1, 0] = np.nan
    assert np.isnan(ImageSequence(np.zeros((2, 4, 4)), flow=flow).flow[0, 1, 1, 0])
    frames = np.zeros((2, 4, 4))
    frames[1, 2, 2] = np.nan
    with pytest.raises(NetsimError, match="non-finite") as info:
        ImageSequence(frames)
    assert info.value.key == "frames"
    frames = np.zeros((2, 3, 3), dtype=np.float32)
    seq = ImageSequence(frames)
    assert seq.frames.dtype == np.float64 and frames.dtype == np.float32



# ---------------------------------------------------------------- registry


def test_registry_kinds_make_valid_sequences(tmp_path):
    path = tmp_path / "s.npz"
    save_image_sequence(small_image_sequence(), path)
    small = {
        "camera_translate": {"size": 32},
        "camera_rotate": {"size": 32},
        "camera_zoom": {"size": 32},
        "npz": {"path": path},
    }

    for kind in STIMULI:
        seq = make_stimulus(kind, **small.get(kind, {}))
        if isinstance(seq, Tracks):  # 3-d flow tracks: positions and velocities agree
            assert seq.positions.shape == seq.velocities.shape
            assert seq.positions.ndim == 3 and seq.positions.shape[-1] == 3
            continue
        assert isinstance(seq, ImageSequence)
        assert seq.flow is not None and seq.flow.shape == (seq.n_frames - 1, *seq.shape, 2)


def test_make_stimulus_errors():
    with pytest.raises(NetsimError) as info:
        make_stimulus("sqaure")
    assert info.value.key == "stimulus.kind" and "did you mean 'square'" in str(info.value)
    with pytest.raises(NetsimError) as info:
        make_stimulus("square", sied=3)
    assert info.value.key == "stimulus.sied" and "did you mean 'side'" in str(info.value)
    with pytest.raises(NetsimError) as info:
        make_stimulus("npz")
    assert info.value.key == "stimulus.path"
    with pytest.raises(NetsimError) as info:
        make_stimulus("camera_zoom", scale=-1.0, size=32)
    assert info.value.key == "stimulus.scale"
    with pytest.raises(NetsimError) as info:
        make_stimulus("square", velocity="fast")
    assert info.value.key == "stimulus.velocity"


@pytest.mark.parametrize("override, word", [
    # Both refused before anything is generated (the stimulus size check, issue 13).
    ("stimulus.shape=[1000000, 1000000]", "too large"),
    ("stimulus.shape=[100000000000, 100000000000]", "too large"),       # numpy ValueError
])
def test_a_stimulus_too_large_for_memory_is_a_one_line_user_error(cli, tmp_path, override,
                                                                   word):
    out = tmp_path / "run"
    rc, _, err = cli("run", ROOT / "configs" / "hs_sinusoid1.yaml", "--set", override,
                     "--out", out, "--no-progress")
    assert rc == 2 and not out.exists()
    line = err.strip()
    assert "\n" not in line and "stimulus" in line and word in line


@pytest.mark.parametrize("kind, key, bad", [
    ("rigid_tracks", "rng", {"a": 1}),      # the loader fuzz test's mutation: a mapping
    ("rigid_tracks", "rng", -1),
    ("rigid_tracks", "rng", "x"),
    ("rigid_images", "rng", 1.5),
    ("random_points", "seed", None),
    ("random_points", "focal", "x"),
    ("motorcycle", "sigma", [1, 2]),
    ("motorcycle", "sigma", -1.0),
])
def test_bad_stimulus_parameters_are_user_errors(kind, key, bad):
    # These reached numpy (TypeError / ValueError tracebacks) instead of naming the key.
    from netsim.stimuli import make_stimulus

    with pytest.raises(NetsimError) as info:
        make_stimulus(kind, **{key: bad})
    assert info.value.key == f"stimulus.{key}"


def test_seeds_still_give_numpys_streams():
    import numpy as np

    from netsim.stimuli import random_points, rigid_tracks

    a = rigid_tracks(n_points=5, n_frames=2, rng=3)
    b = rigid_tracks(n_points=5, n_frames=2, rng=np.random.default_rng(3))
    assert np.array_equal(a.positions, b.positions)
    p = random_points(n_points=10, size=16, foe=(4.0, 5.0), seed=np.int64(2))
    q = random_points(n_points=10, size=16, foe=(4.0, 5.0), seed=2)
    assert np.array_equal(p.flow, q.flow)
