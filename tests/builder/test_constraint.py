"""Constraint links, accumulators, readouts and their validation (Section 2 and 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from netsim.builder.builder import build
from netsim.builder.links.readout import refine_peak
from netsim.cli.main import main
from netsim.errors import NetsimError
from netsim.relations import RELATIONS, Votes, relation
from netsim.simulate.simulator import InputSchedule, Simulator
from netsim.spec.network import network_from_data, parameter_unit_counts


@relation("test_point2d", inputs=("a", "b"))
def _point2d(src, space, params):
    """<(a, b), (p, q), p = a, q = b>: each source votes for its own value."""
    return Votes((src.values[0][:, None], src.values[1][:, None]))


@relation("test_segment", inputs=("a",))
def _segment(src, space, params):
    """Each source votes for five points 0.3 bins apart along axis 0 (repeats bins)."""
    k = np.arange(5) * 0.3 * space.axes[0].step
    return Votes((src.values[0][:, None] + k[None, :],), spread=(True,))


AX = [{"name": "p", "range": [-2.0, 3.0], "bins": 21},
      {"name": "q", "range": [0.0, 1.0], "bins": 11}]


def _net(link: dict, *, axes=AX, fields=("a", "b", "w"), extra=None, retina=(8, 8)):
    pops = {
        "src": {"kind": "retinotopic", "fields": list(fields)},
        "acc": {"kind": "parameter", "axes": axes,
                "unit": {"function": "accumulator", "normalise": False},
                "sites": {"votes": {"function": "sum"}}},
    }
    pops.update(extra or {})
    links = {"votes": {"kind": "constraint", "from": "src", "to": "acc.votes", **link}}
    return network_from_data({"name": "t", "retina": list(retina), "populations": pops,
                              "links": links})


def _votes(spec, values: dict):
    model = build(spec)
    pop = model.populations["src"]
    for f, v in values.items():
        pop.state[pop.index[f]] = v
    return model, model.links["votes"].votes()


@pytest.mark.parametrize("delta", [0.3, 0.5, 1.0, 1.7, 2.5])
def test_delta_is_the_set_of_bins_within_delta(delta):
    rng = np.random.default_rng(int(delta * 10))
    a = rng.uniform(-2.5, 3.5, (8, 8))
    b = rng.uniform(-0.1, 1.1, (8, 8))
    spec = _net({"relation": "test_point2d", "fields": ["a", "b"], "delta": delta})
    _, H = _votes(spec, {"a": a, "b": b})
    # Independent brute force of B_k = {bin : |centre - value| <= delta bins} per axis.
    pc, qc = np.linspace(-2, 3, 21), np.linspace(0, 1, 11)
    dp = np.abs(pc[None, :] - a.reshape(-1, 1)) / 0.25 <= delta
    dq = np.abs(qc[None, :] - b.reshape(-1, 1)) / 0.1 <= delta
    truth = np.einsum("ni,nj->ij", dp.astype(float), dq.astype(float))
    assert np.array_equal(H, truth)


def test_weight_field_and_min_weight():
    a = np.full((8, 8), 0.5)
    b = np.full((8, 8), 0.5)
    w = np.arange(64.0).reshape(8, 8) / 63
    spec = _net({"relation": "test_point2d", "fields": ["a", "b"], "weight": "w",
                 "min_weight": 0.5})
    _, H = _votes(spec, {"a": a, "b": b, "w": w})
    assert H.sum() == pytest.approx(w[w > 0.5].sum())
    assert np.count_nonzero(H) == 1


def test_repeated_bins_count_once_per_source():
    a = np.zeros((8, 8))
    spec = _net({"relation": "test_segment", "fields": ["a"], "delta": 0.5},
                axes=[AX[0]])
    _, H = _votes(spec, {"a": a})
    # 5 points spanning 1.2 bins from bin 8: bins 8 and 9 (+ 10 when 1.2 rounds up: no).
    assert np.array_equal(np.flatnonzero(H), [8, 9])
    assert np.all(H[[8, 9]] == 64)


def test_chunking_does_not_change_votes():
    rng = np.random.default_rng(0)
    vals = {"a": rng.uniform(-2, 3, (8, 8)), "b": rng.uniform(0, 1, (8, 8))}
    base = _net({"relation": "test_point2d", "fields": ["a", "b"], "delta": 1.5})
    small = _net({"relation": "test_point2d", "fields": ["a", "b"], "delta": 1.5,
                  "chunk": 7})
    assert np.array_equal(_votes(base, vals)[1], _votes(small, vals)[1])


def test_n_links_counts_links_the_family_stands_for():
    spec = _net({"relation": "test_point2d", "fields": ["a", "b"], "delta": 1.0})
    model = build(spec)
    # 64 sources x a box of bins each: within delta = 1 bin lie 2 bins per axis, 3 when
    # the value is exactly a centre, so the family stands for 3 x 3 links per source.
    assert model.links["votes"].n_links == 64 * 3 * 3


def test_accumulator_counts_static_sources_once_and_integrates_frames():
    spec = _net({"relation": "test_point2d", "fields": ["a", "b"]})
    model = build(spec)
    frames = np.stack([np.full((8, 8), v) for v in (-1.0, 0.0, 1.0, 2.0)])
    # Field a gets frame t, b stays 0.5; a new frame every 3 steps.
    model.populations["src"].state[1] = 0.5
    sim = Simulator(model, inputs=InputSchedule(frames, "src", ("a",), every=3))
    sim.step(20)
    H = sim["acc"].field("potential")
    p_bins = [int(np.rint((v + 2) / 0.25)) for v in (-1.0, 0.0, 1.0, 2.0)]
    assert H.sum() == 4 * 64  # each frame once, however many steps it stayed
    assert np.all(H[p_bins, 5] == 64)


def test_accumulator_decay_and_replace_and_confidence():
    frames = np.stack([np.full((8, 8), v) for v in (-1.0, 0.0, 1.0)])

    def run(unit):
        spec = network_from_data({"name": "t", "retina": [8, 8], "populations": {
            "src": {"kind": "retinotopic", "fields": ["a", "b"]},
            "acc": {"kind": "parameter", "axes": AX, "unit": unit,
                    "sites": {"votes": {"function": "sum"}}}},
            "links": {"votes": {"kind": "constraint", "from": "src", "to": "acc.votes",
                                "relation": "test_point2d"}}})
        model = build(spec)
        sim = Simulator(model, inputs=InputSchedule(frames, "src", ("a",), every=2))
        sim.step(10)
        return sim["acc"].field("potential"), sim["acc"].field("output")

    bins = [int(np.rint((v + 2) / 0.25)) for v in (-1.0, 0.0, 1.0)]
    H, C = run({"function": "accumulator", "decay": 0.5})
    # Frames voted in order; each later frame halves the earlier evidence.
    assert np.allclose(H[bins, 0], 64 * np.array([0.25, 0.5, 1.0]))
    assert C.sum() == pytest.approx(1.0) and np.allclose(C, H / H.sum())
    H, _ = run({"function": "accumulator", "mode": "replace"})
    assert H.sum() == 64 and H[bins[-1], 0] == 64


def test_readout_refinement_and_top_k():
    x = np.arange(41.0)
    g = np.exp(-0.5 * ((x - 17.3) / 2.0) ** 2)
    assert refine_peak(g, (17,), "quadratic")[0] == pytest.approx(17.3, abs=0.02)
    assert refine_peak(g, (17,), "centroid", radius=6)[0] == pytest.approx(17.3, abs=0.01)
    assert refine_peak(g, (17,), "none")[0] == 17.0
    # Two peaks in a 2-d space: top-k with separation, values in axis units.
    spec = network_from_data({"name": "r", "populations": {
        "h": {"kind": "parameter", "axes": [
            {"name": "p", "range": [0.0, 20.0], "bins": 41},
            {"name": "q", "range": [-1.0, 1.0], "bins": 21}], "fields": ["output"]}},
        "links": {"best": {"kind": "readout", "from": "h", "k": 3, "min_separation": 3,
                           "threshold": 0.2, "refine": "centroid", "radius": 6}}})
    model = build(spec)
    pp, qq = np.meshgrid(np.linspace(0, 20, 41), np.linspace(-1, 1, 21), indexing="ij")
    h = (np.exp(-((pp - 6.2) ** 2 + (qq - 0.31) ** 2 / 0.01) / 2)
         + 0.5 * np.exp(-((pp - 14.0) ** 2 + (qq + 0.5) ** 2 / 0.01) / 2))
    model.populations["h"].state[0] = h
    r = model.readouts["best"].read()
    assert len(r.confidence) == 2  # the third candidate is below the threshold
    assert np.allclose(r.values[0], [6.2, 0.31], atol=0.05)
    assert np.allclose(r.values[1], [14.0, -0.5], atol=0.05)
    assert r.confidence[0] > r.confidence[1]


def test_decomposition_reads_a_readout():
    # Level 1 votes a; level 2 votes b - a* (a relation reading the readout of level 1).
    @relation("test_minus_readout", inputs=("b",), readouts=1)
    def minus(src, space, params):
        best = src.readout(0).best  # None until level 1 has a peak: no votes
        a_star = np.nan if best is None else best[0]
        return Votes(((src.values[0] - a_star)[:, None],))

    axis = [{"name": "s", "range": [-5.0, 5.0], "bins": 101}]
    spec = network_from_data({"name": "d", "retina": [4, 4], "populations": {
        "src": {"kind": "retinotopic", "fields": ["a", "b"]},
        "l1": {"kind": "value", "axis": axis[0], "unit": {"function": "accumulator"},
               "sites": {"votes": {"function": "sum"}}},
        "l2": {"kind": "value", "axis": {"name": "d", "range": [-5.0, 5.0], "bins": 101},
               "unit": {"function": "accumulator", "mode": "replace"},
               "sites": {"votes": {"function": "sum"}}}},
        "links": {
            "v1": {"kind": "constraint", "from": "src", "fields": ["a"], "to": "l1.votes",
                   "relation": "test_segment", "delta": 0.5},
            "a_star": {"kind": "readout", "from": "l1", "refine": "none"},
            "v2": {"kind": "constraint", "from": "src", "fields": ["b"], "to": "l2.votes",
                   "relation": "test_minus_readout", "readouts": ["a_star"]}}})
    model = build(spec)
    src = model.populations["src"]
    src.state[0] = 1.0
    src.state[1] = 3.0
    sim = Simulator(model)
    sim.step(2)
    d = model.populations["l2"].axis_centres()[0]
    assert d[np.argmax(sim["l2"].output)] == pytest.approx(2.0)
    assert ("l1", "l2") in {(u, v) for u, v, _ in model.graph().edges}
    del RELATIONS["test_minus_readout"]


def test_inspect_lists_the_sources_of_a_parameter_unit():
    spec = _net({"relation": "test_point2d", "fields": ["a", "b"]})
    model = build(spec)
    a = np.zeros((8, 8))
    a[2, 3] = 1.0
    model.populations["src"].state[0] = a
    sim = Simulator(model)
    sim.step(1)
    report = sim.inspect("acc", (12, 0))  # p = 1.0, q = 0
    assert [ln.source_index for ln in report.links] == [(2, 3)]


def test_paper_100_to_the_8_decomposition_count(tmp_path, capsys):
    axes = lambda *names: [{"name": n, "range": [0, 1], "bins": 100} for n in names]  # noqa: E731
    data = {"name": "eight", "populations": {
        f"s{i}": {"kind": "parameter", "axes": axes(f"b{2 * i}", f"b{2 * i + 1}")}
        for i in range(4)}}
    spec = network_from_data(data)
    assert parameter_unit_counts(spec) == (4 * 100 ** 2, 100 ** 8)
    path = tmp_path / "eight.yaml"
    import yaml

    path.write_text(yaml.safe_dump(data))
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out
    assert "40,000 as declared" in out and f"{100 ** 8:,} in one undecomposed space" in out
    assert math.prod([100] * 8) == 10 ** 16


BAD = [
    ({"relation": "flow_lin", "fields": ["a", "b"]}, "relation", "did you mean 'flow_line'"),
    ({"relation": "test_point2d", "fields": ["a", "b"], "delta": 0}, "delta",
     "expected a number > 0"),
    ({"relation": "test_point2d", "fields": ["a", "b"], "delta": -1.0}, "delta",
     "expected a number > 0"),
    ({"relation": "test_point2d", "fields": ["a", "b"], "readouts": ["nope"]}, "readouts.0",
     "no link family named 'nope'"),
    ({"relation": "test_point2d", "fields": ["a"]}, "fields", "reads 2 fields"),
    ({"relation": "test_point2d", "fields": ["a", "b"], "weight": "wt"}, "weight",
     "has no field 'wt'"),
    ({"relation": "flow_line", "fields": ["a", "b"], "params": {"origni": [0, 0]}},
     "params.origni", "did you mean 'origin'"),
]


@pytest.mark.parametrize("link,key,message", BAD)
def test_bad_constraint_links_are_one_line_errors(link, key, message):
    with pytest.raises(NetsimError) as exc:
        _net(link)
    err = exc.value
    assert err.key == f"links.votes.{key}"
    assert message in err.message
    assert "\n" not in err.one_line()


def test_readout_of_missing_population_and_readout_with_target():
    base = {"name": "r", "populations": {
        "h": {"kind": "parameter", "axes": [AX[0]], "fields": ["output"]}}}
    with pytest.raises(NetsimError, match="no population named 'hh'") as exc:
        network_from_data({**base, "links": {"best": {"kind": "readout", "from": "hh"}}})
    assert exc.value.key == "links.best.from"
    with pytest.raises(NetsimError, match="has no target") as exc:
        network_from_data({**base, "links": {"best": {"kind": "readout", "from": "h",
                                                      "to": "h.x"}}})
    with pytest.raises(NetsimError, match="no population named 'gg'"):
        network_from_data({**base, "links": {"best": {"kind": "readout", "from": "h",
                                                      "values_from": "gg"}}})


def test_validate_cli_prints_one_line_for_bad_delta(tmp_path, capsys):
    text = open("networks/foe.yaml").read().replace("delta: 0.5\n    params: {origin: [0, 0], "
                                                   "min_speed", "delta: 0\n    params: {origin:"
                                                   " [0, 0], min_speed", 1)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "links.line_votes.delta" in err and ":" in err


def test_every_new_relation_unit_and_link_kind_cites_the_paper_and_an_example_network():
    import re
    from pathlib import Path

    from netsim.registry import LINK_KINDS, UNIT_FUNCTIONS, _ensure_builtins

    _ensure_builtins()

    docs = {f"relation {n}": RELATIONS[n].doc for n in
            ("line_through_point", "flow_line", "foe_from_lines", "foe_from_flow",
             "time_to_adjacency")}
    docs["unit accumulator"] = UNIT_FUNCTIONS["accumulator"].doc
    docs["link constraint"] = LINK_KINDS["constraint"].doc
    docs["link readout"] = LINK_KINDS["readout"].doc
    for what, doc in docs.items():
        assert re.search(r"Section [234]", doc), what
        nets = re.findall(r"networks/(\w+)\.yaml", doc)
        assert nets, what
        name = what.split()[1]
        text = Path("networks", nets[0] + ".yaml").read_text()
        assert re.search(rf"(relation|function|kind): {name}\b", text), (what, nets[0])
