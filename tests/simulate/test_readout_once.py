"""A readout computes its peaks once per step, however many links and units read it.

Within a step no unit writes a population's ``state`` (they write ``next``), so every read
of a readout in that step must give the same answer; the engine computes it once
(:func:`netsim.builder.links.readout.one_step`).  These tests hold that memo to the
engine without it: the same bits everywhere, fewer peak searches, and a read after the
swap that sees the new state.
"""

from __future__ import annotations

import contextlib

import numpy as np
from conftest import ROOT

import netsim
import netsim.simulate.simulator as simulator_module
from netsim.builder.links import readout as readout_module
from netsim.builder.links.readout import ReadoutLinks


def _run(monkeypatch, memo: bool, steps: int = 21):
    calls = {"_read": 0, "_peaks": 0}
    stepping = [False]  # count the engine's reads, not this test's own below

    def counting(name):
        fn = getattr(ReadoutLinks, name)

        def wrapped(self, *a, **k):
            calls[name] += stepping[0]
            return fn(self, *a, **k)
        return wrapped

    with monkeypatch.context() as m:
        for name in calls:
            m.setattr(ReadoutLinks, name, counting(name))
        if not memo:
            m.setattr(simulator_module, "one_step", contextlib.nullcontext)
        sim = netsim.load(ROOT / "configs" / "experiment1.yaml", ["stimulus.n_frames=3"])
        readouts = list(sim.model.readouts.values())
        assert len(readouts) >= 5
        answers = []
        for _ in range(steps):
            stepping[0] = True
            sim.step()
            stepping[0] = False
            answers.append([(ro.read().values.copy(), ro.read().bins.copy())
                            for ro in readouts])
        states = {n: p.state.copy() for n, p in sim.model.populations.items()}
    return states, answers, calls


def test_the_memo_changes_no_bit_and_saves_comparisons(monkeypatch):
    states, answers, n_memo = _run(monkeypatch, memo=True)
    ref_states, ref_answers, n_ref = _run(monkeypatch, memo=False)
    assert states.keys() == ref_states.keys()
    for name in states:
        assert states[name].tobytes() == ref_states[name].tobytes(), name
    for step, (a, b) in enumerate(zip(answers, ref_answers)):
        for (va, ba), (vb, bb) in zip(a, b):
            assert va.tobytes() == vb.tobytes() and np.array_equal(ba, bb), step
    # Without the memo every read compares the source's state with the last search's copy
    # (the peaks are searched again only when they differ); with it, the first read of a
    # step does, and the later reads of that step take its answer.
    assert n_memo["_peaks"] == n_ref["_peaks"]
    assert n_memo["_read"] < 0.6 * n_ref["_read"], (n_memo, n_ref)


def test_within_a_step_one_search_after_the_swap_a_new_one(monkeypatch):
    sim = netsim.load(ROOT / "configs" / "experiment1.yaml", ["stimulus.n_frames=3"])
    ro = next(ro for ro in sim.model.readouts.values() if ro.offset_by is None)
    sim.step(3)
    calls = []
    peaks = ReadoutLinks._peaks
    monkeypatch.setattr(ReadoutLinks, "_peaks",
                        lambda self, *a, **k: calls.append(1) or peaks(self, *a, **k))
    x = ro.source.state[ro.field]
    with readout_module.one_step():
        x += 1.0  # (a unit never does this; it shows the memo answers without looking)
        first = ro.read()
        x[(0,) * x.ndim] += 1e6
        second = ro.read()
    assert second is first and len(calls) == 1
    after = ro.read()  # outside a step: the state is compared, so the new peak is found
    assert len(calls) == 2
    assert tuple(after.bins[0]) == (0,) * x.ndim
