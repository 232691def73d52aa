"""The shipped FOE and time-to-adjacency networks on data they were not made for.

The spaces of networks/foe.yaml are sized from the data (netsim.spec.quantities): any
image size, the FOE inside the image or up to one image size outside it, exact flow or
half of it replaced by random vectors, with the Middlebury depth's holes (NaN: no flow, no
vote).  The flow fields here come from this file's own generator (translation toward a
random smooth depth), not from netsim.stimuli; the configs are shipped, with no --set but
the stimulus.
"""

from __future__ import annotations

import numpy as np
import pytest
from skimage import data, transform

import netsim


def _depth(rng, shape):
    h, w = shape
    coarse = 1.0 + rng.random((h // 8 + 2, w // 8 + 2))
    return transform.resize(coarse, shape, order=3)


def _middlebury_depth():
    _, _, disp = data.stereo_motorcycle()
    disp = disp.astype(float)
    depth = 1.0 / np.where(np.isfinite(disp) & (disp > 0), disp, np.nan)
    return depth / np.nanmedian(depth)


def _flow(depth, foe, rng, outliers=0.0, tz=0.02):
    """Exact image displacement of a camera translating toward the FOE by tz (depth
    units) per frame: every vector points away from the FOE, |flow| ~ tz / (Z - tz)."""
    h, w = depth.shape
    y, x = np.mgrid[0:h, 0:w].astype(float)
    s = tz / (depth - tz)
    flow = np.stack([(x - foe[0]) * s, (y - foe[1]) * s], -1)
    if outliers:
        bad = rng.random((h, w)) < outliers
        angle = rng.uniform(0, 2 * np.pi, bad.sum())
        size = np.nanmean(np.hypot(flow[..., 0], flow[..., 1])) * rng.uniform(0.2, 2, bad.sum())
        flow[bad] = np.stack([np.cos(angle), np.sin(angle)], -1) * size[:, None]
    return flow[None]


def _foe_error(tmp_path, flow, depth, foe):
    path = tmp_path / "flow.npz"
    np.savez(path, flow=flow, depth=depth)  # no frames: the network reads flow only
    sim = netsim.load("configs/foe_plane.yaml", [f"stimulus={{kind: npz, path: {path}}}"])
    sim.step(5)
    best = sim.model.readouts["foe_star"].read().best
    assert best is not None
    return float(np.hypot(best[0] - foe[0], best[1] - foe[1]))


CASES = [  # (H, W), FOE as fractions of (W, H): inside, and up to one image size outside
    ((64, 64), (0.3, 0.7)), ((64, 64), (-1.0, 0.5)), ((64, 64), (2.0, 2.0)),
    ((96, 128), (0.55, 0.45)), ((96, 128), (1.6, -0.8)),
    ("middlebury", (0.33, 0.6)), ("middlebury", (-0.9, 0.2)),
]
SLOW_CASES = [((240, 320), (0.4, 0.6)), ((240, 320), (-0.5, 1.7)),
              ((768, 1024), (0.34, 0.63)), ((768, 1024), (-1.0, 0.75)),
              ((768, 1024), (2.0, -1.0))]


def _run_case(tmp_path, shape, where, seed):
    rng = np.random.default_rng(seed)
    depth = _middlebury_depth() if shape == "middlebury" else _depth(rng, shape)
    h, w = depth.shape
    foe = (where[0] * w + 0.37, where[1] * h - 0.21)  # truth off the bin centres
    exact = _foe_error(tmp_path, _flow(depth, foe, rng), depth, foe)
    noisy = _foe_error(tmp_path, _flow(depth, foe, rng, outliers=0.5), depth, foe)
    return exact, noisy


@pytest.mark.parametrize("shape, where", CASES)
def test_foe_within_half_a_pixel_exact_and_a_pixel_with_half_outliers(tmp_path, shape, where):
    exact, noisy = _run_case(tmp_path, shape, where, seed=hash((str(shape), where)) % 2**32)
    assert exact <= 0.5
    assert noisy <= 1.0


@pytest.mark.slow
@pytest.mark.parametrize("shape, where", SLOW_CASES)
def test_foe_on_large_images(tmp_path, shape, where):
    exact, noisy = _run_case(tmp_path, shape, where, seed=7)
    assert exact <= 0.5
    assert noisy <= 1.0


def test_middlebury_holes_cast_no_votes(tmp_path):
    depth = _middlebury_depth()
    assert np.isnan(depth).mean() > 0.01  # the disparity map has holes
    rng = np.random.default_rng(3)
    flow = _flow(depth, (300.4, 200.3), rng)  # off a pixel: every known vector moves
    path = tmp_path / "flow.npz"
    np.savez(path, flow=flow, depth=depth)
    sim = netsim.load("configs/foe_plane.yaml", [f"stimulus={{kind: npz, path: {path}}}"])
    sim.step(1)
    votes = float(np.asarray(sim["lines"].field("potential")).sum())
    assert votes == pytest.approx(np.isfinite(flow[0, ..., 0]).sum())


def test_spaces_follow_the_image(tmp_path):
    """The same network on two image sizes: the coarse FOE space spans 3.5 image sizes."""
    for shape in ((64, 64), (96, 200)):
        rng = np.random.default_rng(0)
        depth = _depth(rng, shape)
        path = tmp_path / f"f{shape[1]}.npz"
        np.savez(path, flow=_flow(depth, (10.0, 10.0), rng))
        sim = netsim.load("configs/foe_plane.yaml", [f"stimulus={{kind: npz, path: {path}}}"])
        ax, ay = sim.model.populations["foe"].axes
        assert tuple(ax["range"]) == pytest.approx((-1.25 * shape[1], 2.25 * shape[1]))
        assert tuple(ay["range"]) == pytest.approx((-1.25 * shape[0], 2.25 * shape[0]))
        r = sim.model.populations["lines"].axes[0]["range"]
        assert r[1] == pytest.approx(np.hypot(*shape))


@pytest.mark.parametrize("seed", range(20))
def test_time_to_adjacency_within_one_percent_off_the_bin_centres(tmp_path, seed):
    """A fronto-parallel plane at random depth approached at a random speed: every vector
    predicts t = (Z - tz) / tz frames, which is generally not a bin centre."""
    rng = np.random.default_rng(100 + seed)
    shape = (int(rng.integers(48, 96)), int(rng.integers(48, 96)))
    z, tz = rng.uniform(200, 2000), rng.uniform(2, 40)
    truth = (z - tz) / tz
    if truth > 480:
        tz = z / 400.0
        truth = (z - tz) / tz
    foe = (rng.uniform(0.2, 0.8) * shape[1], rng.uniform(0.2, 0.8) * shape[0])
    flow = _flow(np.full(shape, z), foe, rng, tz=tz)
    path = tmp_path / "plane.npz"
    np.savez(path, flow=flow)
    sim = netsim.load("configs/tta_plane.yaml", [f"stimulus={{kind: npz, path: {path}}}"])
    sim.step(7)
    t = sim.model.readouts["tta_star"].read().best[0]
    assert abs(t - truth) <= 0.01 * truth, (t, truth)
