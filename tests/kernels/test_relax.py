"""The fused Horn-Schunck relaxation kernel gives the numpy path's numbers bit for bit.

``netsim.kernels.relax`` generates one loop from the stencil's plan (the order FlatSum
adds, scales and renormalises) and the update (2.16)-(2.17), in the network's dtype and
without fused multiply-adds.  Here random shapes (1 x 1 up), both dtypes, the serial and
the parallel kernel, and stencil weights that reorder the plan are compared byte for byte
with ``kernels: numpy``; a mask that cuts links sends the step back to the numpy path.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_kernels import assert_bits_equal, needs_numba

import netsim.builder.units.horn_schunck as hs
from netsim.builder.builder import build
from netsim.kernels import relax
from netsim.simulate.simulator import Simulator
from netsim.spec.network import network_from_data

pytestmark = needs_numba

EDGES = [[-1, 0], [1, 0], [0, -1], [0, 1]]
DIAGONALS = [[-1, -1], [-1, 1], [1, -1], [1, 1]]


def network(shape, dtype, w_edge=1 / 6, w_diag=1 / 12, lam=0.5):
    return network_from_data({"name": "hs", "dtype": dtype, "retina": list(shape),
                              "populations": {
        "grad": {"kind": "retinotopic", "fields": ["fx", "fy", "ft"]},
        "flow": {"kind": "retinotopic", "fields": ["u", "v"],
                 "unit": {"function": "horn_schunck", "lambda": lam},
                 "sites": {"avg": {"function": "mean"}, "grad": {"function": "sum"}}}},
        "links": {
            "g": {"kind": "one_to_one", "from": "grad", "fields": ["fx", "fy", "ft"],
                  "to": "flow.grad"},
            "avg": {"kind": "stencil", "from": "flow", "fields": ["u", "v"], "to": "flow.avg",
                    "offsets": EDGES + DIAGONALS, "weights": [w_edge] * 4 + [w_diag] * 4}}})


def run(kernels, shape, dtype, seed, steps=4, enabled=None, **kw):
    model = build(network(shape, dtype, **kw), kernels=kernels)
    rng = np.random.default_rng(seed)
    model.populations["grad"].state[...] = 20 * rng.standard_normal((3, *shape))
    model.populations["flow"].state[...] = rng.standard_normal((2, *shape))
    if enabled is not None:
        model.links["avg"].set_enabled(enabled(model.links["avg"].enabled))
    sim = Simulator(model)
    sim.step(steps)
    return model


def fused_entries(model):
    return [v for k, v in model.populations["flow"].cache.items()
            if isinstance(k, tuple) and k[0] == "fused"]


SHAPES = dict(h=st.integers(1, 23), w=st.integers(1, 23),
              dtype=st.sampled_from(["float32", "float64"]), parallel=st.booleans(),
              seed=st.integers(0, 2**32 - 1))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**SHAPES)
def test_fused_kernel_equals_numpy_bit_for_bit(h, w, dtype, parallel, seed):
    """Horn and Schunck's 1/6, 1/12 weights on random shapes, both dtypes, both kernels."""
    _compare(h, w, dtype, (1 / 6, 1 / 12), parallel, seed)


@pytest.mark.slow
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(weights=st.sampled_from([(1 / 12, 1 / 6), (0.25, 0.25), (1.0, 0.0), (0.0, 0.3)]),
       **SHAPES)
def test_fused_kernel_other_weights_equal_numpy(h, w, dtype, weights, parallel, seed):
    """Weights that reorder the plan (diagonals heavier, equal, one group zero): each is
    a kernel of its own (compiled on first use, hence slow)."""
    _compare(h, w, dtype, weights, parallel, seed)


def _compare(h, w, dtype, weights, parallel, seed):
    with pytest.MonkeyPatch.context() as m:
        m.setattr(relax, "PARALLEL_MIN", 0 if parallel else 10**9)
        m.setenv("NETSIM_THREADS", "2")
        fast = run("numba", (h, w), dtype, seed, w_edge=weights[0], w_diag=weights[1])
    ref = run("numpy", (h, w), dtype, seed, w_edge=weights[0], w_diag=weights[1])
    assert [e is not None for e in fused_entries(fast)] == [True]
    assert fused_entries(ref) == []
    assert_bits_equal(fast.populations["flow"].state, ref.populations["flow"].state, "flow")


def test_fused_kernel_on_the_shipped_network_both_dtypes():
    import netsim

    for dtype in ("float32", "float64"):
        out = {}
        for kernels in ("numpy", "numba"):
            sim = netsim.load("configs/hs_camera_translate.yaml",
                              ["stimulus.size=96", f"dtype={dtype}", f"run.kernels={kernels}"])
            sim.step(25)
            out[kernels] = np.array(sim.model.populations["flow"].state)
        assert_bits_equal(out["numba"], out["numpy"], dtype)
        assert np.abs(out["numpy"]).max() > 0.1  # the flow moved


def test_masked_stencil_falls_back_to_numpy(monkeypatch):
    """Cleared enabled bits: the family renormalises per offset, which the fused kernel
    does not do, so the step runs on the numpy path and equals it."""
    def cut(enabled):
        e = enabled.copy()
        e[:, 3:5, :] = False  # two rows lose every link
        return e

    calls = []
    real = relax.kernel
    monkeypatch.setattr(relax, "kernel", lambda *a: calls.append(a) or real(*a))
    fast = run("numba", (9, 11), "float64", 3, enabled=cut)
    ref = run("numpy", (9, 11), "float64", 3, enabled=cut)
    assert calls == []
    assert fast.links["avg"].masked
    assert_bits_equal(fast.populations["flow"].state, ref.populations["flow"].state, "flow")


def test_offsets_beyond_one_unit_are_not_fused():
    assert not relax.fusable(((None, ((2, (0,)),)),), 2)
    assert not relax.fusable(((None, ((0, (-2, 2)),)),), 2)
    assert not relax.fusable(((None, ((1, (0,)),)),), 3)
    assert hs._fused.__doc__
