"""Pure populations are not re-evaluated while their inputs keep their bits.

The engine keeps the set of populations that *ran* each step exactly as before (an
integrating accumulator counts new votes whenever a source ran), and only skips the
evaluation of a pure population (``pure=True``: next state a function of its site values)
whose direct sources changed no bit and whose readouts kept their values.  Every test
compares against the same run with every run evaluated (``pure`` off).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import ROOT

import netsim
import netsim.builder.units.rigid  # noqa: F401 - registers delay
from netsim.builder.builder import build
from netsim.registry import UNIT_FUNCTIONS, unit_function
from netsim.simulate.simulator import Simulator, _same_bits
from netsim.spec.network import network_from_data


@unit_function("_test_constant", fields=("output",), params={})
def _constant(ctx):
    """Runs every step (not stateless) and writes the same value: 2."""
    ctx.out[ctx.index("output")] = 2.0


def _no_pure(m):
    """The engine as it was: stateless populations still skip steps in which no source
    ran (the integrating accumulators' semantics), but every run is evaluated."""
    for name, info in list(UNIT_FUNCTIONS.items()):
        m.setitem(UNIT_FUNCTIONS, name, dataclasses.replace(info, pure=False))


def _counting(m, names):
    calls = {n: [] for n in names}
    for n in names:
        info = UNIT_FUNCTIONS[n]

        def fn(ctx, _f=info.fn, _n=n):
            calls[_n].append((ctx.pop.name, ctx.step))
            return _f(ctx)

        m.setitem(UNIT_FUNCTIONS, n, dataclasses.replace(info, fn=fn))
    return calls


def _chain():
    """constant (runs every step, same bits) -> delay (pure) -> integrating accumulator."""
    axis = {"name": "b", "range": [0, 2], "bins": 3}
    return network_from_data({"name": "chain", "populations": {
        "c": {"kind": "value", "axis": axis, "unit": {"function": "_test_constant"}},
        "d": {"kind": "value", "axis": axis, "fields": ["output"],
              "unit": {"function": "delay"}, "sites": {"input": {"function": "sum"}}},
        "acc": {"kind": "value", "axis": axis, "unit": {"function": "accumulator"},
                "sites": {"votes": {"function": "sum"}}}},
        "links": {"cd": {"kind": "one_to_one", "from": "c", "to": "d.input"},
                  "da": {"kind": "one_to_one", "from": "d", "to": "acc.votes"}}})


def test_integrating_accumulator_still_counts_every_run(monkeypatch):
    """The delay is evaluated twice (step 0, and step 1 when c first holds 2), then only
    runs to its own bits; the accumulator behind it still adds its 2s every step from step
    2 on, exactly as without skipping: H = 2 (steps - 2) after ``steps`` steps."""
    with monkeypatch.context() as m:
        calls = _counting(m, ["delay", "accumulator"])
        sim = Simulator(build(_chain()))
        sim.step(10)
        skipped = sim.checkpoint_arrays()
    with monkeypatch.context() as m:
        _no_pure(m)
        full_calls = _counting(m, ["delay", "accumulator"])
        ref = Simulator(build(_chain()))
        ref.step(10)
        full = ref.checkpoint_arrays()
    assert sim["acc"].field("potential").tolist() == [16.0, 16.0, 16.0]
    for k in full:
        if k != "meta":
            assert np.array_equal(skipped[k], full[k]), k
    assert [s for _, s in calls["delay"]] == [0, 1]
    assert len(full_calls["delay"]) == 10
    assert len(calls["accumulator"]) == len(full_calls["accumulator"]) == 10


#: The schedule of networks/rigid_motion.yaml before the frame clocks (issue 14): spin,
#: the (|Omega|, v_Tk) spaces and their finer spaces re-voted whenever what they read
#: changed (pure accumulators), the estimates were plain delays.
UNCLOCKED = [*(f"populations.{p}.unit={{function: accumulator, mode: replace}}"
               for p in ("spin", "Tx", "Ty", "Tz", "Tx_fine", "Ty_fine", "Tz_fine")),
             "populations.motion.unit={function: delay}",
             "populations.motion_frames.unit={function: delay}"]


def _rigid(m=None, steps=63, extra=()):
    sim = netsim.load(ROOT / "configs/experiment2.yaml", ["stimulus.n_points=150", *extra])
    per_step = []
    for _ in range(steps):
        sim.step()
        per_step.append(sim.last_evaluated)
    return sim, per_step


@pytest.mark.parametrize("kernels", ["numpy", "auto"])
def test_rigid_network_same_bits_fewer_evaluations(monkeypatch, kernels):
    """Experiment 2 (300 records, 9 frames) on the unclocked schedule: the same state,
    probes and readouts bit for bit with and without skipping; the per-frame
    (|Omega|, v_Tk) spaces, which re-voted whenever the omega spaces ran, vote twice a
    frame (when the records arrive, and one step later when the spin maximum they read
    follows them), except while omega* settles."""
    extra = [f"run.kernels={kernels}", *UNCLOCKED]
    sim, per_step = _rigid(extra=extra)
    with monkeypatch.context() as m:
        _no_pure(m)
        ref, ref_steps = _rigid(extra=extra)
    a, b = sim.checkpoint_arrays(), ref.checkpoint_arrays()
    for k in b:
        if k != "meta":  # bit for bit (motion_frames holds NaN: unknown about the screw)
            assert a[k].shape == b[k].shape and a[k].tobytes() == b[k].tobytes(), k
    for name, ro in ref.model.readouts.items():
        assert np.array_equal(ro.read().values, sim.model.readouts[name].read().values), name
    tx = [s for s, names in enumerate(per_step) if "Tx" in names]
    tx_ref = [s for s, names in enumerate(ref_steps) if "Tx" in names]
    assert len(tx_ref) >= 3 * 9 + 1  # before: whenever a source ran
    per_frame = np.bincount(np.array(tx) // 7, minlength=9)
    # Twice a frame (the records, then the spin maximum); four times in the frame where
    # omega* first appears and settles.
    assert per_frame.min() >= 1 and per_frame.max() <= 4, per_frame.tolist()
    assert len(tx) <= 2 * 9 + 2 < len(tx_ref), (len(tx), len(tx_ref))
    spaces = {f"T{k}{s}" for k in "xyz" for s in ("", "_fine")}
    n_new = sum(len(spaces.intersection(n)) for n in per_step)
    n_ref = sum(len(spaces.intersection(n)) for n in ref_steps)
    assert n_new < 0.5 * n_ref, (n_new, n_ref)


@pytest.mark.parametrize("network", ["rigid_motion", "rigid_motion_velocity_pairs"])
def test_rigid_frame_clocks_vote_once_a_frame_with_the_same_frame_ends(monkeypatch, network):
    """The shipped schedule (issue 14): spin, the (|Omega|, v_Tk) spaces, their finer
    spaces and the nine-frame sums each vote once a frame, on the frame clock, after what
    they read settled; at the end of every frame every population holds the bits the
    unclocked schedule (re-voting whenever a readout moved) ends the frame with."""
    from netsim.builder.links.constraint import ConstraintLinks

    calls: list[tuple[int, str]] = []
    votes = ConstraintLinks.votes

    def counting(self, *args, **kwargs):
        calls.append((sim.n_steps, self.name))
        return votes(self, *args, **kwargs)

    net = [f"network=../networks/{network}.yaml"]
    ends = []
    for extra in ([], UNCLOCKED):
        sim = netsim.load(ROOT / "configs/experiment2.yaml",
                          ["stimulus.n_points=150", *net, *extra])
        calls.clear()
        states = []
        with monkeypatch.context() as m:
            m.setattr(ConstraintLinks, "votes", counting)
            for _ in range(9):
                sim.step(7)
                states.append({n: p.state.copy() for n, p in sim.model.populations.items()})
        ends.append(states)
        if not extra:
            clocked = list(calls)
        else:
            unclocked = list(calls)
    for f, (a, b) in enumerate(zip(*ends)):
        for name in b:
            assert a[name].tobytes() == b[name].tobytes(), (f, name)
    families = ["spin_votes", *(f"T{k}{s}_votes" for s in ("", "_fine", "_frames")
                                for k in "xyz")]
    phase = {"spin_votes": 3, **{f"T{k}_votes": 4 for k in "xyz"},
             **{f"T{k}_fine_votes": 5 for k in "xyz"},
             **{f"T{k}_frames_votes": 6 for k in "xyz"}}
    for fam in families:
        steps = [s for s, n in clocked if n == fam]
        assert steps == [7 * f + phase[fam] for f in range(9)], (fam, steps)
    n_clocked = sum(n in families for _, n in clocked)
    n_unclocked = sum(n in families for _, n in unclocked)
    assert n_clocked == 10 * 9 < n_unclocked, (n_clocked, n_unclocked)


def test_readout_confidence_counts_only_when_the_relation_reads_it():
    from netsim.relations import ReadoutValue
    from netsim.simulate.simulator import _same_readouts

    a = ReadoutValue(("b",), np.array([[1.0]]), np.array([0.5]), np.array([[3]]))
    b = ReadoutValue(("b",), np.array([[1.0]]), np.array([0.7]), np.array([[3]]))
    c = ReadoutValue(("b",), np.array([[-0.0]]), np.array([0.5]), np.array([[3]]))
    assert _same_readouts([(a, False)], [(b, False)])
    assert not _same_readouts([(a, True)], [(b, True)])
    assert not _same_readouts(None, [(a, False)])
    z = ReadoutValue(("b",), np.array([[0.0]]), np.array([0.5]), np.array([[3]]))
    assert not _same_readouts([(z, False)], [(c, False)])  # -0.0 is another bit pattern


def test_same_bits_is_bitwise_with_early_exit(rng):
    x = rng.standard_normal((3, 700, 50)).astype(np.float32)
    y = x.copy()
    assert _same_bits(x, y)
    y[2, 699, 49] = np.nextafter(y[2, 699, 49], np.float32(np.inf))  # the last element
    assert not _same_bits(x, y)
    n = np.full(10, np.nan)
    assert _same_bits(n, n.copy()) and not np.array_equal(n, n.copy())
    assert not _same_bits(np.zeros(4), -np.zeros(4))
    assert not _same_bits(np.zeros(4), np.zeros(4, np.float32))


def test_winner_take_all_on_its_input_is_skipped_with_the_same_bits(monkeypatch):
    """``winner_take_all`` with an input site is pure: in the focus-of-expansion network
    (``configs/foe_points.yaml``, 5 steps) its two populations were evaluated on every
    step although their inputs change on at most two; now only then, with every state,
    probe and readout the same bits.  Without an input site it competes on its own output
    and is not pure."""
    def run():
        sim = netsim.load(ROOT / "configs/foe_points.yaml")
        steps = []
        for _ in range(5):
            sim.step()
            steps.append(sim.last_evaluated)
        return sim, steps

    sim, steps = run()
    with monkeypatch.context() as m:
        _no_pure(m)
        ref, ref_steps = run()
    a, b = sim.checkpoint_arrays(), ref.checkpoint_arrays()
    for k in b:
        if k != "meta":
            assert a[k].tobytes() == b[k].tobytes(), k
    for name, ro in ref.model.readouts.items():
        assert ro.read().values.tobytes() == sim.model.readouts[name].read().values.tobytes()
    wta = [n for n, p in sim.model.populations.items()
           if p.unit is not None and p.unit.name == "winner_take_all"]
    assert wta
    for name in wta:
        new = sum(name in s for s in steps)
        old = sum(name in s for s in ref_steps)
        assert new <= 2 < old == 5, (name, new, old)
    info = UNIT_FUNCTIONS["winner_take_all"]
    assert info.is_pure({"radius": 1}, ("input",)) and not info.is_pure({"radius": 1}, ())


def test_clocked_units_are_not_evaluated_between_their_phases_with_the_same_bits(monkeypatch):
    """frame_accumulator and frame_delay hold their state except at their phase (``held``):
    the engine skips those evaluations.  Every population holds, after every step, the bits
    it holds when every step is evaluated (``held`` taken off the two unit functions)."""
    clocked = ("frame_accumulator", "frame_delay")
    runs = []
    for held in (True, False):
        with monkeypatch.context() as m:
            if not held:
                for name in clocked:
                    m.setitem(UNIT_FUNCTIONS, name,
                              dataclasses.replace(UNIT_FUNCTIONS[name], held=None))
            sim = netsim.load(ROOT / "configs/experiment2.yaml", ["stimulus.n_points=150"])
            states, evaluated = [], []
            for _ in range(4 * 7):
                sim.step()
                states.append({n: p.state.copy() for n, p in sim.model.populations.items()})
                evaluated.append(set(sim.last_evaluated))
            runs.append((states, evaluated))
    (a, ev_held), (b, ev_all) = runs
    for step, (sa, sb) in enumerate(zip(a, b)):
        for name in sb:
            assert sa[name].tobytes() == sb[name].tobytes(), (step, name)
    pops = sim.model.populations
    clock = {n: p for n, p in pops.items() if p.unit is not None and p.unit.name in clocked}
    assert len(clock) == 13  # spin, T<k>, T<k>_fine, T<k>_frames, members, motion, motion_frames
    for n, p in clock.items():
        every, phase = int(p.params["every"]), int(p.params["phase"])
        steps = [s for s, ev in enumerate(ev_held) if n in ev]
        # evaluated at its phase only (step s of the run is n_steps = s at evaluation)
        assert steps and all(s % every == phase for s in steps), (n, steps)
        assert sum(n in ev for ev in ev_all) > len(steps), n
