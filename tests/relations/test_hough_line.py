"""The generic constraint link reproduces skimage.transform.hough_line bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import line_network
from skimage import data, feature
from skimage.measure import label
from skimage.transform import hough_line

from netsim.builder.builder import build
from netsim.simulate.simulator import Simulator
from netsim.spec.config import load_network


def network_hough(spec, image):
    model = build(spec)
    model.populations["edges"].state[0] = image
    sim = Simulator(model)
    sim.step(1)
    model.sim = sim
    return model, np.array(sim["lines"].field("potential"))


def _images():
    rng = np.random.default_rng(3)
    lines = np.zeros((100, 150), bool)  # hough_line's docstring example
    lines[30, :] = 1
    lines[:, 65] = 1
    lines[35:45, 35:50] = 1
    for i in range(90):
        lines[i, i] = 1
    lines |= rng.random(lines.shape) > 0.95
    edges = feature.canny(data.camera()[::2, ::2].astype(float), sigma=2)  # > 10^4 pixels
    sparse = np.zeros((64, 200), bool)
    sparse.flat[rng.choice(sparse.size, 300, replace=False)] = True
    coins = feature.canny(data.coins().astype(float), sigma=3)
    return {"docstring_lines": lines, "camera_canny": edges, "sparse_random": sparse,
            "coins_canny": coins, "empty": np.zeros((17, 9), bool)}


IMAGES = _images()
THETAS = {
    "default": np.linspace(-np.pi / 2, np.pi / 2, 180, endpoint=False),
    "fine": np.linspace(-np.pi / 2, np.pi / 2, 360, endpoint=False),
    "custom": np.linspace(-np.pi / 4, np.pi / 3, 45),
}


@pytest.mark.parametrize("name", list(IMAGES))
@pytest.mark.parametrize("theta_name", list(THETAS))
def test_identical_to_skimage_hough_line(name, theta_name):
    image, theta = IMAGES[name], THETAS[theta_name]
    spec = line_network(image.shape, theta)
    model, H = network_hough(spec, image)
    # Precondition: the population's axes are hough_line's samples exactly.
    r_centres, t_centres = model.populations["lines"].axis_centres()
    expected, angles, distances = hough_line(image, theta)
    assert np.array_equal(t_centres, angles)
    assert np.array_equal(r_centres, distances)
    assert H.shape == expected.shape
    assert np.array_equal(H, expected.astype(np.float64))
    assert H.sum() == image.sum() * theta.size


def test_large_image_has_thousands_of_pixels():
    assert IMAGES["camera_canny"].sum() > 5000


def test_shipped_network_matches_hough_line():
    spec = load_network("networks/line_hough.yaml")
    image = feature.canny(data.camera()[::4, ::4].astype(float), sigma=2)
    model, H = network_hough(spec, image)
    expected, _, _ = hough_line(image)
    assert np.array_equal(H, expected.astype(np.float64))
    # The network's readout reports the strongest lines found by its WTA population
    # (one more step; the static edges are not counted again: H is unchanged).
    model.sim.step(1)
    assert np.array_equal(model.sim["lines"].field("potential"), expected)
    best = model.readouts["best_lines"].read()
    assert best.found
    peak = np.unravel_index(np.argmax(expected), expected.shape)
    assert tuple(best.bins[0]) == tuple(int(i) for i in peak)


def test_dense_sampling_skips_no_bin_and_counts_each_bin_once():
    # One point far from the origin: its sinusoid crosses several r bins per theta bin.
    image = np.zeros((100, 100), bool)
    image[90, 95] = True
    theta = THETAS["default"]
    _, H = network_hough(line_network(image.shape, theta, sampling="dense"), image)
    assert H.max() == 1.0  # a source votes at most once per bin
    # The bins hit lie on the continuous curve r(theta) (within half a bin, checked
    # against a 400x denser sampling rounded independently), form one 8-connected chain
    # and a contiguous run of r bins in every theta column: no bin skipped along it.
    fine = np.linspace(theta[0] - np.pi / 360, theta[-1] + np.pi / 360, 180 * 400)
    r = 95 * np.cos(fine) + 90 * np.sin(fine)
    offset = int(np.ceil(np.hypot(100, 100)))
    ti = np.rint((fine - theta[0]) / (np.pi / 180)).astype(int)
    ok = (ti >= 0) & (ti < 180)
    ri = np.trunc(r + np.copysign(0.5, r)).astype(int) + offset
    on_curve = np.zeros_like(H)
    on_curve[ri[ok], ti[ok]] = 1
    assert np.all(on_curve[H > 0] == 1)
    assert label(H > 0, connectivity=2).max() == 1
    for j in range(180):
        rows = np.flatnonzero(H[:, j])
        assert rows.size and rows.max() - rows.min() + 1 == rows.size
    # whereas one sample per theta bin (hough_line's) leaves gaps along the curve.
    _, H_bins = network_hough(line_network(image.shape, theta, sampling="bins"), image)
    assert H_bins.sum() == 180 and H.sum() > 1.5 * 180
    assert label(H_bins > 0, connectivity=2).max() > 1
