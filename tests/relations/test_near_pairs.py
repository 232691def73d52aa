"""Velocity-pair partners within a radius (``rotation_axis_from_velocity_differences``'s
``radius``, docs/combined.md "Closer to the acceptance"): on a retina with two rigid
bodies side by side, partners drawn over the whole image pair the bodies with each other
(their velocity differences fix neither axis), partners within a few pixels pair each
record with its own body.
"""

from __future__ import annotations

import numpy as np

from netsim.builder.builder import build
from netsim.relations.rigid import _near_partners
from netsim.rigid.rotation import fold_hemisphere
from netsim.spec.network import network_from_data

H, W = 24, 48


def _model(params: dict):
    return build(network_from_data({
        "name": "axis", "retina": [H, W],
        "populations": {
            "records": {"kind": "retinotopic", "fields": ["vx", "vy", "vz"]},
            "omega": {"kind": "parameter", "axes": [
                {"name": "omega_y", "range": [-1.0, 1.0], "bins": 65},
                {"name": "omega_z", "range": [-1.0, 1.0], "bins": 65}],
                "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "records", "fields": ["vx", "vy", "vz"],
                            "to": "omega.votes", "delta": 0.5,
                            "relation": "rotation_axis_from_velocity_differences",
                            "params": params}}}), kernels="numpy")


def _two_bodies():
    """Left half: a body turning about axis A, right half about axis B (different
    magnitudes and translations), points on a bumpy surface 4 units away;
    v = v_b + Omega x (x - c)."""
    rows, cols = np.indices((H, W), dtype=float)
    x = np.stack([(cols - W / 2) / 12.0, (rows - H / 2) / 12.0,
                  -4.0 + 0.3 * np.sin(cols / 3.0) * np.cos(rows / 4.0)], -1)
    axes = {1: np.array([0.6, 0.5, 0.62]), 2: np.array([0.9, -0.3, 0.3])}
    mags = {1: 0.05, 2: 0.08}
    v_b = {1: np.array([0.02, -0.01, 0.03]), 2: np.array([-0.03, 0.02, -0.01])}
    label = np.where(cols < W / 2, 1, 2)
    v = np.zeros_like(x)
    for k in (1, 2):
        w = axes[k] / np.linalg.norm(axes[k])
        axes[k] = w
        c = x[label == k].mean(axis=0)
        v[label == k] = v_b[k] + np.cross(mags[k] * w, x[label == k] - c)
    return v, label, axes


def _votes(params: dict) -> np.ndarray:
    v, _, _ = _two_bodies()
    model = _model(params)
    rec = model.populations["records"]
    for k, f in enumerate(("vx", "vy", "vz")):
        rec.state[rec.index[f]] = v[..., k]
    return model.links["votes"].votes().reshape(65, 65)


def _bin(w: np.ndarray) -> tuple[int, int]:
    f, _ = fold_hemisphere(w[None])
    return tuple(int(np.rint((f[0, j] + 1.0) / (2.0 / 64))) for j in (1, 2))


def test_near_partners_stay_within_the_radius_and_skip_absent_records():
    rows, cols = np.indices((H, W), dtype=float)
    keep = (cols.ravel() % 3) != 0           # a third of the pixels cast no vote
    x, y = cols.ravel()[keep], rows.ravel()[keep]
    for radius in (1.5, 6.0):
        for p in _near_partners(3, (x, y), 4, radius):
            ok = p >= 0
            assert ok.mean() > 0.5
            dist = np.hypot(x[p[ok]] - x[ok], y[p[ok]] - y[ok])
            assert dist.max() <= radius + 0.75 and dist.min() >= 1.0
    # the offsets belong to the pixels: dropping records does not move the others' partners
    full = _near_partners(3, (cols.ravel(), rows.ravel()), 1, 6.0)[0]
    part = _near_partners(3, (x, y), 1, 6.0)[0]
    idx = np.flatnonzero(keep)
    where = {int(i): j for j, i in enumerate(idx)}
    same = [where.get(int(full[i]), -1) == part[j] for j, i in enumerate(idx)]
    assert all(same)


def test_partners_within_a_radius_find_both_bodies_axes():
    _, label, axes = _two_bodies()
    # one partner per record (a record votes a bin at most once, so with more partners
    # one same-body pair of several is enough to pass through the axis)
    near = _votes({"pairs": 1, "seed": 0, "radius": 4.0})
    far = _votes({"pairs": 1, "seed": 0})
    n_body = {k: int((label == k).sum()) for k in (1, 2)}
    for k in (1, 2):
        i, j = _bin(axes[k])
        got_near = near[i - 1:i + 2, j - 1:j + 2].max()
        got_far = far[i - 1:i + 2, j - 1:j + 2].max()
        # most records' partners are of their own body (not those within 4 px of the
        # other body or of the image edge), and their circles pass the axis (measured:
        # 512 and 411 of 576 records at the axis's bin or a neighbour); over the whole
        # image about half the pairs straddle the bodies (305 and 256)
        assert got_near >= 0.6 * n_body[k], (k, got_near, got_far, n_body[k])
        assert got_near >= 1.4 * got_far, (k, got_near, got_far, n_body[k])
    # the highest bin is one of the two axes with the radius
    peak = np.unravel_index(np.argmax(near), near.shape)
    assert min(max(abs(peak[0] - _bin(axes[k])[0]), abs(peak[1] - _bin(axes[k])[1]))
               for k in (1, 2)) <= 1


def test_radius_zero_is_the_whole_image_permutation_bit_for_bit():
    np.testing.assert_array_equal(_votes({"pairs": 2, "seed": 5}),
                                  _votes({"pairs": 2, "seed": 5, "radius": 0.0}))
