"""The equal-area chart of the coarse axis space (netsim.rigid.rotation, "The equal-area
chart"; docs/combined.md): Lambert's azimuthal projection about +x, every bin the same
solid angle, so a body's axis near omega_x = 0 keeps its peak without a rim weight.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.builder.builder import build
from netsim.errors import NetsimError
from netsim.relations import ReadoutValue
from netsim.relations.rigid import omega_from_readouts
from netsim.rigid.rotation import (
    chart_to_omega,
    equal_area_to_omega,
    fold_hemisphere,
    omega_to_equal_area,
    plane_to_omega,
)
from netsim.spec.network import network_from_data

R2 = float(np.sqrt(2.0))


@settings(max_examples=200, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_the_chart_round_trips_every_folded_axis(x, y, z):
    w = np.array([x, y, z])
    if np.linalg.norm(w) < 1e-3:
        return
    w = fold_hemisphere(w / np.linalg.norm(w))[0]
    p = omega_to_equal_area(w)
    assert np.hypot(*p) <= R2 + 1e-12
    back, inside = equal_area_to_omega(p)
    assert bool(inside)
    np.testing.assert_allclose(back, w, atol=1e-9)


def test_equal_solid_angles_map_to_equal_areas():
    # uniform directions: the fraction inside radius r of the chart is its area's share
    # of the disc of radius sqrt(2), r^2 / 2; the orthographic plane's is 1 - sqrt(1 - r^2)
    g = np.random.default_rng(0)
    w = g.normal(size=(400_000, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    w = fold_hemisphere(w)[0]
    r_ea = np.hypot(*omega_to_equal_area(w).T)
    r_or = np.hypot(w[:, 1], w[:, 2])
    for r in (0.4, 0.8, 1.0, 1.3):
        assert abs(np.mean(r_ea <= r) - r * r / 2) < 0.003, r
    for r in (0.8, 0.95):
        assert abs(np.mean(r_or <= r) - (1 - np.sqrt(1 - r * r))) < 0.003
        assert abs(np.mean(r_or <= r) - r * r / 2) > 0.02  # the plane is not equal-area


def test_readouts_of_an_equal_area_space_give_its_axis():
    w = fold_hemisphere(np.array([0.1, 0.9, -0.4]) / np.linalg.norm([0.1, 0.9, -0.4]))[0]
    p = omega_to_equal_area(w)
    r = ReadoutValue(("lambert_y", "lambert_z"), p[None], np.ones(1), np.zeros((1, 2), int))
    np.testing.assert_allclose(omega_from_readouts({"c": r}, ["c"]), w, atol=1e-12)
    # read as the orthographic plane the same numbers are another axis
    assert np.linalg.norm(plane_to_omega(p)[0] - w) > 0.05
    # axes of any other names are the paper's plane
    np.testing.assert_array_equal(chart_to_omega(p, ("a", "b"))[0], plane_to_omega(p)[0])


H, W = 30, 40


def _body(axis, noise, seed=0):
    """One rigid body filling the retina (x, y within +-1.6, a bumpy depth about -4),
    v = v_b + |Omega| omega x (x - c) plus Gaussian noise of ``noise`` (absolute)."""
    g = np.random.default_rng(seed)
    rows, cols = np.indices((H, W), dtype=float)
    x = np.stack([(cols - W / 2) / 12.0, (rows - H / 2) / 12.0,
                  -4.0 + 0.4 * np.sin(cols / 4.0) * np.cos(rows / 5.0)], -1)
    w = np.asarray(axis, float) / np.linalg.norm(axis)
    v = np.array([0.01, -0.02, 0.015]) + np.cross(0.06 * w, x - x.reshape(-1, 3).mean(0))
    return v + g.normal(0.0, noise, v.shape), fold_hemisphere(w)[0]


def _axis_votes(v, names, lim, bins, params):
    """The coarse axis space over +-lim, axes ``names``, voted by the velocity pairs of
    the records ``v`` with ``params``."""
    model = build(network_from_data({
        "name": "axis", "retina": [H, W],
        "populations": {
            "records": {"kind": "retinotopic", "fields": ["vx", "vy", "vz"]},
            "omega": {"kind": "parameter", "axes": [
                {"name": n, "range": [-lim, lim], "bins": bins} for n in names],
                "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "records", "fields": ["vx", "vy", "vz"],
                            "to": "omega.votes", "delta": 0.5,
                            "relation": "rotation_axis_from_velocity_differences",
                            "params": {"pairs": 2, "seed": 0, "radius": 10.0, **params}}}}),
        kernels="numpy")
    rec = model.populations["records"]
    for k, f in enumerate(("vx", "vy", "vz")):
        rec.state[rec.index[f]] = v[..., k]
    return model.links["votes"].votes().reshape(bins, bins)


def _space(v, chart, rim_weight, bins=65, **extra):
    names, lim = (("lambert_y", "lambert_z"), R2) if chart == "equal_area" else \
        (("omega_y", "omega_z"), 1.0)
    h = _axis_votes(v, names, lim, bins, {"rim_weight": rim_weight, **extra})
    step = 2 * lim / (bins - 1)
    j, k = np.unravel_index(np.argmax(h), h.shape)
    best = np.array([-lim + j * step, -lim + k * step])
    return h, chart_to_omega(best[None], names)[0][0]


def _angle(a, b):
    return float(np.degrees(np.arccos(min(1.0, abs(a @ b)))))


def _peak_over_background(h, truth, chart, lim):
    """The truth's bin (the best within one bin of it) over the highest bin more than
    12 degrees from the truth."""
    bins = h.shape[0]
    step = 2 * lim / (bins - 1)
    g = -lim + step * np.arange(bins)
    P = np.stack(np.meshgrid(g, g, indexing="ij"), -1)
    names = ("lambert_y", "lambert_z") if chart == "equal_area" else ("omega_y", "omega_z")
    w, inside = chart_to_omega(P, names)
    ang = np.degrees(np.arccos(np.clip(np.abs(w @ truth), 0, 1)))
    near = h[ang < 4.0].max()
    far = h[(ang > 12) & inside].max()
    return near / far


@pytest.mark.parametrize("axis", [[0.12, 0.95, 0.3], [0.0, -0.5, 0.86], [0.8, -0.3, 0.5]])
def test_equal_area_finds_an_axis_near_the_rim_where_the_rim_weight_loses_it(axis):
    # omega_x 0.12 and 0 (as the two- and three-body scenes' box and ellipsoid) and one
    # near the centre, velocity noise 0.002 per component.  Measured (65 bins): the
    # equal-area winner 1.2, 2.2, 0.5 deg off with peak / background 1.72, 1.97, 1.79;
    # the rim-weighted orthographic one 5.0, 13.6, 0.6 deg with 1.19, 0.50, 1.96.
    v, truth = _body(axis, 0.002)
    h_ea, w_ea = _space(v, "equal_area", False)
    h_rim, w_rim = _space(v, "orthographic", True)
    assert _angle(w_ea, truth) < 3.0
    ratio_ea = _peak_over_background(h_ea, truth, "equal_area", R2)
    ratio_rim = _peak_over_background(h_rim, truth, "orthographic", 1.0)
    assert ratio_ea > 1.5, ratio_ea
    if truth[0] < 0.2:  # near the rim the weight takes the peak away
        assert _angle(w_rim, truth) > 4.0
        assert ratio_ea > 1.3 * ratio_rim, (ratio_ea, ratio_rim)
    else:  # at the centre the two charts are alike
        assert _angle(w_rim, truth) < 3.0
        assert ratio_ea > 0.8 * ratio_rim, (ratio_ea, ratio_rim)


def test_equal_area_refuses_the_rim_weight_and_the_bands():
    v, _ = _body([0.3, 0.5, 0.8], 0.0)
    with pytest.raises(NetsimError, match="rim_weight"):
        _space(v, "equal_area", True)
    with pytest.raises(NetsimError, match="equal-area chart"):
        _space(v, "equal_area", False, velocity_noise=0.1)


def _space_beyond(v, bins=67, lim=1.48, **extra):
    """The equal-area space over +-lim (beyond the rim: rim_band's -w votes)."""
    h = _axis_votes(v, ("lambert_y", "lambert_z"), lim, bins, extra)
    step = 2 * lim / (bins - 1)
    return h, lambda p: tuple(int(np.rint((c + lim) / step)) for c in p)


@pytest.mark.parametrize("wx", [0.0, 0.03, 0.06])
def test_rim_band_gives_an_axis_near_the_fold_the_same_peak_at_both_ends_of_the_rim(wx):
    # An axis near omega_x = 0: its votes split between the two ends of the rim, so its
    # readout could hop between them.  With rim_band every vote at an axis w with
    # omega_x < rim_band is cast at -w too, beyond the rim: the peak stands at w and at
    # -w, about as high (the two ends' bins are not images of each other beyond the rim;
    # measured 322 / 333 and 328 / 318 at omega_x 0.03 and 0.06, equal at 0), and either
    # is the axis.
    yz = np.array([-0.5, 0.86])
    axis = np.concatenate([[wx], yz / np.linalg.norm(yz) * np.sqrt(1 - wx * wx)])
    v, truth = _body(axis, 0.002)
    h, bin_of = _space_beyond(v, rim_band=0.08)
    h0, _ = _space_beyond(v)
    here = bin_of(omega_to_equal_area(truth))
    there = bin_of(omega_to_equal_area(-truth, fold=False))
    near = lambda a, b: h[max(b[0] - 1, 0):b[0] + 2, max(b[1] - 1, 0):b[1] + 2].max()  # noqa: E731
    assert near(h, here) >= 0.9 * h.max() and near(h, there) >= 0.9 * h.max()
    assert abs(near(h, here) - near(h, there)) <= 0.05 * h.max()
    # without rim_band nothing stands beyond the rim (at omega_x = 0 both ends are on it)
    assert near(h0, here) >= 0.9 * h0.max()
    if wx > 0.02:
        assert h0[there] == 0
    j, k = np.unravel_index(np.argmax(h), h.shape)
    g = np.linspace(-1.48, 1.48, h.shape[0])
    w = equal_area_to_omega(np.array([g[j], g[k]]))[0]
    assert _angle(w, truth) < 3.0


def test_refined_equal_area_axes_keep_the_coarse_centres_sign():
    # a coarse maximum just inside the rim (omega_x 0.01) refined across omega_x = 0: the
    # equal-area axis keeps the centre's side, the paper's plane folds it over
    w0 = np.array([0.01, 0.6, 0.8])
    w0 /= np.linalg.norm(w0)
    from netsim.relations.rigid import tangent_basis

    e1, e2 = tangent_basis(w0)
    x_dir = np.array([1.0, 0.0, 0.0])
    d = -0.03 * np.array([x_dir @ e1, x_dir @ e2])  # a step toward -x in the tangent plane
    fine = ReadoutValue(("d1", "d2"), d[None], np.ones(1), np.zeros((1, 2), int))
    ea = ReadoutValue(("lambert_y", "lambert_z"), omega_to_equal_area(w0)[None],
                      np.ones(1), np.zeros((1, 2), int))
    w = omega_from_readouts({"c": ea, "f": fine}, ["c", "f"])
    assert w[0] < 0 and w @ w0 > 0.99
    orth = ReadoutValue(("omega_y", "omega_z"), w0[None, 1:], np.ones(1), np.zeros((1, 2), int))
    w_or = omega_from_readouts({"c": orth, "f": fine}, ["c", "f"])
    assert w_or[0] >= 0 and w_or @ w0 < -0.99
