"""The synchronous engine: the update contract (every unit reads the previous state), probes,
checkpoints and seeds, and the skip optimisation, each against an independent computation.

Tiny networks are written here as YAML; ``test_copy`` (output = site ``input``) and
``test_noise`` (a seeded random unit) are registered in ``conftest.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import ROOT, make_sim, mask_net, out, set_field

import netsim
from netsim.registry import UNIT_FUNCTIONS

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
            sim = make_sim(tmp_path, mask_net("same"))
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
