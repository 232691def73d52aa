"""The synchronous engine: one step, every population reads only the previous state.

One :meth:`Simulator.step`:

1. every population with a unit function evaluates its sites from the *current*
   state of the populations that feed them and writes its next state into its second
   buffer (a stateless population whose sources did not run is skipped, and a pure one
   whose direct sources kept their bits and whose readouts kept their values runs
   without being evaluated: in both its next state would equal its current one);
2. every mask whose source changed in the previous step computes new enabled bits from
   the current state (a target whose bits changed runs in the next step);
3. all buffers swap at once;
4. the input schedule may advance the stimulus window.

No population sees another's update from the same step.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from netsim.builder.builder import Model
from netsim.builder.context import UnitContext
from netsim.builder.links.base import IncomingLink
from netsim.builder.links.readout import one_step
from netsim.errors import NetsimError
from netsim.simulate import checkpoint as ckpt
from netsim.simulate.probes import Probes


@dataclass
class InputSchedule:
    """Frames ``frames[t : t + len(fields)]`` go to ``population.fields``; ``t`` advances
    by one every ``every`` steps (never when 0) while a full window remains."""

    frames: np.ndarray  # (T, *shape); stacked: (T, len(fields), *shape)
    population: str
    fields: tuple[str, ...]
    every: int = 0
    start: int = 0
    stacked: bool = False  # frames[t, k] -> fields[k]: one record per time (true flow)

    @property
    def last_start(self) -> int:
        return self.frames.shape[0] - (1 if self.stacked else len(self.fields))


@dataclass
class UnitReport:
    """Everything about one unit, as ``netsim inspect`` prints it."""

    population: str
    index: tuple[int, ...]
    step: int
    fields: dict[str, float]
    sites: dict[str, tuple[float, ...]]
    links: list[IncomingLink] = field(default_factory=list)
    position: dict[str, float] = field(default_factory=dict)
    #: This unit's own bit in each masked family it is a source of (one bit per source).
    source_bits: dict[str, bool] = field(default_factory=dict)

    def __str__(self) -> str:
        idx = ", ".join(map(str, self.index))
        lines = [f"{self.population}[{idx}] after step {self.step}"]
        if self.position:
            lines.append("  position: " + ", ".join(f"{k}={v:.6g}" for k, v in
                                                    self.position.items()))
        for k in ("potential", "output"):
            if k in self.fields:
                lines.append(f"  {k}: {self.fields[k]:.6g}")
        lines.append("  fields: " + ", ".join(f"{k}={v:.6g}" for k, v in self.fields.items()))
        for s, v in self.sites.items():
            lines.append(f"  site {s}: " + ", ".join(f"{x:.6g}" for x in v))
        if self.links:
            lines.append(f"  incoming links ({len(self.links)}):")
            for link in self.links:
                src = ", ".join(map(str, link.source_index))
                if link.source_labels:
                    out = ", ".join(f"{k}={x:.6g}" for k, x in
                                    zip(link.source_labels, link.source_output))
                else:
                    out = ", ".join(f"{x:.6g}" for x in link.source_output)
                lines.append(f"    {link.family} -> {link.site}: from {link.source}[{src}] "
                             f"weight={link.weight:.6g} enabled={int(link.enabled)} "
                             f"source=({out})")
            kinds = {}
            for link in self.links:
                kinds.setdefault("per source" if link.per_source else "per link",
                                 []).append(link.family)
            lines.append("  enabled bits: " + "; ".join(
                f"{k} for {', '.join(dict.fromkeys(v))}" for k, v in sorted(kinds.items())))
        if self.source_bits:
            lines.append("  masked families it feeds (its bit per source): " + ", ".join(
                f"{k} enabled={int(v)}" for k, v in self.source_bits.items()))
        return "\n".join(lines)


class PopulationView:
    """``sim["flow"]``: read access to one population."""

    def __init__(self, pop) -> None:
        self._pop = pop

    @property
    def fields(self) -> tuple[str, ...]:
        return self._pop.fields

    @property
    def shape(self) -> tuple[int, ...]:
        return self._pop.shape

    def field(self, name: str) -> np.ndarray:
        """A read-only view of field ``name`` of the current state."""
        if name not in self._pop.index:
            from netsim.errors import closest

            raise NetsimError(f"population '{self._pop.name}' has no field '{name}'; expected "
                              f"one of {', '.join(self._pop.fields)}"
                              + closest(name, self._pop.fields), key="field")
        return self._pop.field(name)

    @property
    def output(self) -> np.ndarray:
        return self._pop.field(self._pop.output)


#: Populations of at least this many bytes get a ``next`` buffer staggered against
#: ``state`` (:func:`staggered_zeros_like`).
STAGGER_MIN = 64 * 1024


def staggered_zeros_like(a: np.ndarray, offset: int = 2048) -> np.ndarray:
    """Zeros of ``a``'s shape and dtype, C-contiguous, starting ``offset`` bytes (mod
    4096; a multiple of 64) after ``a``'s first byte, so as aligned as ``a``.

    A large array comes from its own pages, so two of the same size start at the same
    address modulo the 4 KiB page; a loop that reads one at [r, c] while writing the other
    at [r, c] then has every store and the loads after it agree in their low 12 address
    bits, which x86 cores treat as a possible dependency ("4K aliasing") and stall on.
    The fused Horn-Schunck relaxation, reading the flow from ``state`` and writing it to
    ``next``, took 3.5x longer at 256 x 256 float32 that way.  Half a page apart, the
    two never agree.  The values are the same zeros: nothing computed changes.

    Examples
    --------
    >>> a = np.zeros((2, 256, 256), np.float32)
    >>> b = staggered_zeros_like(a)
    >>> b.shape, b.dtype, bool(b.flags.c_contiguous), bool((b == 0).all())
    ((2, 256, 256), dtype('float32'), True, True)
    >>> (b.ctypes.data - a.ctypes.data) % 4096, (b.ctypes.data - a.ctypes.data) % 64
    (2048, 0)
    """
    raw = np.zeros(a.nbytes + 4096, np.uint8)
    start = (a.ctypes.data + offset - raw.ctypes.data) % 4096
    return raw[start:start + a.nbytes].view(a.dtype).reshape(a.shape)


#: Sources (units) of a constraint or rigid-estimate family from which its target is
#: worth a thread of its own (:func:`_evaluate`): below, a thread's start costs more than
#: the overlap gives.
THREAD_MIN_SOURCES = 10_000


def _heavy(pop) -> bool:
    """Whether ``pop`` reads a family whose evaluation is worth a thread: votes or a
    rigid estimate over at least :data:`THREAD_MIN_SOURCES` source units."""
    from netsim.builder.links.constraint import ConstraintLinks
    from netsim.builder.links.estimate import RigidEstimateLinks

    return any(isinstance(ln, (ConstraintLinks, RigidEstimateLinks))
               and ln.source.size >= THREAD_MIN_SOURCES
               for site in pop.sites.values() for ln in site.links)


def _evaluate(pops: list, heavy: set[str], threads: int, rng, n_steps: int,
              changed: set[str]) -> None:
    """Evaluate the unit functions of ``pops`` (one step's).

    Each reads only the current state and writes only its own next state (the
    synchronous contract), so they are independent: with ``threads`` > 1 and at least
    two ``heavy`` ones among them, they are taken by this thread and ``threads - 1``
    others, each taking the next when it is free (numpy and the compiled kernels release
    the GIL).  A thread that runs out of populations helps with the parts the running
    ones' kernels post on the step's board (:mod:`netsim.kernels.board`) until every
    population is done.  The bits are the same as one after another (``tests/simulate/
    test_threads.py``); each thread runs in a copy of this one's context, so a readout's
    peaks are still computed once in the step (:func:`one_step`)."""
    n = min(threads, sum(p.name in heavy for p in pops))  # threads to use
    if n < 2:
        for pop in pops:
            pop.unit.fn(UnitContext(pop, rng, n_steps, changed))
        return
    import contextvars
    import itertools

    order = sorted(pops, key=lambda p: p.name not in heavy)  # the heavy ones first
    nxt = itertools.count()  # next() of a count is atomic under the GIL
    failed: list[BaseException] = []
    done = itertools.count(1)
    finished = [False]
    from netsim.kernels.board import Board

    board = Board()

    def work() -> None:
        while not failed and (j := next(nxt)) < len(order):
            pop = order[j]
            try:
                pop.unit.fn(UnitContext(pop, rng, n_steps, changed))
            except BaseException as exc:  # noqa: BLE001 - re-raised by the caller's thread
                failed.append(exc)
                finished[0] = True
                board.wake()
                raise
            if next(done) == len(order):
                finished[0] = True
                board.wake()
        # Out of populations: help the kernels still running with their parts.
        board.help_until(lambda: finished[0] or bool(failed))

    from concurrent.futures import wait

    from netsim.kernels import pool, sharing

    # Every core has a population: the kernels inside run on their caller's thread, and
    # post their parts on the board for the threads that have run out of populations
    # (netsim.kernels.board).
    with sharing(board):
        futures = [pool().submit(contextvars.copy_context().run, work)
                   for _ in range(n - 1)]
        try:
            work()
        except BaseException as exc:  # a Ctrl-C here: no thread takes another population
            if not failed:
                failed.append(exc)
            finished[0] = True
            board.wake()
            raise
        finally:
            try:
                wait(futures)  # a unit's exception is in failed, raised below
            except BaseException as exc:  # a Ctrl-C while waiting: the same, once they
                failed.append(exc)       # are done (none then writes during a later step)
                finished[0] = True
                board.wake()
                wait(futures)
                raise
    if failed:
        raise failed[0]


class Simulator:
    """Steps a built :class:`~netsim.builder.builder.Model`.

    Parameters
    ----------
    model : Model
        From :func:`netsim.builder.build`.
    seed : int
        Seed of the generator handed to unit functions: equal seeds give equal bits.
    inputs : InputSchedule, optional
        Stimulus frames and the schedule on which they advance.
    probes : sequence of (population, fields or None, every)
        Fields to record every k steps.
    threads : int
        Threads that evaluate the populations of one step together (config
        ``run.threads``): 0, as many as :func:`netsim.kernels.threads` (the cores, or
        ``$NETSIM_THREADS``); 1, one after another.  Only a step with two or more
        populations reading a constraint or rigid-estimate family of at least
        :data:`THREAD_MIN_SOURCES` sources is spread.  The numbers are the same.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["run.steps=5"])  # doctest: +SKIP
    >>> sim.step(5)  # doctest: +SKIP
    >>> sim["flow"].field("u").mean()  # doctest: +SKIP
    """

    def __init__(self, model: Model, *, seed: int = 0, inputs: InputSchedule | None = None,
                 probes=(), threads: int = 0) -> None:
        from netsim.kernels import threads as cores

        self.model = model
        # At most the kernels' pool's threads plus this one (one per core in all).
        self.threads = min(int(threads), cores()) if threads else cores()
        for pop in model.populations.values():
            if pop.next.nbytes >= STAGGER_MIN:
                pop.next = staggered_zeros_like(pop.state)
        self.seed = int(seed)
        self.rng = np.random.default_rng(self.seed)
        self.n_steps = 0
        self.inputs = inputs
        self.frame = inputs.start if inputs else 0
        self.probes = Probes(model, probes)
        self._order = list(model.populations.values())
        self._heavy = {p.name for p in self._order if p.unit is not None and _heavy(p)}
        self._changed: set[str] = set(model.populations)  # everything is new at step 0
        # Populations that must run in the next step even when stateless with quiescent
        # sources: all of them at step 0, and the targets of masks whose bits changed.
        self._dirty: set[str] = set(model.populations)
        # Pure populations (next state a function of their site values alone): their
        # direct sources and the readouts their links read.  Such a population runs as
        # before (the set of populations that ran, which event-driven units such as an
        # integrating accumulator count, does not move), but while none of its direct
        # sources changed a bit and every readout it reads has the value it had at its
        # last evaluation, it is not evaluated: the result would equal its state.
        self._pure: dict[str, tuple[set[str], list]] = {}
        for pop in self._order:
            if pop.unit is not None and pop.unit.is_pure(pop.params, tuple(pop.sites)):
                links = [ln for site in pop.sites.values() for ln in site.links]
                # A readout's value is its peaks (values, bins), and its confidences too
                # for a relation that declares it reads them.
                self._pure[pop.name] = ({ln.source.name for ln in links},
                                        [(ro, bool(getattr(getattr(ln, "info", None),
                                                           "readout_confidence", True)))
                                         for ln in links
                                         for ro in getattr(ln, "readouts", {}).values()])
        # Populations some pure population reads directly: whether their bits changed is
        # worth a comparison (with an early exit at the first difference).
        self._watched: set[str] = set().union(*(d for d, _ in self._pure.values()))
        self._new_values: set[str] = set(self._watched)  # populations whose bits changed
        self._seen: dict[str, list] = {}  # readout values at each pure population's run
        self.evaluated = 0  # unit-function evaluations so far (skips excluded)
        self.last_evaluated: tuple[str, ...] = ()  # the populations evaluated last step
        self.last_change: float = np.inf
        if inputs is not None:
            self._load_frames()
        self.probes.record(0)

    # ------------------------------------------------------------------ access
    def __getitem__(self, name: str) -> PopulationView:
        try:
            return PopulationView(self.model.populations[name])
        except KeyError:
            from netsim.errors import closest

            pops = self.model.populations
            raise NetsimError(f"no population named '{name}'; expected one of "
                              f"{', '.join(pops)}" + closest(name, pops),
                              key="population") from None

    @property
    def populations(self) -> Mapping:
        return self.model.populations

    # ------------------------------------------------------------------ input
    def _load_frames(self) -> None:
        s = self.inputs
        pop = self.model.populations[s.population]
        for k, f in enumerate(s.fields):
            pop.state[pop.index[f]] = s.frames[self.frame, k] if s.stacked \
                else s.frames[self.frame + k]
        self._changed.add(pop.name)
        if pop.name in self._watched:
            self._new_values.add(pop.name)

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1, *, track_change: bool = False) -> None:
        """Advance ``n`` synchronous steps."""
        for _ in range(int(n)):
            self._step(track_change)

    def _step(self, track_change: bool) -> None:
        changed = self._changed
        dirty, self._dirty = self._dirty, set()
        ran: list[str] = []
        evaluated = []
        # Each readout computes its peaks once in this step, however many read it; the
        # swap below (after which they may differ) is outside.
        with one_step():
            for pop in self._order:
                info = pop.unit
                if info is None:
                    continue
                forced = pop.name in dirty
                if info.stateless and not (pop.sources & changed) and not forced:
                    continue
                ran.append(pop.name)
                if info.held is not None and info.held(pop.params, self.n_steps):
                    continue  # a clocked unit between its phases: next would be its state
                pure = self._pure.get(pop.name)
                if pure is not None:
                    readouts = [(ro.read(), conf) for ro, conf in pure[1]]
                    if not forced and not (pure[0] & self._new_values) and \
                            _same_readouts(self._seen.get(pop.name), readouts):
                        continue  # it runs to the bits it holds: nothing to compute or swap
                    self._seen[pop.name] = readouts
                evaluated.append(pop)
            _evaluate(evaluated, self._heavy, self.threads, self.rng, self.n_steps,
                      changed)
            self.evaluated += len(evaluated)
            self.last_evaluated = tuple(p.name for p in evaluated)
            for mask in self.model.masks:
                if mask.source.name in changed and mask.apply():
                    # New enabled bits change the target's site values in the next step.
                    self._dirty.add(mask.family.target.name)
        biggest = 0.0
        new_values = set()
        for pop in evaluated:
            if track_change:
                biggest = max(biggest, float(np.max(np.abs(pop.next - pop.state),
                                                    initial=0.0)))
            if pop.name in self._watched and not _same_bits(pop.next, pop.state):
                new_values.add(pop.name)
            pop.swap()
        self._changed = set(ran)
        self._new_values = new_values
        self.n_steps += 1
        s = self.inputs
        if s is not None and s.every and self.n_steps % s.every == 0 \
                and self.frame < s.last_start:
            self.frame += 1
            self._load_frames()
        if track_change:
            self.last_change = biggest
        self.probes.record(self.n_steps)

    def run(self, steps: int, *, progress: bool = False,
            should_stop: Callable[[], bool] | None = None,
            on_step: Callable[[Simulator], None] | None = None,
            settle_tol: float | None = None) -> int:
        """Run up to ``steps`` steps; return how many ran.

        Stops early when ``should_stop()`` becomes true (checked between steps, so the
        state is never left half-updated) or, with ``settle_tol``, once no state value
        changed by more than it in a step.
        """
        bar = _progress(steps, progress)
        done = 0
        try:
            for _ in range(int(steps)):
                if should_stop is not None and should_stop():
                    break
                self._step(settle_tol is not None)
                done += 1
                bar.update(1)
                if on_step is not None:
                    on_step(self)
                if settle_tol is not None and self.last_change <= settle_tol:
                    break
        finally:
            bar.close()
        return done

    def settle(self, tol: float, max_steps: int, *, progress: bool = False) -> int:
        """Step until no state value changes by more than ``tol`` (or ``max_steps``)."""
        return self.run(max_steps, progress=progress, settle_tol=tol)

    # ------------------------------------------------------------------ inspection
    def inspect(self, population: str, index) -> UnitReport:
        """Potential, output, fields, site values and incoming links of one unit."""
        pop = self[population]._pop  # an unknown name: NetsimError with a suggestion
        index = tuple(int(i) for i in np.atleast_1d(index))
        if len(index) != len(pop.shape) or not all(0 <= i < n for i, n in
                                                   zip(index, pop.shape)):
            raise NetsimError(f"index {list(index)} is outside population '{pop.name}' of "
                              f"shape {list(pop.shape)}", key="--unit")
        fields = {f: float(pop.state[(i,) + index]) for i, f in enumerate(pop.fields)}
        sites, links = {}, []
        for name, site in pop.sites.items():
            if site.links:
                value = site.evaluate()
                sites[name] = tuple(float(v) for v in value[(slice(None),) + index])
            for link in site.links:
                links.extend(link.incoming(index))
        # Masks act on links: their effect shows in each link's enabled bit, and for the
        # families with a bit per source unit, in this unit's bit as a source.
        position = {a["name"]: float(centres[i])
                    for a, centres, i in zip(pop.axes, pop.axis_centres(), index)}
        bits = {m.family.name: bool(m.family.enabled[index]) for m in self.model.masks
                if m.per_source and m.family.source is pop}
        return UnitReport(pop.name, index, self.n_steps, fields, sites, links, position, bits)

    def summary(self, population: str) -> list[dict[str, Any]]:
        """min, max, mean and argmax of every field of a population."""
        pop = self[population]._pop
        rows = []
        for i, f in enumerate(pop.fields):
            a = pop.state[i]
            arg = np.unravel_index(int(np.argmax(a)), a.shape) if a.size else ()
            rows.append({"field": f, "min": float(a.min()), "max": float(a.max()),
                         "mean": float(a.mean()), "argmax": tuple(int(k) for k in arg)})
        return rows

    # ------------------------------------------------------------------ checkpoints
    def checkpoint_arrays(self) -> dict[str, np.ndarray]:
        meta = {
            "n_steps": self.n_steps,
            "frame": self.frame,
            "seed": self.seed,
            "rng": self.rng.bit_generator.state,
            "changed": sorted(self._changed),
            "dirty": sorted(self._dirty),
            "new_values": sorted(self._new_values),
            "network": self.model.spec.name,
        }
        arrays = {"meta": np.array(json.dumps(meta))}
        for name, pop in self.model.populations.items():
            arrays[f"state/{name}"] = pop.state
        for name, link in self.model.links.items():
            if hasattr(link, "enabled"):
                arrays[f"enabled/{name}"] = link.enabled
        arrays.update(self.probes.arrays(prefix="probe/"))
        return arrays

    def save_checkpoint(self, path) -> None:
        """Write the full state atomically (temp file + rename)."""
        ckpt.save(path, self.checkpoint_arrays())

    def restore(self, path) -> None:
        """Continue from a checkpoint written by :meth:`save_checkpoint`.

        Everything is checked against this network before any state is replaced: the
        members' shapes and dtypes from their headers (before reading them), then the
        record (``meta``); a damaged checkpoint is a :class:`NetsimError` naming it."""
        expected = {f"state/{n}": (p.state.shape, "f")
                    for n, p in self.model.populations.items()}
        expected.update({f"enabled/{n}": (link.enabled.shape, "b")
                         for n, link in self.model.links.items() if hasattr(link, "enabled")})
        arrays = ckpt.load(path, expected)
        meta = ckpt.read_meta(arrays, path, self.model.populations)
        if meta["network"] != self.model.spec.name:
            raise NetsimError(f"checkpoint is of network '{meta['network']}', not "
                              f"'{self.model.spec.name}'", file=str(path))
        for name, link in self.model.links.items():  # checked before any state is replaced
            key = f"enabled/{name}"
            want = getattr(link, "enabled", None)
            if key in arrays and (want is None or arrays[key].shape != want.shape):
                raise NetsimError(f"checkpoint key '{key}' has shape {arrays[key].shape}, "
                                  f"expected {'none' if want is None else want.shape}",
                                  file=str(path), key=key)
        for name, pop in self.model.populations.items():
            key = f"state/{name}"
            if key not in arrays:
                raise NetsimError(f"checkpoint key '{key}' has shape nothing, expected "
                                  f"{pop.state.shape}", file=str(path), key=key)
        if self.inputs is not None and not 0 <= meta["frame"] <= self.inputs.last_start:
            raise NetsimError(f"checkpoint record has frame {meta['frame']}, beyond the "
                              f"input's last window start {self.inputs.last_start}",
                              file=str(path), key="meta")
        rng = np.random.default_rng()
        try:
            rng.bit_generator.state = meta["rng"]
        except (TypeError, ValueError, KeyError) as exc:
            raise NetsimError(f"checkpoint record's rng state is not a generator state: "
                              f"{exc}", file=str(path), key="meta") from None
        for name, pop in self.model.populations.items():
            pop.state[...] = arrays[f"state/{name}"]
            pop.cache.clear()
        for name, link in self.model.links.items():
            key = f"enabled/{name}"
            if key in arrays:
                link.set_enabled(arrays[key])
        self.n_steps = int(meta["n_steps"])
        self.frame = int(meta["frame"])
        self.rng.bit_generator.state = meta["rng"]
        self._changed = set(meta["changed"])
        self._dirty = set(meta.get("dirty", ()))
        self._new_values = set(meta.get("new_values", self._watched)) & self._watched
        self._seen.clear()  # every pure population evaluates once more after a restore
        self.probes.load(arrays, prefix="probe/")


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two arrays of one shape and dtype hold the same bits (NaN equal to the same
    NaN, -0.0 unequal to 0.0), compared in growing blocks so that arrays that differ early
    cost little (a relaxing population differs in its first block)."""
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if not (a.flags.c_contiguous and b.flags.c_contiguous):
        a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    kind = np.dtype(f"u{a.dtype.itemsize}") if a.dtype.itemsize in (1, 2, 4, 8) else None
    x = a.reshape(-1).view(kind) if kind is not None else a.reshape(-1).view(np.uint8)
    y = b.reshape(-1).view(kind) if kind is not None else b.reshape(-1).view(np.uint8)
    if x[:64].tobytes() != y[:64].tobytes():  # the common case, in a microsecond
        return False
    start, block = 64, 512
    while start < x.size:
        stop = min(x.size, start + block)
        if not np.array_equal(x[start:stop], y[start:stop]):
            return False
        start, block = stop, min(block * 8, 1 << 20)
    return True


def _same_readouts(seen: list | None, now: list) -> bool:
    """Whether readout values ``now`` equal ``seen`` bit for bit (None: never seen); each
    item is (ReadoutValue, whether its confidence counts)."""
    if seen is None or len(seen) != len(now):
        return False
    for (a, _), (b, conf) in zip(seen, now):
        if a is b:
            continue
        for name in ("values", "bins", "confidence") if conf else ("values", "bins"):
            if not _same_bits(np.asarray(getattr(a, name)), np.asarray(getattr(b, name))):
                return False
        if tuple(a.axes) != tuple(b.axes):
            return False
    return True


def _progress(total: int, enabled: bool) -> Iterator:
    if enabled:
        from tqdm.auto import tqdm

        return tqdm(total=total, unit="step", leave=False, dynamic_ncols=True)

    class _Null:
        def update(self, n):
            pass

        def close(self):
            pass

    return _Null()
