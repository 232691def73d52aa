"""Consistency units (``consistency``, ``axis_consistency``) and the ``rigid_estimate`` link.

Ground truth: :func:`netsim.rigid.filtering.consistent` (the recursive-filtering test
written independently of the unit), the rigid velocity field of known motions, and the
perpendicularity of a rigid body's accelerations to its axis (4.3).
"""

from __future__ import annotations

import numpy as np
import pytest
from _estimate_networks import estimate_network

from netsim.builder.builder import build
from netsim.builder.context import UnitContext
from netsim.builder.links.estimate import ESTIMATE_FIELDS, reconcile
from netsim.rigid.filtering import consistent
from netsim.spec.network import network_from_data

REC = ["x", "y", "z", "vx", "vy", "vz"]
ACC = ["a1x", "a1y", "a1z", "a2x", "a2y", "a2z", "valid"]


def _model(n: int, unit: dict, exclude: bool = False):
    sites = {"records": {}, "motion": {}} if unit["function"] == "consistency" else \
        {"accel": {}, "motion": {}}
    fields = ["potential", "output", "claimed", "found"] \
        if unit["function"] == "consistency" else ["potential", "output"]
    links = {"m": {"kind": "one_to_one", "from": "motion", "to": "c.motion",
                   "fields": list(ESTIMATE_FIELDS)}}
    if unit["function"] == "consistency":
        links["r"] = {"kind": "one_to_one", "from": "records", "to": "c.records", "fields": REC}
    else:
        links["a"] = {"kind": "one_to_one", "from": "accel", "to": "c.accel", "fields": ACC}
    if exclude:
        sites["exclude"] = {}
        links["e"] = {"kind": "one_to_one", "from": "claimed", "to": "c.exclude"}
    return build(network_from_data({"name": "t", "retina": [1, n], "populations": {
        "records": {"kind": "retinotopic", "fields": REC},
        "accel": {"kind": "retinotopic", "fields": ACC},
        "claimed": {"kind": "retinotopic", "fields": ["output"]},
        "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS)},
        "c": {"kind": "retinotopic", "fields": fields, "unit": unit, "sites": sites}},
        "links": links}))


def _set_motion(model, W, x_b, v_b, found=2.0):
    mot = model.populations["motion"]
    i = mot.index
    mot.state[i["found"]] = found
    w = np.asarray(W, float) / max(np.linalg.norm(W), 1e-300)
    for k, c in enumerate("xyz"):
        mot.state[i[f"omega_{c}"]] = w[k]
        mot.state[i[f"Omega_{c}"]] = W[k]
        mot.state[i[f"xb_{c}"]] = x_b[k]
        mot.state[i[f"vb_{c}"]] = v_b[k]


def _run(model):
    c = model.populations["c"]
    from netsim.registry import UNIT_FUNCTIONS

    UNIT_FUNCTIONS[model.spec.populations["c"].unit.function].fn(
        UnitContext(c, np.random.default_rng(0), 0, set()))
    return {f: c.next[c.index[f]].reshape(-1).copy() for f in c.fields}


def _body(rng, n, W, x_b, v_b):
    x = rng.uniform(-1, 1, (n, 3)) + np.array([0.0, 0.0, -4.0])
    v = v_b + np.cross(W, x - x_b)
    return x, v


def test_consistency_marks_what_the_filtering_test_marks():
    rng = np.random.default_rng(3)
    W, x_b, v_b = np.array([0.02, -0.05, 0.03]), np.array([0.1, 0.0, -0.2]), \
        np.array([0.01, 0.02, -0.01])
    x, v = _body(rng, 120, W, x_b, v_b)
    v[::3] += rng.normal(scale=0.004, size=v[::3].shape)  # a third strays by various amounts
    model = _model(120, {"function": "consistency", "tolerance": 0.05})
    rec = model.populations["records"]
    rec.state[:3, 0], rec.state[3:, 0] = x.T, v.T
    _set_motion(model, W, x_b, v_b)
    out = _run(model)
    want = consistent(x, v, x_b, v_b, W, tolerance=0.05)
    assert 40 < want.sum() < 120  # the test below separates members from strays
    np.testing.assert_array_equal(out["output"] > 0.5, want)
    np.testing.assert_array_equal(out["claimed"], out["output"])
    assert set(out["found"].tolist()) == {1.0}
    # The potential is the residual in units of the tolerance: <= 1 exactly for members.
    np.testing.assert_array_equal(out["potential"] <= 1.0, want)


def test_consistency_excluded_records_are_claimed_but_never_members():
    rng = np.random.default_rng(4)
    W, x_b, v_b = np.array([0.0, 0.04, 0.03]), np.zeros(3), np.array([0.02, 0.0, 0.0])
    x, v = _body(rng, 60, W, x_b, v_b)
    model = _model(60, {"function": "consistency"}, exclude=True)
    rec = model.populations["records"]
    rec.state[:3, 0], rec.state[3:, 0] = x.T, v.T
    excl = np.zeros(60, bool)
    excl[:25] = True
    model.populations["claimed"].state[0, 0] = excl
    _set_motion(model, W, x_b, v_b)
    out = _run(model)
    np.testing.assert_array_equal(out["output"] > 0.5, ~excl)
    assert out["claimed"].tolist() == [1.0] * 60


def test_consistency_min_members_ends_the_search():
    rng = np.random.default_rng(5)
    W, x_b, v_b = np.array([0.05, 0.0, 0.0]), np.zeros(3), np.zeros(3)
    x, v = _body(rng, 40, W, x_b, v_b)
    v[12:] = rng.normal(scale=0.2, size=v[12:].shape)  # 12 records fit, 28 do not
    # as a count, or as a fraction of the 40 records (12 / 40 = 0.3)
    for need, found in (({"min_members": 12}, True), ({"min_members": 13}, False),
                        ({"min_fraction": 0.3}, True), ({"min_fraction": 0.31}, False),
                        ({"min_members": 13, "min_fraction": 0.3}, False)):
        model = _model(40, {"function": "consistency", **need})
        rec = model.populations["records"]
        rec.state[:3, 0], rec.state[3:, 0] = x.T, v.T
        _set_motion(model, W, x_b, v_b)
        out = _run(model)
        assert int(out["output"].sum()) == (12 if found else 0)
        assert out["found"][0] == float(found)
    # No motion found yet: nothing is a member.
    model = _model(40, {"function": "consistency"})
    _set_motion(model, W, x_b, v_b, found=1.0)
    assert _run(model)["output"].sum() == 0


def test_axis_consistency_keeps_records_whose_accelerations_are_perpendicular():
    rng = np.random.default_rng(6)
    w = np.array([1.0, 2.0, -2.0]) / 3.0
    n = 200
    a = rng.normal(size=(n, 2, 3))
    rigid = np.arange(n) < 120
    a[rigid] -= (a[rigid] @ w)[..., None] * w  # in the plane perpendicular to omega
    model = _model(n, {"function": "axis_consistency", "tolerance": 0.02})
    acc = model.populations["accel"]
    acc.state[:6, 0] = a.reshape(n, 6).T
    acc.state[6, 0] = 1.0
    acc.state[6, 0, :5] = 0.0  # no accelerations yet: cannot be told apart, kept
    _set_motion(model, 0.1 * w, np.zeros(3), np.zeros(3), found=1.0)
    out = _run(model)
    sines = np.abs(a @ w) / np.linalg.norm(a, axis=-1)
    want = (sines.max(axis=1) <= 0.02)
    want[:5] = True
    np.testing.assert_array_equal(out["output"] > 0.5, want)
    assert want[rigid].all() and want[~rigid].sum() < 5
    _set_motion(model, 0.1 * w, np.zeros(3), np.zeros(3), found=0.0)
    assert _run(model)["output"].sum() == 0  # no axis: no record may vote


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_reconcile_slides_ridge_maxima_to_the_crossing(seed):
    """Maxima anywhere on the ridges of nearly parallel lines: the weighted |Omega| and
    the v_Tk moved along the ridges recover the motion (the paper's viewer origin)."""
    rng = np.random.default_rng(seed)
    w = rng.normal(size=3)
    w /= np.linalg.norm(w)
    m_true = 0.06
    v_T = rng.uniform(-0.04, 0.04, 3)
    rho = np.array([0.5, -0.3, -4.0]) + rng.normal(scale=0.7, size=(150, 3))
    slopes = -np.cross(w, rho)
    # The maximum of space k: a point on the ridge's central line, off by dM_k.
    dm = rng.uniform(-0.004, 0.004, 3)
    mags = m_true + dm
    vts = v_T + slopes.mean(axis=0) * dm
    m, v = reconcile(w, rho, mags, vts)
    weights = slopes.var(axis=0) / (slopes.mean(axis=0) ** 2 + 1.0)
    assert m == pytest.approx(m_true + np.sum(weights * dm) / weights.sum(), abs=1e-12)
    np.testing.assert_allclose(v, v_T + slopes.mean(axis=0) * (m - m_true), atol=1e-12)
    # And when the maxima are at the crossing they stay there.
    m, v = reconcile(w, rho, np.full(3, m_true), v_T)
    assert m == pytest.approx(m_true) and np.allclose(v, v_T)


def _estimate_network(record_fields, origin0=(0.0, 0.0, 0.0)):
    return estimate_network(record_fields, origin0)


def test_rigid_estimate_sends_the_readouts_motion_to_every_unit():
    from netsim.simulate.simulator import Simulator

    model = build(_estimate_network(["x", "y", "z"], origin0=(0.5, 0.0, -1.0)))
    P = model.populations
    P["w"].state[P["w"].index["output"], 10, 10] = 1.0  # omega_y = omega_z = 0: (1, 0, 0)
    for k in "xyz":  # every space's maximum at (|Omega|, v_Tk) = (-0.3, 0.2): sign flips
        P[f"T{k}"].state[P[f"T{k}"].index["output"], 7, 12] = 1.0
    sim = Simulator(model)
    sim.step(2)
    m = {f: float(sim["motion"].field(f)[0]) for f in ESTIMATE_FIELDS}
    assert m["found"] == 2.0
    assert [m["omega_x"], m["omega_y"], m["omega_z"]] == [-1.0, 0.0, 0.0]
    assert [m["Omega_x"], m["Omega_y"], m["Omega_z"]] == pytest.approx([-0.3, 0.0, 0.0])
    assert [m[f"vT_{c}"] for c in "xyz"] == pytest.approx([0.2] * 3)
    # No t field: the frame is at the reference time, so x_b = origin0 and v_b = v_T.
    assert [m[f"xb_{c}"] for c in "xyz"] == pytest.approx([0.5, 0.0, -1.0])
    assert [m[f"vb_{c}"] for c in "xyz"] == pytest.approx([0.2] * 3)
    # No axis peak: nothing found, and every field 0.
    empty = build(_estimate_network(["x", "y", "z"]))
    Simulator(empty).step(2)
    assert not np.any(empty.populations["motion"].state)


def test_rigid_estimate_refuses_records_without_positions():
    from netsim.errors import NetsimError

    with pytest.raises(NetsimError, match="no field 'z'; a rigid_estimate reads"):
        _estimate_network(["x", "y"])


def test_consistency_keep_holds_last_steps_members_within_keep():
    # Hysteresis: residuals between tolerance and keep (times the scale) stay members if
    # they were members at the last step, and do not join if they were not.
    rng = np.random.default_rng(7)
    W, x_b, v_b = np.array([0.02, -0.05, 0.03]), np.array([0.1, 0.0, -0.2]), \
        np.array([0.01, 0.02, -0.01])
    x, v = _body(rng, 90, W, x_b, v_b)
    v[30:] += rng.normal(scale=0.003, size=v[30:].shape)  # 37 fit, 27 within 2x, 26 not
    unit = {"function": "consistency", "tolerance": 0.05}
    strict = _model(90, unit)
    rec = strict.populations["records"]
    rec.state[:3, 0], rec.state[3:, 0] = x.T, v.T
    _set_motion(strict, W, x_b, v_b)
    base = _run(strict)
    potential = base["potential"]  # residual / (tolerance * scale)
    band = (potential > 1.0) & (potential <= 2.0)  # within keep = 2 x tolerance only
    assert band.sum() >= 5 and (potential > 2.0).sum() >= 5
    model = _model(90, dict(unit, keep=0.1))
    rec = model.populations["records"]
    rec.state[:3, 0], rec.state[3:, 0] = x.T, v.T
    _set_motion(model, W, x_b, v_b)
    c = model.populations["c"]
    was = np.zeros(90, bool)
    was[::2] = True  # half of every kind were members at the last step
    c.state[c.index["output"], 0] = was
    out = _run(model)
    want = (potential <= 1.0) | (was & (potential <= 2.0))
    np.testing.assert_array_equal(out["output"] > 0.5, want)
    assert np.any(band & was) and np.any(band & ~was)
    # without keep the same state changes nothing: each step's test alone
    c2 = strict.populations["c"]
    c2.state[c2.index["output"], 0] = was
    np.testing.assert_array_equal(_run(strict)["output"] > 0.5, potential <= 1.0)


PAIR = ["vx", "vy", "vz", "confidence", "region"]


def _pair_model(shape, unit, exclude=False):
    sites = {"records": {}, "motion": {}}
    links = {"m": {"kind": "one_to_one", "from": "motion", "to": "c.motion",
                   "fields": list(ESTIMATE_FIELDS)},
             "r": {"kind": "one_to_one", "from": "records", "to": "c.records", "fields": PAIR}}
    if exclude:
        sites["exclude"] = {}
        links["e"] = {"kind": "one_to_one", "from": "claimed", "to": "c.exclude"}
    return build(network_from_data({"name": "t", "retina": list(shape), "populations": {
        "records": {"kind": "retinotopic", "fields": PAIR},
        "claimed": {"kind": "retinotopic", "fields": ["output"]},
        "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS)},
        "c": {"kind": "retinotopic", "fields": ["potential", "output"], "unit": unit,
              "sites": sites}},
        "links": links}))


def _two_bodies(shape, W_a, W_b, rng):
    """Velocities of two rigid bodies, (2.5) at points of a bumpy surface: the left
    half turns by W_a (region 1), the right half by W_b (region 2)."""
    h, w = shape
    rows, cols = np.indices(shape)
    z = -4.0 + 0.3 * np.sin(rows / 3.0) * np.cos(cols / 4.0) + rng.uniform(-0.05, 0.05, shape)
    x = np.stack([(cols - w / 2) / 16.0 * -z, (rows - h / 2) / 16.0 * -z, z], -1)
    left = cols < w // 2
    v = np.where(left[..., None], np.cross(W_a, x - [0, 0, -4.0]) + [0.01, 0, 0],
                 np.cross(W_b, x - [0.5, 0, -4.0]) + [0, -0.02, 0.01])
    return v, left


def _fill_pairs(model, v, left):
    rec = model.populations["records"]
    rec.state[0:3] = np.moveaxis(v, -1, 0)
    rec.state[3] = 1.0
    rec.state[4] = np.where(left, 1.0, 2.0)


W_A, W_B = np.array([0.0, 0.05, 0.02]), np.array([0.04, -0.01, 0.03])  # 44 deg apart


def _pair_case(seed, exclude=False):
    """Two rigid bodies of 20 x 20 records each, the test at tolerance 0.2, 8 pairs
    within 6 px: (model, velocities, left half, rng, shape)."""
    rng = np.random.default_rng(seed)
    shape = (20, 40)
    v, left = _two_bodies(shape, W_A, W_B, rng)
    unit = {"function": "pair_axis_consistency", "tolerance": 0.2, "pairs": 8, "radius": 6.0}
    model = _pair_model(shape, unit, exclude=exclude)
    _fill_pairs(model, v, left)
    return model, v, left, rng, shape


def test_pair_axis_consistency_keeps_the_records_that_turn_about_the_axis():
    model, v, left, rng, shape = _pair_case(8)
    W_a, W_b = W_A, W_B
    _set_motion(model, W_a, np.zeros(3), np.zeros(3), found=1.0)
    out = _run(model)
    ok, ratio = out["output"].reshape(shape) > 0.5, out["potential"].reshape(shape)
    # Body a's velocity differences are exactly perpendicular to its axis: ratio 0, kept;
    # a record without a pair (all its partners off the image or across the seam: ratio
    # 1) shows nothing and is dropped; body b's differences are perpendicular to its own
    # axis, 44 deg away: few of them can have a's.
    paired = ratio < 1.0
    assert paired[left].mean() > 0.97
    np.testing.assert_allclose(ratio[left & paired], 0.0, atol=1e-12)
    np.testing.assert_array_equal(ok[left], paired[left])
    assert ok[~left].mean() < 0.1
    # The axis's scale and sign do not matter (a unit axis is compared).
    _set_motion(model, -7.0 * W_a, np.zeros(3), np.zeros(3), found=1.0)
    np.testing.assert_array_equal(_run(model)["output"].reshape(shape) > 0.5, ok)
    # Body b's axis keeps body b and drops body a.
    _set_motion(model, W_b, np.zeros(3), np.zeros(3), found=1.0)
    ok_b = _run(model)["output"].reshape(shape) > 0.5
    assert ok_b[~left].mean() > 0.97 and ok_b[left].mean() < 0.1
    # No axis found: no record may vote.
    _set_motion(model, W_a, np.zeros(3), np.zeros(3), found=0.0)
    assert _run(model)["output"].sum() == 0


def test_pair_axis_consistency_pairs_within_a_region_only():
    model, v, left, rng, shape = _pair_case(9, exclude=True)
    W_a = W_A
    _set_motion(model, W_a, np.zeros(3), np.zeros(3), found=1.0)
    # One region for both bodies: body a's records near the seam pair with body b's
    # and lose their exact zero ratio; with the regions, none does (above).
    model.populations["records"].state[4] = 1.0
    seam = left & (np.indices(shape)[1] >= shape[1] // 2 - 6)  # within radius of b
    ratio = _run(model)["potential"].reshape(shape)
    assert ratio[left & ~seam].max() < 1e-12 < ratio[seam].max()
    # Unconfident partners are no pairs (their velocities, made random here, change no
    # ratio); unconfident and excluded records are 0.
    _fill_pairs(model, v, left)
    rec = model.populations["records"]
    rec.state[3, :, : shape[1] // 4] = 0.0
    rec.state[0:3, :, : shape[1] // 4] = rng.normal(size=(3, shape[0], shape[1] // 4))
    claimed = np.zeros(shape)
    claimed[:5] = 1.0
    model.populations["claimed"].state[0] = claimed
    out = _run(model)
    ok = out["output"].reshape(shape) > 0.5
    ratio = out["potential"].reshape(shape)
    near = ratio[:, shape[1] // 4: shape[1] // 4 + 6]  # partners among the random ones
    assert near[near < 1.0].max() < 1e-12
    assert not ok[:, : shape[1] // 4].any() and not ok[:5].any()
    assert ok[5:, shape[1] // 4 + 6: shape[1] // 2].mean() > 0.97
