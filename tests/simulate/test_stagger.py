"""A large population's two buffers start half a page apart (mod 4 KiB), so a unit that
reads one and writes the other at the same index never has its stores and loads agree in
their low 12 address bits (x86's 4K aliasing; 3.5x on the fused Horn-Schunck step at
256 x 256 float32); the numbers are those of unstaggered buffers, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import netsim
from netsim.simulate import simulator as simmod


def _offset(pop) -> int:
    return (pop.next.ctypes.data - pop.state.ctypes.data) % 4096


@pytest.mark.parametrize("dtype", ["float32", "float64"])
def test_big_buffers_are_half_a_page_apart_every_step(dtype):
    sim = netsim.load(ROOT / "configs" / "hs_camera_translate.yaml", [f"dtype={dtype}",
                                                                      "probes=[]"])
    flow = sim.model.populations["flow"]
    assert flow.state.nbytes >= simmod.STAGGER_MIN
    for _ in range(3):
        assert _offset(flow) == 2048
        assert (flow.next.ctypes.data - flow.state.ctypes.data) % flow.state.itemsize == 0
        sim.step()


def test_staggered_buffers_change_no_bit(monkeypatch):
    over = ["dtype=float32", "probes=[]", "stimulus.size=128"]
    a = netsim.load(ROOT / "configs" / "hs_camera_translate.yaml", over)
    monkeypatch.setattr(simmod, "STAGGER_MIN", 1 << 62)  # no population staggered
    b = netsim.load(ROOT / "configs" / "hs_camera_translate.yaml", over)
    assert _offset(a.model.populations["flow"]) == 2048
    assert b.model.populations["flow"].next.base is None
    a.step(20)
    b.step(20)
    for name in a.model.populations:
        assert a[name]._pop.state.tobytes() == b[name]._pop.state.tobytes(), name
    assert np.array_equal(a["flow"].field("u"), b["flow"].field("u"))
    assert float(np.abs(a["flow"].field("u")).max()) > 0


def test_small_populations_keep_their_own_buffers():
    sim = netsim.load(ROOT / "configs" / "hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    for pop in sim.model.populations.values():
        if pop.next.nbytes < simmod.STAGGER_MIN:
            assert pop.next.base is None
