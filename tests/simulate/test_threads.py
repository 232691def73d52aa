"""The populations of one step evaluated on several threads (``run.threads``) give the
bits of one after another: each reads only the current state and writes only its own next
state (the synchronous contract), so the order and the threads cannot matter.  These
tests hold that to the serial engine on the networks whose steps are spread (votes and
rigid estimates over many records) and on a network with masks, and check that a unit's
error on another thread reaches the caller."""

from __future__ import annotations

import dataclasses
import threading

import numpy as np
import pytest
from conftest import ROOT

import netsim
import netsim.simulate.simulator as simulator_module
from netsim.errors import NetsimError

# 6,000 body points and as many noise vectors: 12,000 records, above THREAD_MIN_SOURCES.
RECORDS = ["stimulus.n_points=6000", "stimulus.noise_ratio=1.0",
           "populations.members.axis.bins=12000",
           "populations.members.axis.range=[0, 11999]"]


def _frames(config: str, overrides: list[str], threads: int, steps: int, every: int):
    sim = netsim.load(ROOT / "configs" / config, [*overrides, f"run.threads={threads}"])
    where: dict[str, set[int]] = {}
    for name, pop in sim.model.populations.items():
        if pop.unit is None:
            continue
        fn = pop.unit.fn

        def traced(ctx, fn=fn, name=name):
            where.setdefault(name, set()).add(threading.get_ident())
            return fn(ctx)
        pop.unit = dataclasses.replace(pop.unit, fn=traced)
    states = []
    for _ in range(steps // every):
        sim.step(every)
        states.append({n: p.state.copy() for n, p in sim.model.populations.items()})
    return sim, states, where


def _same(a: list[dict], b: list[dict]) -> None:
    assert len(a) == len(b)
    for frame, (x, y) in enumerate(zip(a, b)):
        assert x.keys() == y.keys()
        for name in x:
            assert x[name].tobytes() == y[name].tobytes(), (frame, name)


def test_two_threads_give_the_bits_of_one_on_the_rigid_network():
    sim1, serial, where1 = _frames("experiment2.yaml", RECORDS, 1, 63, 7)
    sim2, threaded, where2 = _frames("experiment2.yaml", RECORDS, 2, 63, 7)
    assert sim1.threads == 1 and sim2.threads == 2
    # The (|Omega|, v_Tk) spaces, the spin space, the members and the estimates are heavy.
    assert {"Tx", "Ty", "Tz", "Tx_fine", "spin", "members", "motion"} <= sim2._heavy
    main = threading.main_thread().ident
    assert all(ids == {main} for ids in where1.values())
    assert set().union(*where2.values()) - {main}, "no population ran on another thread"
    _same(serial, threaded)
    assert float(np.ravel(sim2["motion"].field("found"))[0]) == 2.0  # axis and magnitude found


def test_threads_change_no_bit_on_a_masked_network(monkeypatch):
    # Every family counts as heavy: the steps of the several-bodies network (backward
    # masking of the found bodies' votes, masks cutting links) are all spread.
    monkeypatch.setattr(simulator_module, "THREAD_MIN_SOURCES", 0)
    _, serial, _ = _frames("bodies_three.yaml", [], 1, 84, 7)
    sim, threaded, where = _frames("bodies_three.yaml", [], 2, 84, 7)
    assert sim.model.masks, "the network should have masks"
    assert set().union(*where.values()) - {threading.main_thread().ident}
    _same(serial, threaded)


def test_a_unit_failing_on_another_thread_raises_in_the_caller(monkeypatch):
    monkeypatch.setattr(simulator_module, "THREAD_MIN_SOURCES", 0)
    sim = netsim.load(ROOT / "configs" / "experiment2.yaml", ["run.threads=2"])
    names = sorted(sim._heavy)
    assert len(names) >= 2
    pop = sim.model.populations[names[-1]]

    def broken(ctx):
        raise NetsimError("a unit failed", key="unit")
    pop.unit = dataclasses.replace(pop.unit, fn=broken, stateless=False)
    sim._pure.pop(pop.name, None)
    with pytest.raises(NetsimError, match="a unit failed"):
        sim.step(7)


def test_run_threads_is_checked():
    with pytest.raises(NetsimError, match="threads"):
        netsim.load(ROOT / "configs" / "experiment2.yaml", ["run.threads=-1"])


@pytest.mark.parametrize("network", ["combined.yaml", "combined_warped.yaml"])
def test_threads_change_no_bit_on_the_combined_networks(monkeypatch, network):
    # Flow, warping, 3-d flow, the axis space, consistency units and the masks back onto
    # the smoothing links and the votes: every population counts as heavy.
    from netsim.paper.combined import SMALL

    monkeypatch.setattr(simulator_module, "THREAD_MIN_SOURCES", 0)
    cfg = [*SMALL, f"network=../networks/{network}"]
    _, serial, _ = _frames("combined_one_body.yaml", cfg, 1, 40, 4)
    sim, threaded, where = _frames("combined_one_body.yaml", cfg, 2, 40, 4)
    assert sim.model.masks
    assert set().union(*where.values()) - {threading.main_thread().ident}
    _same(serial, threaded)


def test_a_ctrl_c_on_the_stepping_thread_waits_for_the_others(monkeypatch):
    # A KeyboardInterrupt in the stepping thread's unit leaves step() only once the other
    # threads' units are done (none may write a next state during a later step), and no
    # thread takes another population meanwhile.
    import time

    monkeypatch.setattr(simulator_module, "THREAD_MIN_SOURCES", 0)
    sim = netsim.load(ROOT / "configs" / "experiment2.yaml", ["run.threads=2"])
    ended, started = [], []
    main = threading.main_thread()

    def unit(ctx):
        if threading.current_thread() is main:
            time.sleep(0.05)  # the other thread has started its population
            raise KeyboardInterrupt
        started.append(ctx.pop.name)
        time.sleep(0.3)
        ended.append(time.perf_counter())

    for name in sim._heavy:
        pop = sim.model.populations[name]
        pop.unit = dataclasses.replace(pop.unit, fn=unit, stateless=False)
        sim._pure.pop(name, None)
    with pytest.raises(KeyboardInterrupt):
        sim.step()
    back = time.perf_counter()
    assert len(started) == 1 and len(ended) == 1 and ended[0] <= back



@pytest.mark.skipif("fork" not in __import__("multiprocessing").get_all_start_methods(),
                    reason="needs fork")
def test_a_forked_child_steps_on_threads_of_its_own():
    # The parent's pool threads do not exist in a forked child: its steps must not wait
    # on the parent's executor (they would wait forever).
    import multiprocessing as mp

    from netsim.kernels import pool

    assert pool().submit(sum, [1, 2]).result() == 3  # the parent's threads are running
    ctx = mp.get_context("fork")
    queue = ctx.Queue()

    def child():
        sim = netsim.load(ROOT / "configs" / "experiment2.yaml", [*RECORDS, "run.threads=2"])
        sim.step(35)
        queue.put(float(np.ravel(sim["motion"].field("found"))[0]))

    proc = ctx.Process(target=child)
    proc.start()
    try:
        assert queue.get(timeout=120) == 2.0
    finally:
        proc.join(timeout=10)
        if proc.is_alive():
            proc.kill()


@pytest.mark.skipif(len(__import__("os").sched_getaffinity(0)) < 2, reason="needs 2 cores")
def test_a_thread_out_of_populations_takes_parts_of_the_last_kernels(monkeypatch):
    # Three (|Omega|, v_Tk) spaces a step on two threads: the thread that finishes first
    # helps with the third's votes (netsim.kernels.board), and the bits stay the serial's.
    from netsim.kernels import board as board_module

    helped: list[int] = []
    original = board_module.Job.help

    def counted(job):
        before = len(job._done)
        original(job)
        if len(job._done) > before:
            helped.append(threading.get_ident())

    monkeypatch.setattr(board_module.Job, "help", counted)
    _, serial, _ = _frames("experiment2.yaml", RECORDS, 1, 63, 7)
    assert not helped  # one thread: no board
    _, threaded, _ = _frames("experiment2.yaml", RECORDS, 2, 63, 7)
    assert helped, "no thread took part of another population's kernel"
    _same(serial, threaded)
