"""The synchronous engine: contract, link kinds, site functions, unit functions, masks,
probes, checkpoints and the skip optimisation, each against an independent computation.

Tiny networks are written here as YAML; ``test_copy`` (output = site ``input``) and
``test_noise`` (a seeded random unit) are registered in ``conftest.py``.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
import scipy.ndimage as ndi
import scipy.sparse as sp
import yaml
from conftest import ROOT, write

import netsim
from netsim.builder.builder import build
from netsim.registry import UNIT_FUNCTIONS
from netsim.simulate import Simulator
from netsim.spec.config import load_network


def make_sim(tmp_path, text: str, *, probes=(), seed: int = 0, name="net.yaml") -> Simulator:
    """Write a network file, load, build and return a simulator at step 0."""
    path = write(tmp_path / name, text)
    return Simulator(build(load_network(path)), seed=seed, probes=probes)


def set_field(sim, pop: str, field: str, value) -> None:
    p = sim.model.populations[pop]
    p.state[p.index[field]] = value


def out(sim, pop: str, field: str = "output") -> np.ndarray:
    return np.array(sim[pop].field(field))


def dump(data: dict) -> str:
    return yaml.safe_dump(data, sort_keys=False)


# ---------------------------------------------------------------- synchronous contract

SWAP = """
name: swap
retina: [3, 4]
populations:
  a: {kind: retinotopic, fields: [output], unit: {function: test_copy}, sites: {input: {}}}
  b: {kind: retinotopic, fields: [output], unit: {function: test_copy}, sites: {input: {}}}
links:
  ab: {kind: one_to_one, from: a, to: b.input}
  ba: {kind: one_to_one, from: b, to: a.input}
"""


def test_two_copying_populations_swap_every_step(tmp_path, rng):
    """a <- b and b <- a in one step: an in-place or ordered update would leave both
    equal to one of them."""
    sim = make_sim(tmp_path, SWAP)
    A, B = rng.random((3, 4)), rng.random((3, 4))
    set_field(sim, "a", "output", A)
    set_field(sim, "b", "output", B)
    for k in range(1, 6):
        sim.step()
        want_a, want_b = (B, A) if k % 2 else (A, B)
        assert np.array_equal(out(sim, "a"), want_a)
        assert np.array_equal(out(sim, "b"), want_b)


def test_chain_takes_one_step_per_stage(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: chain
        retina: [2, 3]
        populations:
          x: {kind: retinotopic, fields: [output]}
          a: {kind: retinotopic, fields: [output], unit: {function: test_copy}, sites: {input: {}}}
          b: {kind: retinotopic, fields: [output], unit: {function: test_copy}, sites: {input: {}}}
          c: {kind: retinotopic, fields: [output], unit: {function: test_copy}, sites: {input: {}}}
        links:
          xa: {kind: one_to_one, from: x, to: a.input}
          ab: {kind: one_to_one, from: a, to: b.input}
          bc: {kind: one_to_one, from: b, to: c.input}
        """)
    assert sim.model.pipeline_depth() == {"x": 0, "a": 1, "b": 2, "c": 3}
    X = rng.random((2, 3)) + 1.0
    set_field(sim, "x", "output", X)
    for k in range(1, 5):
        sim.step()
        for depth, pop in enumerate("abc", start=1):
            assert np.array_equal(out(sim, pop), X if k >= depth else np.zeros((2, 3)))


@pytest.mark.parametrize(("offset", "axis", "shift"), [
    ([0, -1], 1, 1),   # every unit takes its left neighbour: the pattern moves right
    ([0, 1], 1, -1),   # right neighbour: moves left
    ([-1, 0], 0, 1),   # the one above: moves down
])
def test_stencil_shift_moves_exactly_k_units(tmp_path, rng, offset, axis, shift):
    sim = make_sim(tmp_path, dump({
        "name": "shift", "retina": [6, 10],
        "populations": {"s": {"kind": "retinotopic", "fields": ["output"],
                              "unit": {"function": "test_copy"}, "sites": {"input": {}}}},
        "links": {"left": {"kind": "stencil", "from": "s", "to": "s.input",
                           "offsets": [offset]}}}))
    P = rng.random((6, 10)) + 1.0
    set_field(sim, "s", "output", P)
    n = P.shape[axis]
    for k in range(1, 5):
        sim.step()
        want = np.zeros_like(P)
        src = [slice(None)] * 2
        dst = [slice(None)] * 2
        if shift > 0:
            dst[axis], src[axis] = slice(k, n), slice(0, n - k)
        else:
            dst[axis], src[axis] = slice(0, n - k), slice(k, n)
        want[tuple(dst)] = P[tuple(src)]  # units with no source (the edge) receive 0
        assert np.array_equal(out(sim, "s"), want), k


# ---------------------------------------------------------------- site functions (stencil)

OFFSETS_3x3 = [[dr, dc] for dr in (-1, 0, 1) for dc in (-1, 0, 1)]


def _site_network(function: str, offsets, weights) -> dict:
    return {
        "name": "sites", "retina": [7, 9],
        "populations": {
            "x": {"kind": "retinotopic", "fields": ["output"]},
            "y": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "test_copy"},
                  "sites": {"input": {"function": function}}},
        },
        "links": {"nb": {"kind": "stencil", "from": "x", "to": "y.input", "offsets": offsets,
                         "weights": weights}},
    }


def _kernel(offsets, weights) -> np.ndarray:
    """Correlation kernel with K[c + offset] = w (target i reads source i + offset)."""
    r = max(abs(v) for o in offsets for v in o)
    K = np.zeros((2 * r + 1, 2 * r + 1))
    for (dr, dc), w in zip(offsets, weights):
        K[r + dr, r + dc] += w
    return K


def _site_value(tmp_path, function, offsets, weights, x):
    sim = make_sim(tmp_path, dump(_site_network(function, offsets, weights)))
    set_field(sim, "x", "output", x)
    sim.step()
    return out(sim, "y")


@pytest.mark.parametrize("function", ["sum", "mean", "max", "min", "product"])
def test_stencil_site_functions_match_scipy(tmp_path, rng, function):
    x = rng.uniform(0.5, 2.0, (7, 9))
    weights = rng.uniform(0.5, 1.5, 9).tolist() if function in ("sum", "mean") else [1.0] * 9
    got = _site_value(tmp_path, function, OFFSETS_3x3, weights, x)
    K = _kernel(OFFSETS_3x3, weights)
    if function == "sum":
        want = ndi.correlate(x, K, mode="constant", cval=0.0)
    elif function == "mean":
        want = (ndi.correlate(x, K, mode="constant", cval=0.0)
                / ndi.correlate(np.ones_like(x), K, mode="constant", cval=0.0))
    elif function == "max":
        want = ndi.maximum_filter(x, size=3, mode="constant", cval=-np.inf)
    elif function == "min":
        want = ndi.minimum_filter(x, size=3, mode="constant", cval=np.inf)
    else:
        want = ndi.generic_filter(x, np.prod, size=3, mode="constant", cval=1.0)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=0)


def test_stencil_offsets_point_from_target_to_source(tmp_path, rng):
    """Asymmetric offsets with signed weights: target i receives w * source[i + offset]."""
    offsets, weights = [[0, 2], [-1, 1], [2, 0], [1, -2]], [0.5, -2.0, 3.0, 1.25]
    x = rng.standard_normal((7, 9))
    got = _site_value(tmp_path, "sum", offsets, weights, x)
    want = ndi.correlate(x, _kernel(offsets, weights), mode="constant", cval=0.0)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)


def _shifted(x, offset, fill):
    """s[i] = x[i + offset], ``fill`` where i + offset is outside."""
    r = max(abs(v) for v in offset)
    xp = np.pad(x, r, constant_values=fill)
    return xp[r + offset[0]:r + offset[0] + x.shape[0], r + offset[1]:r + offset[1] + x.shape[1]]


def test_weighted_max_is_max_of_weighted_links(tmp_path, rng):
    offsets, weights = [[0, 1], [1, 0], [-1, -1]], [2.0, 0.5, 1.5]
    x = rng.uniform(0.1, 1.0, (7, 9))
    got = _site_value(tmp_path, "max", offsets, weights, x)
    want = np.max([w * _shifted(x, o, -np.inf) for o, w in zip(offsets, weights)], axis=0)
    assert np.array_equal(got, want)


def test_max_with_negative_weights_at_the_edge(tmp_path, rng):
    """Missing links take no part: a weight times a padding value must not leak in
    (-inf * -1 = +inf at the edge was a bug)."""
    x = rng.uniform(0.1, 1.0, (7, 9))
    got = _site_value(tmp_path, "max", [[0, -1], [0, 1]], [-1.0, -1.0], x)
    left, right = -_shifted(x, [0, -1], np.nan), -_shifted(x, [0, 1], np.nan)
    want = np.where(np.isnan(left), right, np.where(np.isnan(right), left,
                                                     np.maximum(left, right)))
    assert np.array_equal(got, want)


def test_two_families_share_a_mean_site(tmp_path, rng):
    """A mean site over two families divides the total weighted sum by the total weight of
    the links that exist."""
    sim = make_sim(tmp_path, """
        name: two
        retina: [5, 6]
        populations:
          x: {kind: retinotopic, fields: [output]}
          y:
            kind: retinotopic
            fields: [output]
            unit: {function: test_copy}
            sites: {input: {function: mean}}
        links:
          right: {kind: stencil, from: x, to: y.input, offsets: [[0, 1]], weight: 1.0}
          left: {kind: stencil, from: x, to: y.input, offsets: [[0, -1]], weight: 3.0}
          self: {kind: one_to_one, from: x, to: y.input, weight: 0.5}
        """)
    x = rng.random((5, 6))
    set_field(sim, "x", "output", x)
    sim.step()
    r, l_ = _shifted(x, [0, 1], np.nan), _shifted(x, [0, -1], np.nan)
    num = np.nan_to_num(r) * 1.0 + np.nan_to_num(l_) * 3.0 + 0.5 * x
    den = (~np.isnan(r)) * 1.0 + (~np.isnan(l_)) * 3.0 + 0.5
    np.testing.assert_allclose(out(sim, "y"), num / den, rtol=1e-14)


def test_sum_site_adds_families(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: two
        retina: [5, 6]
        populations:
          x: {kind: retinotopic, fields: [output]}
          y: {kind: retinotopic, fields: [output], unit: {function: test_copy}, sites: {input: {}}}
        links:
          up: {kind: stencil, from: x, to: y.input, offsets: [[-1, 0]], weights: [2.0]}
          self: {kind: one_to_one, from: x, to: y.input, weight: -0.5}
        """)
    x = rng.random((5, 6))
    set_field(sim, "x", "output", x)
    sim.step()
    want = 2.0 * np.nan_to_num(_shifted(x, [-1, 0], np.nan)) - 0.5 * x
    np.testing.assert_allclose(out(sim, "y"), want, rtol=1e-14)


# ---------------------------------------------------------------- weights links

WEIGHTS_NET = """
name: w
populations:
  x:
    kind: value
    axis: {name: s, range: [0, 1], bins: 5}
  t_sum:
    kind: parameter
    axes: [{name: a, range: [0, 1], bins: 2}, {name: b, range: [0, 1], bins: 3}]
    fields: [output]
    unit: {function: test_copy}
    sites: {input: {function: sum}}
  t_mean:
    kind: parameter
    axes: [{name: a, range: [0, 1], bins: 2}, {name: b, range: [0, 1], bins: 3}]
    fields: [output]
    unit: {function: test_copy}
    sites: {input: {function: mean}}
  t_max:
    kind: parameter
    axes: [{name: a, range: [0, 1], bins: 2}, {name: b, range: [0, 1], bins: 3}]
    fields: [output]
    unit: {function: test_copy}
    sites: {input: {function: max}}
links:
  ws: {kind: weights, from: x, to: t_sum.input, SOURCE, weight: 2.0}
  wm: {kind: weights, from: x, to: t_mean.input, SOURCE}
  wx: {kind: weights, from: x, to: t_max.input, SOURCE}
"""


@pytest.mark.parametrize("source", ["inline", "sparse_npz", "dense_npy"])
def test_weights_links_are_a_matrix_product(tmp_path, rng, source):
    W = rng.uniform(0.5, 2.0, (6, 5)) * (rng.random((6, 5)) < 0.6)
    W[:, 0] = 1.0  # every target has at least one link
    if source == "inline":
        text = "matrix: " + yaml.safe_dump(W.tolist(), default_flow_style=True).strip()
    elif source == "sparse_npz":
        sp.save_npz(tmp_path / "w.npz", sp.csr_matrix(W))
        text = "file: w.npz"
    else:
        np.save(tmp_path / "w.npy", W)
        text = "file: w.npy"
    sim = make_sim(tmp_path, WEIGHTS_NET.replace("SOURCE", text))
    x = rng.uniform(-1.0, 1.0, 5)
    set_field(sim, "x", "output", x)
    sim.step()
    np.testing.assert_allclose(out(sim, "t_sum").ravel(), 2.0 * W @ x, rtol=1e-13)
    np.testing.assert_allclose(out(sim, "t_mean").ravel(), (W @ x) / W.sum(axis=1), rtol=1e-13)
    want_max = np.array([max(W[i, j] * x[j] for j in range(5) if W[i, j] != 0)
                         for i in range(6)])
    assert np.array_equal(out(sim, "t_max").ravel(), want_max)
    assert sim.model.n_links >= 3 * np.count_nonzero(W)
    # inspect lists the row of W: sources and weights.
    links = sim.inspect("t_mean", (1, 2)).links
    assert sorted((lk.source_index[0], lk.weight) for lk in links) == sorted(
        (j, W[5, j]) for j in range(5) if W[5, j] != 0)


# ---------------------------------------------------------------- masks

AVG8 = ([[-1, 0], [1, 0], [0, -1], [0, 1], [-1, -1], [-1, 1], [1, -1], [1, 1]],
        [1 / 6] * 4 + [1 / 12] * 4)


def _mask_net(rule: str) -> str:
    offsets, weights = AVG8
    return dump({
        "name": "masked", "retina": [6, 7],
        "populations": {
            "x": {"kind": "retinotopic", "fields": ["output"]},
            "marks": {"kind": "retinotopic", "fields": ["output"]},
            "y": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "test_copy"},
                  "sites": {"input": {"function": "mean"}}},
        },
        "links": {
            "avg": {"kind": "stencil", "from": "x", "to": "y.input", "offsets": offsets,
                    "weights": weights},
            "cut": {"kind": "mask", "from": "marks", "to": "avg", "rule": rule},
        }})


def _masked_mean_by_hand(x, marked, rule):
    offsets, weights = AVG8
    H, W = x.shape
    want = np.zeros_like(x)
    for i, j in itertools.product(range(H), range(W)):
        num = den = 0.0
        for (dr, dc), w in zip(offsets, weights):
            a, b = i + dr, j + dc
            if not (0 <= a < H and 0 <= b < W):
                continue
            t, s = marked[i, j], marked[a, b]
            ok = {"same": t == s, "both": t and s, "target": t, "source": s}[rule]
            if ok:
                num += w * x[a, b]
                den += w
        want[i, j] = num / den if den else 0.0
    return want


@pytest.mark.parametrize("rule", ["same", "both", "target", "source"])
def test_mask_cuts_links_and_mean_renormalises(tmp_path, rng, rule):
    sim = make_sim(tmp_path, _mask_net(rule))
    x = rng.random((6, 7))
    marked = np.zeros((6, 7), bool)
    marked[:, :3] = True
    marked[4:, 5] = True
    set_field(sim, "x", "output", x)
    set_field(sim, "marks", "output", marked.astype(float))
    sim.step()
    # Step 1 still used every link: masks act from the previous state, synchronously.
    np.testing.assert_allclose(out(sim, "y"), _masked_mean_by_hand(x, np.ones_like(marked),
                                                                    "same"), rtol=1e-14)
    sim.step()
    np.testing.assert_allclose(out(sim, "y"), _masked_mean_by_hand(x, marked, rule),
                               rtol=1e-14, atol=1e-15)
    enabled = {(lk.source_index, lk.enabled) for lk in sim.inspect("y", (0, 2)).links}
    if rule == "same":  # unit (0, 2) is marked: its links to column 3 are cut
        assert ((0, 3), False) in enabled and ((0, 1), True) in enabled


# ---------------------------------------------------------------- unit functions


def test_p_unit_recurrence(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: p
        retina: [4, 5]
        populations:
          x: {kind: retinotopic, fields: [output]}
          p:
            kind: retinotopic
            unit: {function: p_unit, beta: 0.8, decay: 0.1, min: -1.0, max: 2.0}
            sites: {input: {}, bias: {}}
        links:
          xin: {kind: one_to_one, from: x, to: p.input, weight: 0.5}
          xbias: {kind: one_to_one, from: x, to: p.bias, weight: -0.25}
        """)
    x = rng.uniform(-3.0, 6.0, (4, 5))
    set_field(sim, "x", "output", x)
    pot = np.zeros_like(x)
    for _ in range(8):
        sim.step()
        pot = 0.9 * pot + 0.8 * (0.5 * x - 0.25 * x)
        np.testing.assert_allclose(out(sim, "p", "potential"), pot, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(out(sim, "p"), np.clip(pot, -1.0, 2.0), rtol=1e-13,
                                   atol=1e-15)
    assert (out(sim, "p") == 2.0).any() and (out(sim, "p") == -1.0).any()


def test_threshold_unit(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: th
        retina: [6, 6]
        populations:
          x: {kind: retinotopic, fields: [output]}
          t:
            kind: retinotopic
            unit: {function: threshold, theta: 0.2, high: 5.0, low: -1.0}
            sites: {input: {}}
          always:
            kind: retinotopic
            unit: {function: threshold, theta: -1.0, high: 3.0}
        links:
          xin: {kind: one_to_one, from: x, to: t.input}
        """)
    x = rng.uniform(-1.0, 1.0, (6, 6))
    x[0, 0] = 0.2  # >= theta is high
    set_field(sim, "x", "output", x)
    sim.step()
    assert np.array_equal(out(sim, "t", "potential"), x)
    assert np.array_equal(out(sim, "t"), np.where(x >= 0.2, 5.0, -1.0))
    assert out(sim, "t")[0, 0] == 5.0
    # A stateless population without sites still computes once: 0 >= -1 is high.
    assert np.array_equal(out(sim, "always"), np.full((6, 6), 3.0))


def _wta_by_hand(x, r):
    """Keep x[i] where no unit within the (2r+1)-box (inside the array) is higher."""
    want = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        box = tuple(slice(max(0, i - r), i + r + 1) for i in idx)
        want[idx] = x[idx] if x[idx] >= x[box].max() else 0.0
    return want


@pytest.mark.parametrize("radius", [1, 2])
def test_winner_take_all_on_input(tmp_path, rng, radius):
    sim = make_sim(tmp_path, f"""
        name: wta
        populations:
          x:
            kind: parameter
            axes: [{{name: a, range: [0, 1], bins: 9}}, {{name: b, range: [0, 1], bins: 8}}]
          w:
            kind: parameter
            axes: [{{name: a, range: [0, 1], bins: 9}}, {{name: b, range: [0, 1], bins: 8}}]
            fields: [output]
            unit: {{function: winner_take_all, radius: {radius}}}
            sites: {{input: {{}}}}
        links:
          xin: {{kind: one_to_one, from: x, to: w.input}}
        """)
    x = rng.integers(0, 6, (9, 8)).astype(float)  # ties are kept
    set_field(sim, "x", "output", x)
    sim.step()
    got = out(sim, "w")
    assert np.array_equal(got, _wta_by_hand(x, radius))
    assert 0 < np.count_nonzero(got) < x.size


def test_winner_take_all_competes_on_its_own_output(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: wta
        populations:
          w:
            kind: value
            axis: {name: a, range: [0, 1], bins: 30}
            fields: [output]
            unit: {function: winner_take_all, radius: 2}
        """)
    v = rng.random(30)
    set_field(sim, "w", "output", v)
    for _ in range(3):
        sim.step()
        v = _wta_by_hand(v, 2)
        assert np.array_equal(out(sim, "w"), v)
    assert np.count_nonzero(v) >= 1


# ---------------------------------------------------------------- probes


def test_probes_record_every_k_steps(tmp_path):
    text = """
        name: p
        retina: [3, 3]
        populations:
          p: {kind: retinotopic, fields: [output], unit: {function: test_noise}}
          q: {kind: retinotopic, unit: {function: p_unit, decay: 0.5}, sites: {input: {}}}
        links:
          pq: {kind: one_to_one, from: p, to: q.input}
        """
    sim = make_sim(tmp_path, text, probes=[("p", None, 3), ("q", ["potential"], 4)], seed=5)
    twin = make_sim(tmp_path, text, seed=5)
    states = [(out(twin, "p"), out(twin, "q", "potential"))]
    for _ in range(10):
        twin.step()
        states.append((out(twin, "p"), out(twin, "q", "potential")))
    sim.step(10)
    rec = sim.probes.arrays()
    assert set(rec) == {"p.output", "p.output.steps", "q.potential", "q.potential.steps"}
    assert rec["p.output.steps"].tolist() == [0, 3, 6, 9]
    assert rec["q.potential.steps"].tolist() == [0, 4, 8]
    assert np.array_equal(rec["p.output"], np.stack([states[k][0] for k in (0, 3, 6, 9)]))
    assert np.array_equal(rec["q.potential"], np.stack([states[k][1] for k in (0, 4, 8)]))
    assert len({a.tobytes() for a in rec["p.output"]}) == 4  # the records differ


# ---------------------------------------------------------------- checkpoints and seeds


def _assert_same_arrays(a: dict, b: dict) -> None:
    assert set(a) == set(b)
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def test_checkpoint_resume_is_bit_identical(kitchen_sink, tmp_path):
    full = netsim.load(kitchen_sink)
    full.step(50)
    half = netsim.load(kitchen_sink)
    half.step(25)
    half.save_checkpoint(tmp_path / "ck.npz")
    resumed = netsim.load(kitchen_sink)
    resumed.restore(tmp_path / "ck.npz")
    resumed.step(25)
    assert resumed.frame == full.frame == 2  # the schedule advanced in both halves
    _assert_same_arrays(full.checkpoint_arrays(), resumed.checkpoint_arrays())
    # The comparison is sensitive: the masks cut links and the state is not trivial.
    assert not full.model.links["avg"].enabled.all()
    assert np.abs(full["flow"].field("u")).max() > 0.1


def test_same_seed_same_bits(kitchen_sink):
    a, b = netsim.load(kitchen_sink), netsim.load(kitchen_sink)
    c = netsim.load(kitchen_sink, ["seed=8"])
    for s in (a, b, c):
        s.step(12)
    _assert_same_arrays(a.checkpoint_arrays(), b.checkpoint_arrays())
    assert not np.array_equal(a["noise"].output, c["noise"].output)
    assert not np.array_equal(a["flow"].field("u"), c["flow"].field("u"))


# ---------------------------------------------------------------- the skip optimisation


def _no_skipping(monkeypatch):
    for name, info in list(UNIT_FUNCTIONS.items()):
        monkeypatch.setitem(UNIT_FUNCTIONS, name, dataclasses.replace(info, stateless=False,
                                                                      pure=False))


def _counting(monkeypatch, name):
    calls = []
    info = UNIT_FUNCTIONS[name]

    def fn(ctx):
        calls.append(ctx.step)
        return info.fn(ctx)

    monkeypatch.setitem(UNIT_FUNCTIONS, name, dataclasses.replace(info, fn=fn))
    return calls


CAMERA = str(ROOT / "configs/hs_camera_translate.yaml")
CAMERA_SET = ["stimulus.size=48", "stimulus.n_frames=4", "input.every=10"]


@pytest.mark.parametrize("which", ["camera", "kitchen_sink", "static_mask"])
def test_skipping_does_not_change_results(which, kitchen_sink, tmp_path, monkeypatch, rng):
    def run():
        if which == "camera":
            sim = netsim.load(CAMERA, CAMERA_SET)
            sim.step(35)
        elif which == "kitchen_sink":
            sim = netsim.load(kitchen_sink)
            sim.step(30)
        else:  # a stateless population whose only change is a mask on its links
            sim = make_sim(tmp_path, _mask_net("same"))
            set_field(sim, "x", "output", np.arange(42.0).reshape(6, 7))
            set_field(sim, "marks", "output", (np.arange(42).reshape(6, 7) % 7 < 3) * 1.0)
            sim.step(3)
        return sim.checkpoint_arrays()

    with monkeypatch.context() as m:
        skipping_calls = _counting(m, "brightness_derivatives")
        skipped = run()
    with monkeypatch.context() as m:
        _no_skipping(m)
        calls = _counting(m, "brightness_derivatives")
        full = run()
        n_full = len(calls)
    for k in skipped:
        if k.startswith("meta"):
            continue  # 'changed' legitimately differs: it lists the populations that ran
        assert np.array_equal(skipped[k], full[k]), k
    if which == "camera":
        # The derivative units ran only when the frames changed: at the start and after
        # each of the two advances (4 frames, a window of 2).
        assert n_full == 35
        assert skipping_calls == [0, 10, 20]
