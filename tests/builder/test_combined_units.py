"""The unit functions of the combined network (netsim/builder/units/sampling.py) and the
C-order one_to_one link between a value population and a retinotopic one."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from netsim.builder.builder import build
from netsim.builder.units.sampling import POINT_ACCEL_FIELDS, sample_at
from netsim.errors import NetsimError
from netsim.simulate.simulator import InputSchedule, Simulator
from netsim.spec.network import network_from_data


def bilinear(a, r, c):
    """Independent bilinear interpolation at (r, c) (inside the image)."""
    r0, c0 = int(np.floor(r)), int(np.floor(c))
    r1, c1 = min(r0 + 1, a.shape[0] - 1), min(c0 + 1, a.shape[1] - 1)
    fr, fc = r - r0, c - c0
    return ((1 - fr) * (1 - fc) * a[r0, c0] + (1 - fr) * fc * a[r0, c1]
            + fr * (1 - fc) * a[r1, c0] + fr * fc * a[r1, c1])


def sampler_model(shape, fields=("a", "b", "inside"), extra_at=False):
    pops = {
        "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
        "flow2": {"kind": "retinotopic", "fields": ["u", "v"]},
        "val": {"kind": "retinotopic", "fields": ["a", "b"]},
        "moved": {"kind": "retinotopic", "fields": list(fields),
                  "unit": {"function": "sample_displaced"},
                  "sites": {"at": {}, "field": {}}}}
    links = {"d": {"kind": "one_to_one", "from": "flow", "fields": ["u", "v"], "to": "moved.at"},
             "f": {"kind": "one_to_one", "from": "val", "fields": ["a", "b"],
                   "to": "moved.field"}}
    if extra_at:
        links["d2"] = {"kind": "one_to_one", "from": "flow2", "fields": ["u", "v"],
                       "to": "moved.at"}
    return build(network_from_data({"name": "s", "retina": list(shape), "populations": pops,
                                    "links": links}))


def test_sample_displaced_is_bilinear_at_the_displaced_position():
    rng = np.random.default_rng(3)
    H, W = 9, 11
    model = sampler_model((H, W), extra_at=True)
    a, b = rng.normal(size=(2, H, W))
    u, v = rng.uniform(-1.5, 1.5, size=(2, H, W))
    u2, v2 = rng.uniform(-0.5, 0.5, size=(2, H, W))
    model.populations["val"].state[:] = [a, b]
    model.populations["flow"].state[:] = [u, v]
    model.populations["flow2"].state[:] = [u2, v2]  # the at site sums both links
    sim = Simulator(model)
    sim.step()
    got_a, got_b, inside = (sim["moved"].field(f) for f in ("a", "b", "inside"))
    checked = 0
    for r in range(H):
        for c in range(W):
            rr, cc = r + v[r, c] + v2[r, c], c + u[r, c] + u2[r, c]
            ok = 0 <= rr <= H - 1 and 0 <= cc <= W - 1
            assert inside[r, c] == float(ok)
            if ok:
                assert got_a[r, c] == pytest.approx(bilinear(a, rr, cc), abs=1e-12)
                assert got_b[r, c] == pytest.approx(bilinear(b, rr, cc), abs=1e-12)
                checked += 1
    assert checked > 30


def test_sample_at_matches_map_coordinates_and_zeroes_confidence_outside():
    rng = np.random.default_rng(0)
    vals = rng.normal(size=(2, 6, 7))
    d_col, d_row = rng.uniform(-2, 2, size=(2, 6, 7))
    got, inside = sample_at(vals, d_col, d_row, order=3)
    rows, cols = np.indices((6, 7)) + np.stack([d_row, d_col])
    ref = ndimage.map_coordinates(vals[1], [rows, cols], order=3, mode="nearest")
    np.testing.assert_allclose(got[1], ref)
    assert 0 < inside.sum() < inside.size
    model = sampler_model((1, 3), fields=("a", "confidence"))
    model.populations["val"].state[:] = 1.0
    model.populations["flow"].state[0] = [[0.0, 0.5, 1.5]]  # the last one leaves the image
    sim = Simulator(model)
    sim.step()
    assert sim["moved"].field("confidence").tolist() == [[1.0, 1.0, 0.0]]


def accel_model(params=None):
    pops = {f"p{k}": {"kind": "retinotopic", "fields": ["vx", "vy", "vz", "c"]} for k in (1, 2, 3)}
    pops["acc"] = {"kind": "retinotopic", "fields": list(POINT_ACCEL_FIELDS),
                   "unit": {"function": "point_accelerations", **(params or {})},
                   "sites": {"v1": {}, "v2": {}, "v3": {}}}
    links = {f"l{k}": {"kind": "one_to_one", "from": f"p{k}", "to": f"acc.v{k}",
                       "fields": ["vx", "vy", "vz", "c"]} for k in (1, 2, 3)}
    return build(network_from_data({"name": "a", "retina": [2, 3], "populations": pops,
                                    "links": links}))


def test_point_accelerations_are_the_finite_differences_and_valid_only_where_confident():
    rng = np.random.default_rng(1)
    model = accel_model({"dt": 0.5, "min_speed": 0.3})
    v = rng.normal(size=(3, 3, 2, 3))
    for k in range(3):
        st = model.populations[f"p{k + 1}"].state
        st[:3] = v[k]
        st[3] = 1.0
    model.populations["p2"].state[3, 0, 0] = 0.5          # one unsure velocity
    model.populations["p1"].state[:3, 1, 2] = 0.1        # one slow point (|v1| < 0.3)
    sim = Simulator(model)
    sim.step()
    acc = sim["acc"]
    v1 = model.populations["p1"].state[:3]
    a1 = (v[1] - v1) / 0.5
    a2 = (v[2] - v[1]) / 0.5
    valid = acc.field("valid")
    assert valid[0, 0] == 0 and valid[1, 2] == 0
    assert valid.sum() == 4
    for k, c in enumerate("xyz"):
        np.testing.assert_allclose(acc.field(f"a1{c}")[valid > 0], a1[k][valid > 0])
        np.testing.assert_allclose(acc.field(f"a2{c}")[valid > 0], a2[k][valid > 0])
        assert acc.field(f"a1{c}")[0, 0] == 0.0


def gate_model(params):
    return build(network_from_data({"name": "g", "retina": [1, 4], "populations": {
        "m": {"kind": "retinotopic", "fields": ["output", "prior"]},
        "g": {"kind": "retinotopic", "fields": ["output", "marks"],
              "unit": {"function": "open_until_marked", **params},
              "sites": {"marks": {}, "prior": {}}}},
        "links": {"l": {"kind": "one_to_one", "from": "m", "to": "g.marks"},
                  "p": {"kind": "one_to_one", "from": "m", "fields": ["prior"],
                        "to": "g.prior"}}}))


@pytest.mark.parametrize("params, marks, expect_out, expect_marks", [
    # nothing marked: the prior (>= 0.5) decides who is open
    ({"prior_threshold": 0.5}, [0, 0, 0, 0], [1, 1, 1, 0], [0, 0, 0, 0]),
    # marked: the marks, whatever the prior
    ({"prior_threshold": 0.5}, [0, 0, 0, 1], [0, 0, 0, 1], [0, 0, 0, 1]),
    # one mark is fewer than half of the three the prior admits: the prior still decides
    ({"prior_threshold": 0.5, "min_marks": 0.5}, [0, 1, 0, 0], [1, 1, 1, 0], [0, 1, 0, 0]),
    ({"prior_threshold": 0.5, "min_marks": 0.5}, [1, 1, 0, 0], [1, 1, 0, 0], [1, 1, 0, 0]),
    # the switch off: open everywhere and every unit marked (a rule-same cut cuts nothing)
    ({"prior_threshold": 0.5, "enabled": False}, [0, 1, 0, 0], [1, 1, 1, 1], [1, 1, 1, 1]),
])
def test_open_until_marked(params, marks, expect_out, expect_marks):
    model = gate_model(params)
    frames = np.zeros((1, 2, 1, 4))
    frames[0, 0, 0] = marks
    frames[0, 1, 0] = [1.0, 0.9, 0.5, 0.1]
    sim = Simulator(model, inputs=InputSchedule(frames, "m", ("output", "prior"), stacked=True))
    sim.step()
    assert sim["g"].output[0].tolist() == expect_out
    assert sim["g"].field("marks")[0].tolist() == expect_marks


def value_to_retina(bins, retina=(3, 4)):
    return network_from_data({"name": "c", "retina": list(retina), "populations": {
        "members": {"kind": "value", "axis": {"name": "record", "range": [0, bins - 1],
                                              "bins": bins}, "fields": ["output"]},
        "pix": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "norm"},
                "sites": {"input": {}}}},
        "links": {"in": {"kind": "one_to_one", "from": "members", "to": "pix.input"}}})


def test_one_to_one_from_a_value_population_is_c_order():
    model = build(value_to_retina(12))
    model.populations["members"].state[0] = np.arange(12.0) - 5.0
    sim = Simulator(model)
    sim._changed.add("members")  # noqa: SLF001 - the value set by hand counts as an input
    sim.step()
    got = sim["pix"].output
    for i in range(12):
        assert got[divmod(i, 4)] == abs(i - 5.0)
    link = sim.inspect("pix", (2, 1)).links[0]
    assert link.source_index == (9,) and link.source_output == (4.0,)


def test_one_to_one_value_population_of_another_size_is_refused():
    with pytest.raises(NetsimError, match="shape mismatch"):
        build(value_to_retina(10))
