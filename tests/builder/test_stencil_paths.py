"""Every stencil evaluation path (flat fast path, padded, masked; sum, mean, max, min,
product) against an independent per-unit loop, over random offsets and weights in 1-d,
2-d, 3-d and degenerate shapes, both dtypes."""
import itertools
from types import SimpleNamespace

import numpy as np
import pytest

from netsim.builder.links.stencil import StencilLinks
from netsim.builder.population import Population


def make(shape, offsets, weights, dtype=np.float64, n_f=2, rng=None):
    pop = Population("p", "retinotopic", shape, tuple(f"f{i}" for i in range(n_f)), "f0", dtype)
    pop.state[...] = rng.standard_normal(pop.state.shape)
    spec = SimpleNamespace(name="L", site="s", params={"fields": list(pop.fields),
                           "offsets": [list(o) for o in offsets], "weights": list(weights)})
    return pop, StencilLinks(spec, pop, pop)

def reference(x, offsets, weights, enabled, fn):
    # x: (n_f, *shape); an independent implementation: per unit, per offset, index check.
    shape = x.shape[1:]
    ident = {"sum": 0.0, "mean": 0.0, "max": -np.inf, "min": np.inf, "product": 1.0}[fn]
    out = np.full(x.shape, ident)
    den = np.zeros(shape)
    for idx in itertools.product(*map(range, shape)):
        for k, (o, w) in enumerate(zip(offsets, weights)):
            src = tuple(i + d for i, d in zip(idx, o))
            if not all(0 <= s < n for s, n in zip(src, shape)) or not enabled[(k,) + idx]:
                continue
            v = w * x[(slice(None),) + src]
            if fn in ("sum", "mean"):
                out[(slice(None),) + idx] += v
                den[idx] += w
            elif fn == "max":
                out[(slice(None),) + idx] = np.maximum(out[(slice(None),) + idx], v)
            elif fn == "min":
                out[(slice(None),) + idx] = np.minimum(out[(slice(None),) + idx], v)
            else:
                out[(slice(None),) + idx] *= v
    if fn == "mean":
        out = np.where(den != 0, out / np.where(den != 0, den, 1), 0.0)
    return out, den

SHAPES = [(7, 9), (1, 5), (5, 1), (2, 2), (3, 12), (12, 3), (6,), (3, 4, 5), (8, 8)]


@pytest.mark.parametrize("shape", SHAPES)
def test_stencil_paths_match_reference(shape):
    rng = np.random.default_rng(sum(shape) * 7 + len(shape))
    n_cases = 0
    for trial in range(12):
        nd = len(shape)
        K = int(rng.integers(1, 10))
        offsets = [tuple(int(v) for v in rng.integers(-3, 4, nd)) for _ in range(K)]
        if trial == 0:  # Horn-Schunck in 2-D
            if nd != 2:
                continue
            offsets = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
            weights = [1/6] * 4 + [1/12] * 4
        elif trial == 1:  # duplicates and zero weights
            offsets = offsets + offsets[:2]
            weights = list(rng.choice([0.0, 0.5, 1.0, -2.0], len(offsets)))
        elif trial == 2:  # far offsets
            offsets = [tuple(int(v) for v in rng.integers(-15, 16, nd)) for _ in range(K)]
            weights = list(rng.uniform(0.1, 2, K))
        else:
            weights = list(rng.choice([0.25, 0.5, 1/3, 1.0, 2.0, -1.0], K))
        for dtype in (np.float64, np.float32):
            pop, L = make(shape, offsets, weights, dtype, rng=rng)
            x = pop.state.astype(np.float64)
            tol = 1e-12 if dtype == np.float64 else 1e-4
            for masked in (False, True):
                enabled = np.ones((len(offsets),) + shape, bool)
                if masked:
                    enabled = rng.random(enabled.shape) < 0.7
                    L.set_enabled(enabled)
                for fn in ("sum", "mean", "max", "min", "product"):
                    got = L.evaluate(fn, True)
                    ref, den = reference(x, offsets, weights, enabled, fn)
                    assert got.dtype == dtype, (got.dtype, dtype)
                    fin = np.isfinite(ref)
                    assert np.array_equal(fin, np.isfinite(got)), (shape, offsets, weights, fn)
                    scale = max(1, np.abs(ref[fin]).max(initial=0))
                    err = np.abs(got[fin] - ref[fin]).max(initial=0) / scale
                    assert err < tol, (shape, offsets, weights, fn, masked, err, dtype)
                    assert np.array_equal(got[~fin], ref[~fin])
                    n_cases += 1
                num, d = L.evaluate("mean", False)
                ref, den = reference(x, offsets, weights, enabled, "sum")
                assert np.abs(num - ref).max() / max(1, np.abs(ref).max()) < tol
                assert np.allclose(d, den, atol=tol)
                # the state is untouched
                assert np.array_equal(pop.state.astype(np.float64), x)
    assert n_cases > 0
