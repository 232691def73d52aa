"""Link kinds (stencil, weights) and site functions (sum, mean, max, min, product), each
against an independent computation (scipy.ndimage, a sparse matrix product, shifts by hand).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.ndimage as ndi
import scipy.sparse as sp
import yaml
from conftest import dump, make_sim, out, set_field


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
