"""Velocity pairs within one depth-continuous region (``depth_regions`` and
``rotation_axis_from_velocity_differences``'s ``same_region``, docs/combined.md "Several
bodies"): an occluding boundary is a depth discontinuity, so records paired within one
region of the given depth belong to one body.
"""

from __future__ import annotations

import numpy as np
import pytest

from netsim.builder.builder import build
from netsim.builder.units.sampling import depth_region_labels
from netsim.errors import NetsimError
from netsim.rigid.rotation import fold_hemisphere
from netsim.spec.network import network_from_data

H, W = 24, 48


def _scene_depth(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A wall (depth -9, tilted: 0.02 per px) with a box (-4, a face sloping 0.08 per
    px) partly behind a disc (-3, bumpy): the true region of each pixel, 0 wall,
    1 box, 2 disc, and the depth with noise well below the tolerance."""
    rows, cols = np.indices((40, 60), dtype=float)
    truth = np.zeros((40, 60), int)
    z = -9.0 + 0.02 * cols
    box = (rows >= 5) & (rows < 30) & (cols >= 8) & (cols < 38)
    truth[box] = 1
    z = np.where(box, -4.0 + 0.08 * (cols - 8), z)
    disc = (rows - 24) ** 2 + (cols - 36) ** 2 < 11 ** 2
    truth[disc] = 2
    z = np.where(disc, -3.0 + 0.1 * np.sin(cols / 3.0), z)
    return z + rng.normal(0.0, 0.005, z.shape), truth


def test_depth_regions_are_the_surfaces_between_occluding_boundaries():
    z, truth = _scene_depth(np.random.default_rng(3))
    lab = depth_region_labels(z, 0.1)
    assert int(lab.min()) == 1
    # one label per true surface, different surfaces different labels, every pixel
    for k in range(3):
        assert np.unique(lab[truth == k]).size == 1, k
    assert np.unique(lab).size == 3
    # a tolerance below the box face's slope (0.08 per px) cuts the face into columns
    assert np.unique(depth_region_labels(z, 0.05)[truth == 1]).size >= 25
    # and one above the jumps (>= 1 unit) merges everything
    assert np.unique(depth_region_labels(z, 6.5)).size == 1


def _model(fields: list[str], params: dict):
    return build(network_from_data({
        "name": "axis", "retina": [H, W],
        "populations": {
            "records": {"kind": "retinotopic", "fields": ["vx", "vy", "vz", "region"]},
            "omega": {"kind": "parameter", "axes": [
                {"name": "omega_y", "range": [-1.0, 1.0], "bins": 65},
                {"name": "omega_z", "range": [-1.0, 1.0], "bins": 65}],
                "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "records", "fields": fields,
                            "to": "omega.votes", "delta": 0.5,
                            "relation": "rotation_axis_from_velocity_differences",
                            "params": params}}}), kernels="numpy")


def _two_bodies():
    """Two rigid bodies in two vertical strips interleaved every 6 columns (so that
    partners within a radius straddle them often), v = v_b + Omega x (x - c)."""
    rows, cols = np.indices((H, W), dtype=float)
    x = np.stack([(cols - W / 2) / 12.0, (rows - H / 2) / 12.0,
                  -4.0 + 0.3 * np.sin(cols / 3.0) * np.cos(rows / 4.0)], -1)
    axes = {1: np.array([0.6, 0.5, 0.62]), 2: np.array([0.9, -0.3, 0.3])}
    mags = {1: 0.05, 2: 0.08}
    v_b = {1: np.array([0.02, -0.01, 0.03]), 2: np.array([-0.03, 0.02, -0.01])}
    label = np.where((cols // 6) % 2 == 0, 1, 2)
    v = np.zeros_like(x)
    for k in (1, 2):
        w = axes[k] / np.linalg.norm(axes[k])
        axes[k] = w
        c = x[label == k].mean(axis=0)
        v[label == k] = v_b[k] + np.cross(mags[k] * w, x[label == k] - c)
    return v, label, axes


def _votes(fields: list[str], params: dict, region: np.ndarray | None = None) -> np.ndarray:
    v, label, _ = _two_bodies()
    model = _model(fields, params)
    rec = model.populations["records"]
    for k, f in enumerate(("vx", "vy", "vz")):
        rec.state[rec.index[f]] = v[..., k]
    rec.state[rec.index["region"]] = label if region is None else region
    return model.links["votes"].votes().reshape(65, 65)


def _bin(w: np.ndarray) -> tuple[int, int]:
    f, _ = fold_hemisphere(w[None])
    return tuple(int(np.rint((f[0, j] + 1.0) / (2.0 / 64))) for j in (1, 2))


V3 = ["vx", "vy", "vz"]
V4 = V3 + ["region"]


@pytest.mark.parametrize("radius", [0.0, 8.0])
def test_same_region_off_is_the_old_votes_bit_for_bit(radius):
    old = _votes(V3, {"pairs": 2, "seed": 5, "radius": radius})
    np.testing.assert_array_equal(old, _votes(V4, {"pairs": 2, "seed": 5, "radius": radius}))
    np.testing.assert_array_equal(old, _votes(V4, {"pairs": 2, "seed": 5, "radius": radius,
                                                   "same_region": False}))
    # one region everywhere: no partner is dropped, the same votes
    np.testing.assert_array_equal(old, _votes(V4, {"pairs": 2, "seed": 5, "radius": radius,
                                                   "same_region": True},
                                              region=np.ones((H, W))))


def _off_axes(h: np.ndarray, axes: dict) -> float:
    """The highest bin farther than 2 bins from both axes."""
    h = h.copy()
    for k in (1, 2):
        i, j = _bin(axes[k])
        h[i - 2:i + 3, j - 2:j + 3] = 0
    return float(h.max())


def test_pairs_within_one_region_pass_through_their_bodys_axis():
    _, label, axes = _two_bodies()
    n_body = {k: int((label == k).sum()) for k in (1, 2)}
    params = {"pairs": 1, "seed": 0, "radius": 8.0}
    mixed = _votes(V4, params)
    same = _votes(V4, dict(params, same_region=True))
    for k in (1, 2):
        i, j = _bin(axes[k])
        got_same = same[i - 1:i + 2, j - 1:j + 2].max()
        got_mixed = mixed[i - 1:i + 2, j - 1:j + 2].max()
        # the same-body pairs are the same pairs either way (measured 233 / 236 and
        # 181 / 181 of 576 records at the axes' bins)
        assert got_same >= 0.95 * got_mixed, (k, got_same, got_mixed)
        assert got_same >= 0.25 * n_body[k], (k, got_same, n_body[k])
    # the strips are 6 px wide: within 8 px about half the partners are of the other
    # body; those pairs' circles are the background, gone within one region (measured:
    # 34,816 of 75,710 votes left; the highest bin off both axes 60 against 179)
    assert same.sum() < 0.6 * mixed.sum()
    assert _off_axes(same, axes) < 0.5 * _off_axes(mixed, axes)
    assert _off_axes(mixed, axes) > 0.7 * min(
        same[_bin(axes[k])[0] - 1:_bin(axes[k])[0] + 2,
             _bin(axes[k])[1] - 1:_bin(axes[k])[1] + 2].max() for k in (1, 2))
    # so the highest bin is one of the axes
    peak = np.unravel_index(np.argmax(same), same.shape)
    assert min(max(abs(peak[0] - _bin(axes[k])[0]), abs(peak[1] - _bin(axes[k])[1]))
               for k in (1, 2)) <= 1


def test_same_region_without_the_label_field_is_an_error():
    model = _model(V3, {"pairs": 1, "same_region": True})
    with pytest.raises(NetsimError, match="fourth field"):
        model.links["votes"].votes()


def test_region_partners_are_of_the_records_own_region_at_any_distance():
    from netsim.relations.rigid import _region_partners

    g = np.random.default_rng(2)
    n = 500
    x, y = g.integers(0, 100, n).astype(float), g.integers(0, 100, n).astype(float)
    region = g.integers(1, 6, n).astype(float)
    region[0] = 9.0  # a region of one record has no partner
    for p in _region_partners(4, (x, y), region, 3):
        ok = p >= 0
        assert np.all(region[p[ok]] == region[ok]) and np.all(p[ok] != np.flatnonzero(ok))
        assert p[0] == -1 and ok[1:].all()
        # at any distance: the partners spread over the region, not a disc
        assert np.max(np.hypot(x[p[ok]] - x[ok], y[p[ok]] - y[ok])) > 60
    # a pixel keeps its partner's pixel when other regions' records change
    p1, = _region_partners(4, (x, y), region, 1)
    keep = region != 3
    q, = _region_partners(4, (x[keep], y[keep]), region[keep], 1)
    old = np.flatnonzero(keep)
    assert np.array_equal(old[q[region[keep] == 2]], p1[region == 2])


def test_region_partners_give_a_narrow_body_all_its_pairs():
    # the strips of _two_bodies are 6 px wide: within a radius of 8 px many partners
    # fall on the other body (same_region drops them), region partners never do
    params = {"pairs": 1, "seed": 0, "radius": 8.0, "same_region": True}
    near = _votes(V4, params)
    anywhere = _votes(V4, dict(params, partners_from="region"))
    assert anywhere.sum() > 1.5 * near.sum()
    _, label, axes = _two_bodies()
    for k in (1, 2):
        i, j = _bin(axes[k])
        n_body = int((label == k).sum())
        assert anywhere[i - 1:i + 2, j - 1:j + 2].max() >= 0.6 * n_body, k
    with pytest.raises(NetsimError, match="partners_from: region needs"):
        _model(V3, {"pairs": 1, "partners_from": "region"}).links["votes"].votes()
