"""Speed of the combined flow-and-motion network (networks/combined.yaml): steps per second
at 128 x 128 and 256 x 256, and the share of the time per population and link family.

Each size renders scenes3d's one_body scene (four frames, focal length = the image width),
sizes the network for it (one members bin per pixel), steps it ``--warm`` steps (every
stage voting, the masks cutting), then times ``--steps`` more.  The share of time is
measured by wrapping every unit function, link family evaluation, readout and mask with a
nested timer, so that each gets its *own* time (a unit function's time excludes the link
families its sites evaluate, a constraint family's excludes the readouts its relation
reads).  The wrappers cost a few microseconds per call; the steps per second are timed in
a separate, unwrapped run.

    python bench/combined.py                       # 128 and 256, numba kernels
    python bench/combined.py --sizes 128 --steps 20 --kernels numpy --json /tmp/c.json
    python bench/combined.py --network combined_bodies_frozen_fill --sizes 128 --steps 20 --warm 20
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import threading
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, machine, print_machine, table, write_json  # noqa: E402


class NestedTimer:
    """Exclusive wall time per key: a call's time less the timed calls inside it.

    The engine evaluates independent populations on several threads
    (``run.threads``), so each thread keeps its own stack of open calls; the times of
    calls on different threads overlap, so their sum may exceed the wall time and a
    share is of that sum (the work done), not of the wall time."""

    def __init__(self):
        self.own = defaultdict(float)
        self.calls = defaultdict(int)
        self._local = threading.local()
        self._lock = threading.Lock()

    def wrap(self, key, fn):
        def timed(*args, **kwargs):
            stack = self._local.__dict__.setdefault("stack", [])
            stack.append(0.0)
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                dt = time.perf_counter() - t0
                inner = stack.pop()
                with self._lock:
                    self.own[key] += dt - inner
                    self.calls[key] += 1
                if stack:
                    stack[-1] += dt
        return timed


def instrument(sim, timer):
    model = sim.model
    for name, pop in model.populations.items():
        if pop.unit is not None:
            pop.unit = dataclasses.replace(pop.unit, fn=timer.wrap(
                ("population", name, pop.unit.name), pop.unit.fn))
    for name, fam in model.links.items():
        kind = type(fam).__name__
        if hasattr(fam, "evaluate"):
            fam.evaluate = timer.wrap(("link", name, kind), fam.evaluate)
        if hasattr(fam, "read"):
            fam.read = timer.wrap(("readout", name, kind), fam.read)
    for mask in model.masks:
        mask.apply = timer.wrap(("mask", mask.name, "MaskLinks"), mask.apply)


def load(size, kernels, network=None):
    """The one_body scene at ``size`` for ``networks/combined.yaml``; with ``network``
    (a name in networks/, e.g. combined_bodies_frozen_fill) the three_bodies scene, gravel
    on every body, for that several-bodies network (retinotopic members)."""
    import netsim
    from netsim.paper.combined import size_overrides

    sized = [f"stimulus.image_size=[{size}, {size}]", f"stimulus.focal_length={size}",
             f"run.kernels={kernels}"]
    if network is None:
        return netsim.load(REPO / "configs" / "combined_one_body.yaml",
                           sized + size_overrides(size, size, size))
    return netsim.load(REPO / "configs" / "combined_three_bodies.yaml", sized + [
        f"network=../networks/{network}.yaml", "stimulus.textures=[gravel, gravel, gravel]",
        *size_overrides(size, size, size, bodies=4, members_axis=False)])


def bench(size, steps, warm, kernels, network=None):
    sim = load(size, kernels, network)  # instrumented first: it also compiles what numba compiles
    sim.step(warm)
    timer = NestedTimer()
    instrument(sim, timer)
    t0 = time.perf_counter()
    sim.step(steps)
    wrapped = time.perf_counter() - t0
    sim = load(size, kernels, network)
    sim.step(warm)
    t0 = time.perf_counter()
    sim.step(steps)
    plain = time.perf_counter() - t0
    total = sum(timer.own.values())
    rows = sorted(timer.own.items(), key=lambda kv: -kv[1])
    by_kind = defaultdict(float)
    for (what, _name, kind), t in timer.own.items():
        by_kind[f"{what}: {kind}"] += t
    return {"network": network or "combined", "size": size, "kernels": kernels,
            "steps": steps, "warm": warm,
            "steps_per_s": steps / plain, "s_per_step": plain / steps,
            "instrumented_s_per_step": wrapped / steps,
            "timed_work_per_wall": total / wrapped,
            "share": [{"what": w, "name": n, "kind": k, "ms_per_step": 1e3 * t / steps,
                       "share": t / total, "calls": timer.calls[(w, n, k)]}
                      for (w, n, k), t in rows],
            "share_by_kind": {k: t / total for k, t in sorted(by_kind.items(),
                                                                  key=lambda kv: -kv[1])}}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[128, 256])
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--warm", type=int, default=30)
    ap.add_argument("--kernels", default="numba", choices=("numba", "numpy"))
    ap.add_argument("--network", default=None,
                    help="a several-bodies network of networks/ (e.g. "
                         "combined_bodies_frozen_fill), run on three_bodies; default: "
                         "combined.yaml on one_body")
    ap.add_argument("--top", type=int, default=15, help="rows of the share table")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    print_machine(machine())
    results = []
    for size in args.sizes:
        r = bench(size, args.steps, args.warm, args.kernels, args.network)
        results.append(r)
        print(f"\n{args.network or 'combined'}, {size} x {size}, {args.kernels}: "
              f"{r['steps_per_s']:.2f} steps/s "
              f"({1e3 * r['s_per_step']:.1f} ms per step; instrumented "
              f"{1e3 * r['instrumented_s_per_step']:.1f} ms)")
        table([dict(x, pct=100 * x["share"]) for x in r["share"][:args.top]],
              [("pct", "share %", ".1f"), ("ms_per_step", "ms/step", ".2f"), ("what", "what", ""),
               ("name", "name", ""), ("kind", "kind", ""), ("calls", "calls", "d")])
        print("by kind: " + ", ".join(f"{k} {100 * v:.1f} %"
                                      for k, v in r["share_by_kind"].items()))
        print(f"timed work / wall time: {r['timed_work_per_wall']:.2f} (below 1: the "
              "engine's own time; above 1: populations evaluated on several threads at once)")
    if args.json:
        write_json(args.json, {"machine": machine(), "results": results})


if __name__ == "__main__":
    main()
