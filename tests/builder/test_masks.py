"""Masks on every link family: per-link bits (stencil) and per-source bits (constraint,
one_to_one, weights), against accumulators and sums built independently with numpy."""

from __future__ import annotations

import numpy as np
import pytest
from skimage.transform import hough_line

from netsim.builder.builder import build
from netsim.errors import NetsimError
from netsim.simulate.simulator import Simulator
from netsim.spec.network import network_from_data


def _kernels():
    try:
        import numba  # noqa: F401
    except ImportError:
        return ["numpy"]
    return ["numpy", "numba"]


THETA = np.linspace(-np.pi / 2, np.pi / 2, 90, endpoint=False)


def hough_net(shape, mask=True, invert=False):
    return network_from_data(hough_data(shape, mask, invert))


def hough_data(shape, mask=True, invert=False):
    offset = int(np.ceil(np.hypot(*shape)))
    links = {"votes": {"kind": "constraint", "from": "edges", "to": "lines.votes",
                       "relation": "line_through_point", "weight": "edge", "delta": 0.5,
                       "params": {"sampling": "bins"}}}
    if mask:
        links["quiet"] = {"kind": "mask", "from": "marks", "to": "votes", "invert": invert}
    return {"name": "masked_hough", "retina": list(shape), "populations": {
        "edges": {"kind": "retinotopic", "fields": ["edge"]},
        "marks": {"kind": "retinotopic", "fields": ["output"]},
        "lines": {"kind": "parameter", "axes": [
            {"name": "r", "range": [-offset, offset], "bins": 2 * offset + 1},
            {"name": "theta", "range": [float(THETA[0]), float(THETA[-1])],
             "bins": len(THETA)}],
            "unit": {"function": "accumulator", "normalise": False, "mode": "replace"},
            "sites": {"votes": {"function": "sum"}}}}, "links": links}


def numpy_hough(image):
    """hough_line's accumulator written out: r = round(x cos + y sin) (half away)."""
    offset = int(np.ceil(np.hypot(*image.shape)))
    acc = np.zeros((2 * offset + 1, len(THETA)))
    rows, cols = np.nonzero(image)
    r = cols[:, None] * np.cos(THETA) + rows[:, None] * np.sin(THETA)
    r = np.trunc(r + np.copysign(0.5, r)).astype(int) + offset
    np.add.at(acc, (r, np.broadcast_to(np.arange(len(THETA)), r.shape)), 1.0)
    return acc


@pytest.mark.parametrize("kernels", _kernels())
@pytest.mark.parametrize("invert", [False, True])
def test_masked_constraint_votes_are_those_of_the_unmasked_sources(rng, kernels, invert):
    shape = (40, 50)
    edges = rng.random(shape) < 0.08
    marks = rng.random(shape) < 0.5
    model = build(hough_net(shape, invert=invert), kernels=kernels)
    model.populations["edges"].state[0] = edges
    model.populations["marks"].state[0] = marks
    sim = Simulator(model)
    sim.step()  # step 1 votes with every source; the mask reads the marks of step 0
    np.testing.assert_array_equal(sim["lines"].field("potential"), numpy_hough(edges))
    sim.step()
    keep = edges & (~marks if invert else marks)
    got = np.asarray(sim["lines"].field("potential"))
    np.testing.assert_array_equal(got, numpy_hough(keep))
    np.testing.assert_array_equal(got, hough_line(keep, theta=THETA)[0])
    assert got.sum() == keep.sum() * len(THETA) < edges.sum() * len(THETA)


def test_both_kernels_agree_on_masked_flow_votes(rng):
    """flow_line votes (weighted by a field, delta > 1/2) with half the sources masked."""
    shape = (30, 40)
    net = {"name": "masked_flow", "retina": list(shape), "populations": {
        "flow": {"kind": "retinotopic", "fields": ["u", "v", "w"]},
        "marks": {"kind": "retinotopic", "fields": ["output"]},
        "lines": {"kind": "parameter", "axes": [
            {"name": "r", "range": [-60, 60], "bins": 241},
            {"name": "theta", "range": [-1.5707963267948966, 1.5620696805349010],
             "bins": 360}],
            "unit": {"function": "accumulator", "normalise": False, "mode": "replace"},
            "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "flow", "fields": ["u", "v"],
                            "to": "lines.votes", "relation": "flow_line", "weight": "w",
                            "delta": 1.5},
                  "quiet": {"kind": "mask", "from": "marks", "to": "votes"}}}
    u, v, w = rng.normal(size=(3,) + shape)
    marks = rng.random(shape) < 0.5
    out = {}
    for kernels in _kernels():
        model = build(network_from_data(net), kernels=kernels)
        model.populations["flow"].state[:] = [u, v, np.abs(w)]
        model.populations["marks"].state[0] = marks
        sim = Simulator(model)
        sim.step(2)
        out[kernels] = np.array(sim["lines"].field("potential"))
        # The masked family equals the same family with the masked sources' weight 0.
        ref = build(network_from_data({**net, "links": {"votes": net["links"]["votes"]}}),
                    kernels=kernels)
        ref.populations["flow"].state[:] = [u, v, np.abs(w) * marks]
        rsim = Simulator(ref)
        rsim.step()
        np.testing.assert_array_equal(out[kernels], rsim["lines"].field("potential"))
    if len(out) == 2:
        np.testing.assert_array_equal(out["numpy"], out["numba"])


def _pair_net(kind, function, extra=None):
    axis = {"name": "a", "range": [0, 5], "bins": 6}
    link = {"kind": kind, "from": "x", "to": "y.input"}
    link.update(extra or {})
    links = {"xy": link, "cut": {"kind": "mask", "from": "marks", "to": "xy"},
             "zy": {"kind": "one_to_one", "from": "z", "to": "y.input", "weight": 0.5}}
    return network_from_data({"name": "pair", "populations": {
        "x": {"kind": "value", "axis": axis, "fields": ["output"]},
        "z": {"kind": "value", "axis": axis, "fields": ["output"]},
        "marks": {"kind": "value", "axis": axis, "fields": ["output"]},
        "y": {"kind": "value", "axis": axis, "sites": {"input": {"function": function}},
              "unit": {"function": "test_copy"}}}, "links": links})


def _run(spec, x, z, marks, steps=2):
    model = build(spec)
    for name, val in (("x", x), ("z", z), ("marks", marks)):
        model.populations[name].state[0] = val
    sim = Simulator(model)
    sim.step(steps)
    return sim, np.array(sim["y"].output)


@pytest.mark.parametrize("function", ["sum", "mean", "max", "min", "product"])
def test_masked_one_to_one_sends_nothing(rng, function):
    x, z = rng.normal(size=(2, 6))
    marks = np.array([1, 0, 1, 1, 0, 0], float)
    on = marks >= 0.5
    sim, y = _run(_pair_net("one_to_one", function, {"weight": 2.0}), x, z, marks)
    want = {"sum": np.where(on, 2 * x, 0) + 0.5 * z,
            "mean": (np.where(on, 2 * x, 0) + 0.5 * z) / (2 * on + 0.5),
            "max": np.where(on, np.maximum(2 * x, 0.5 * z), 0.5 * z),
            "min": np.where(on, np.minimum(2 * x, 0.5 * z), 0.5 * z),
            "product": np.where(on, 2 * x, 1) * 0.5 * z}[function]
    np.testing.assert_allclose(y, want, rtol=1e-12)
    links = {lk.family: lk for lk in sim.inspect("y", (1,)).links}
    assert links["xy"].per_source and not links["xy"].enabled and links["zy"].enabled
    assert "enabled bits: per source for xy, zy" in str(sim.inspect("y", (1,)))
    assert "masked families it feeds (its bit per source): xy enabled=0" in str(
        sim.inspect("x", (4,)))


@pytest.mark.parametrize("function", ["sum", "mean", "max"])
def test_masked_weights_drop_the_disabled_columns(rng, function):
    W = rng.normal(size=(6, 6)) * (rng.random((6, 6)) < 0.7)
    if function == "mean":  # a mean site divides by positive weight sums only
        W = np.abs(W)
    x, z = rng.normal(size=(2, 6))
    marks = np.array([0, 1, 1, 0, 1, 1], float)
    on = marks >= 0.5
    sim, y = _run(_pair_net("weights", function, {"matrix": W.tolist()}), x, z, marks)
    Wm = W[:, on]
    if function == "sum":
        want = Wm @ x[on] + 0.5 * z
    elif function == "mean":
        want = (Wm @ x[on] + 0.5 * z) / (Wm.sum(axis=1) + 0.5)
    else:
        prod = np.where(Wm != 0, Wm * x[on], -np.inf)
        want = np.maximum(prod.max(axis=1), 0.5 * z)
    np.testing.assert_allclose(y, want, rtol=1e-10)
    bits = {lk.source_index: lk.enabled for lk in sim.inspect("y", (2,)).links
            if lk.family == "xy"}
    assert bits == {(j,): bool(on[j]) for j in np.flatnonzero(W[2])}


def test_mask_bits_rerun_a_quiescent_stateless_target_and_nothing_else(rng):
    """The target of a mask whose bits changed runs again though its sources are
    quiescent; marks that do not change change no bit and rerun nothing."""
    x, z = rng.normal(size=(2, 6))
    marks = np.ones(6)
    model = build(_pair_net("one_to_one", "sum"))
    for name, val in (("x", x), ("z", z), ("marks", marks)):
        model.populations[name].state[0] = val
    sim = Simulator(model)
    sim.step(3)
    np.testing.assert_allclose(sim["y"].output, x + 0.5 * z)
    family = model.links["xy"]
    assert family.enabled.all() and not family.masked
    # A quiescent network: nothing changes, so nothing runs and no bit moves.
    assert sim._changed == set()
    marks2 = np.array([1, 1, 0, 1, 1, 1.0])
    model.populations["marks"].state[0] = marks2
    sim._changed.add("marks")  # as the input schedule marks a new frame
    sim.step()  # the mask reads the new marks; y runs in the next step
    assert family.enabled.tolist() == [True, True, False, True, True, True]
    assert "y" in sim._dirty
    sim.step()
    np.testing.assert_allclose(sim["y"].output, np.where(marks2 > 0.5, x, 0) + 0.5 * z)
    sim.step(2)
    assert sim._changed == set() and sim._dirty == set()


def test_checkpoint_keeps_per_source_bits(tmp_path, rng):
    x, z = rng.normal(size=(2, 6))
    marks = np.array([1, 0, 1, 0, 1, 0.0])
    sim, y = _run(_pair_net("one_to_one", "sum"), x, z, marks)
    sim.save_checkpoint(tmp_path / "ck.npz")
    fresh = Simulator(build(_pair_net("one_to_one", "sum")))
    fresh.restore(tmp_path / "ck.npz")
    assert fresh.model.links["xy"].enabled.tolist() == [True, False] * 3
    assert fresh.model.links["xy"].masked
    fresh.step()
    np.testing.assert_allclose(fresh["y"].output, y)


def test_winner_take_all_population_drives_a_mask():
    """Only the lines a winner-take-all population keeps vote for the FOE (mask from the
    WTA onto a constraint family whose sources are another parameter space)."""
    axes = [{"name": "r", "range": [-60, 60], "bins": 121},
            {"name": "theta", "range": [-1.5707963267948966, 1.5620696805349010],
             "bins": 360}]
    foe_axes = [{"name": "foe_x", "range": [-0.5, 39.5], "bins": 81},
                {"name": "foe_y", "range": [-0.5, 39.5], "bins": 81}]
    net = {"name": "wta_mask", "populations": {
        "lines": {"kind": "parameter", "axes": axes, "fields": ["output"]},
        "peaks": {"kind": "parameter", "axes": axes, "fields": ["output"],
                  "unit": {"function": "winner_take_all", "radius": 1},
                  "sites": {"input": {"function": "sum"}}},
        "foe": {"kind": "parameter", "axes": foe_axes,
                "unit": {"function": "accumulator", "normalise": False, "mode": "replace"},
                "sites": {"votes": {"function": "sum"}}}},
        "links": {"wta": {"kind": "one_to_one", "from": "lines", "to": "peaks.input"},
                  "foe_votes": {"kind": "constraint", "from": "lines", "to": "foe.votes",
                                "relation": "foe_from_lines", "weight": "output"},
                  "winners_only": {"kind": "mask", "from": "peaks", "to": "foe_votes",
                                   "threshold": 2.0}}}
    rng = np.random.default_rng(5)
    H = np.zeros((121, 360))  # 80 lines, some next to each other (they compete)
    rows, cols = rng.integers(30, 90, 80), rng.integers(0, 360, 80)
    H[rows, cols] = rng.uniform(0.5, 6.0, 80)
    H[rows[:20] + 1, cols[:20]] = rng.uniform(0.5, 6.0, 20)
    model = build(network_from_data(net))
    model.populations["lines"].state[0] = H
    sim = Simulator(model)
    sim.step(3)  # 1: peaks; 2: mask reads them; 3: foe votes from the winners only
    ndi = pytest.importorskip("scipy.ndimage")
    winners = (H >= ndi.maximum_filter(H, size=3, mode="constant", cval=-np.inf)) & (H >= 2)
    assert model.links["foe_votes"].enabled.tolist() == winners.tolist()
    links = {k: v for k, v in net["links"].items() if k != "winners_only"}
    ref = build(network_from_data({**net, "links": links}))
    ref.populations["lines"].state[0] = H * winners
    rsim = Simulator(ref)
    rsim.step()
    np.testing.assert_allclose(sim["foe"].field("potential"), rsim["foe"].field("potential"),
                               rtol=1e-12)
    full = build(network_from_data({**net, "links": links}))
    full.populations["lines"].state[0] = H
    fsim = Simulator(full)
    fsim.step()
    lost = fsim["foe"].field("potential") - sim["foe"].field("potential")
    unit = np.unravel_index(int(np.argmax(lost * (sim["foe"].field("potential") > 0))),
                            lost.shape)
    report = sim.inspect("foe", unit)
    off = [lk for lk in report.links if not lk.enabled]
    assert sum(lk.weight for lk in off) == pytest.approx(lost[unit]) and lost[unit] > 0
    assert report.links and all(lk.per_source for lk in report.links)
    on = [lk for lk in report.links if lk.enabled]
    assert sum(lk.weight for lk in on) == pytest.approx(report.fields["potential"])
    assert any(not lk.enabled for lk in report.links)  # masked lines are listed, off


@pytest.mark.parametrize(("change", "text"), [
    ({"quiet": {"kind": "mask", "from": "lines", "to": "votes"}},
     "shape mismatch: 'lines' has shape [131, 90] but the units of 'votes' have shape "
     "[40, 50]"),
    ({"quiet": {"kind": "mask", "from": "marks", "to": "votes", "rule": "same"}},
     "rule 'same' compares the two ends of a link, but 'votes' is a constraint family"),
    ({"ro": {"kind": "readout", "from": "lines"},
      "quiet": {"kind": "mask", "from": "marks", "to": "ro"}},
     "link family 'ro' is a readout family; masks act on stencil, constraint"),
])
def test_bad_masks_are_one_line_errors(change, text):
    data = hough_data((40, 50), mask=False)
    data["links"].update(change)
    with pytest.raises(NetsimError) as exc:
        network_from_data(data)
    assert text in str(exc.value) and "\n" not in str(exc.value)


def test_parameter_mask_onto_retinotopic_stencil_is_refused_with_unknown_retina():
    net = {"name": "bad", "retina": "input", "populations": {
        "flow": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "test_copy"},
                 "sites": {"input": {"function": "mean"}}},
        "peaks": {"kind": "parameter", "fields": ["output"],
                  "axes": [{"name": "a", "range": [0, 1], "bins": 4}]}},
        "links": {"avg": {"kind": "stencil", "from": "flow", "to": "flow.input",
                          "offsets": [[0, 1], [1, 0]]},
                  "cut": {"kind": "mask", "from": "peaks", "to": "avg"}}}
    with pytest.raises(NetsimError, match="'peaks' is a parameter population but the units "
                                          "of 'avg' are retinotopic"):
        network_from_data(net)



# ------------------------------------------------- a readout's winner drives a mask

from netsim.relations import Votes, relation  # noqa: E402
from netsim.spec.schema import Scalar  # noqa: E402


@relation("test_value_bin", inputs=("x",))
def _value_bin(src, space, params):
    """Each record votes for its value."""
    return Votes((src.values[0][:, None],), distinct=True)


@relation("test_near_winner", inputs=("x",), readouts=1,
          params={"tolerance": Scalar("float", default=0.5)})
def _near_winner(src, space, params):
    """A record votes for its own index when its value is within tolerance of the
    readout's winning value (a toy of rigid_membership's test (4.6))."""
    best = src.readout(0).best
    x = src.values[0]
    if best is None:
        return Votes((np.full((src.n, 1), np.nan),), distinct=True)
    near = np.abs(x - best[0]) <= params["tolerance"]
    return Votes((np.where(near, src.index.astype(float), np.nan)[:, None],), distinct=True)


def test_a_readout_winner_masks_its_records_out_of_the_votes():
    """Backward masking in miniature: the records near the histogram's winner (a value
    population filled through a readout) are masked out of the histogram's votes, which
    re-accumulate from the rest, whose winner is the second cluster."""
    rng = np.random.default_rng(2)
    x = np.concatenate([np.full(12, 3.0), np.full(8, 7.0), rng.choice([0.0, 5.0, 9.0], 6)])
    n = x.size
    hist_axis = {"name": "x", "range": [0, 9], "bins": 10}
    rec_axis = {"name": "record", "range": [0, n - 1], "bins": n}
    acc = {"function": "accumulator", "normalise": False, "mode": "replace"}
    model = build(network_from_data({"name": "backward", "populations": {
        "rec": {"kind": "value", "axis": rec_axis, "fields": ["x"]},
        "hist": {"kind": "value", "axis": hist_axis, "unit": acc,
                 "sites": {"votes": {"function": "sum"}}},
        "members": {"kind": "value", "axis": rec_axis, "unit": acc,
                    "sites": {"votes": {"function": "sum"}}}},
        "links": {
            "hist_votes": {"kind": "constraint", "from": "rec", "to": "hist.votes",
                           "relation": "test_value_bin"},
            "winner": {"kind": "readout", "from": "hist", "field": "potential",
                       "refine": "none"},
            "member_votes": {"kind": "constraint", "from": "rec", "to": "members.votes",
                             "relation": "test_near_winner", "readouts": ["winner"]},
            "found_out": {"kind": "mask", "from": "members", "field": "potential",
                          "to": "hist_votes", "invert": True}}}))
    model.populations["rec"].state[0] = x
    sim = Simulator(model)
    sim.step(2)  # 1: the histogram; 2: the records near its winner
    np.testing.assert_array_equal(sim["hist"].field("potential"),
                                  np.bincount(x.astype(int), minlength=10))
    np.testing.assert_array_equal(sim["members"].field("potential"), x == 3.0)
    sim.step(2)  # 3: the mask reads the members; 4: the histogram of the rest
    assert model.links["hist_votes"].enabled.tolist() == (x != 3.0).tolist()
    np.testing.assert_array_equal(sim["hist"].field("potential"),
                                  np.bincount(x[x != 3.0].astype(int), minlength=10))
    sim.step()  # 5: the next winner's records
    assert model.readouts["winner"].read().best[0] == 7.0
    np.testing.assert_array_equal(sim["members"].field("potential"), x == 7.0)


def test_two_masks_onto_one_family_and_their_bits(rng):
    """A source votes only where both masks enable it, whichever mask's source changes
    last: the accumulator is hough_line's of the edges both masks leave."""
    shape = (24, 30)
    data = hough_data(shape)
    data["populations"]["keep"] = {"kind": "retinotopic", "fields": ["output"]}
    data["links"]["also"] = {"kind": "mask", "from": "keep", "to": "votes", "invert": True}
    model = build(network_from_data(data))
    edges = rng.random(shape) < 0.2
    marks, drop = rng.random(shape) < 0.6, rng.random(shape) < 0.3
    model.populations["edges"].state[0] = edges
    model.populations["marks"].state[0] = marks
    model.populations["keep"].state[0] = drop
    fam = model.links["votes"]
    for order in (model.masks, model.masks[::-1]):  # the last one applied sets nothing alone
        fam.set_enabled(np.ones(shape, bool))
        for mask in order:
            mask.apply()
        np.testing.assert_array_equal(fam.enabled, marks & ~drop)
        want, _, _ = hough_line(edges & marks & ~drop, theta=THETA)
        np.testing.assert_array_equal(fam.votes(), want)
