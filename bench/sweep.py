"""Wall time of one 16-point sweep: serially, on the local pool (2 workers) and on a 2-worker
Dask LocalCluster, with the speed-up ratios; the three results.csv must be identical.

Each point runs ``configs/hs_sinusoid1.yaml`` (100 x 100, ``--steps`` Horn-Schunck steps, no
figures) through the sweep's built-in point function ``run``; the grid is 4 lambdas x 4
seeds.  Every time includes the whole sweep: validating the 16 points, starting the workers
(the LocalCluster's start and shutdown too) and writing the point folders and the tables;
one point is run first in this process, so the serial time does not include the imports
that the pool's forked workers inherit.

Run: python bench/sweep.py [--steps 1500] [--json sweep.json]
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, machine, print_machine, write_json  # noqa: E402

SWEEP = """\
config: {config}
set: {{run.steps: {steps}, figures: []}}
point: {{function: run, figures: false}}
grid:
  populations.flow.unit.lambda: [0.25, 0.5, 1.0, 2.0]
seeds: [0, 1, 2, 3]
"""


def cpu_seconds() -> float:
    """User + system CPU time of this process and of its finished (joined) children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def cpu_split() -> tuple[float, float]:
    """(CPU seconds of this process, of its finished children)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime


def io_bytes() -> tuple[int, int]:
    """(bytes written, bytes read) by this process and its reaped children
    (``/proc/self/io`` wchar, rchar; 0 where there is no /proc)."""
    try:
        with open("/proc/self/io", encoding="ascii") as fh:
            d = dict(line.split(": ") for line in fh.read().splitlines())
        return int(d["wchar"]), int(d["rchar"])
    except OSError:
        return 0, 0


def load() -> str:
    """The load averages, as ``uptime`` prints them."""
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=1500)
    p.add_argument("--json", default=None, metavar="FILE")
    args = p.parse_args(argv)
    from netsim.sweep.runner import run_sweep

    info = machine()
    print_machine(info)
    work = Path(tempfile.mkdtemp(prefix="netsim-bench-sweep-"))
    path = work / "bench.yaml"
    path.write_text(SWEEP.format(config=REPO / "configs" / "hs_sinusoid1.yaml",
                                 steps=args.steps), encoding="utf-8")
    modes = {"serial": dict(workers=1), "pool(2)": dict(workers=2),
             "LocalCluster(2)": dict(workers=2, scheduler="dask")}
    # Warm-up: one point in this process, so that the serial run does not pay the imports
    # the pool's forked workers inherit.
    warm = work / "warm.yaml"
    warm.write_text(SWEEP.format(config=REPO / "configs" / "hs_sinusoid1.yaml", steps=2)
                    .replace("[0.25, 0.5, 1.0, 2.0]", "[0.5]").replace("[0, 1, 2, 3]", "[0]"),
                    encoding="utf-8")
    run_sweep(warm, work / "warm", workers=1, progress=False)
    times, csvs, cores, costs = {}, {}, {}, {}
    for name, kw in modes.items():
        out = work / name
        print(f"load before {name}: {load()}", flush=True)
        c0, t0 = cpu_seconds(), time.perf_counter()
        s0, w0 = cpu_split(), io_bytes()
        res = run_sweep(path, out, progress=False, **kw)
        times[name] = time.perf_counter() - t0
        cores[name] = (cpu_seconds() - c0) / times[name]
        s1, w1 = cpu_split(), io_bytes()
        costs[name] = {"driver_cpu": s1[0] - s0[0], "workers_cpu": s1[1] - s0[1],
                       "mb_written": (w1[0] - w0[0]) / 1e6, "mb_read": (w1[1] - w0[1]) / 1e6}
        assert res["ran"] == 16 and res["failed"] == 0, res
        csvs[name] = (out / "results.csv").read_bytes()
    print(f"load after: {load()}")
    same = len(set(csvs.values())) == 1
    print(f"\n16-point sweep, {args.steps} Horn-Schunck steps per point (100 x 100)")
    print("| runner | wall time (s) | speed-up over serial | cores obtained (CPU s / wall s) |")
    print("|---|---|---|---|")
    for name, t in times.items():
        print(f"| {name} | {t:.2f} | {times['serial'] / t:.2f}x | {cores[name]:.2f} |")
    print("\n| runner | driver CPU s | workers' CPU s | MB written per point | MB read per point |")
    print("|---|---|---|---|---|")
    for name, c in costs.items():
        kids = f"{c['workers_cpu']:.2f}" if name != "LocalCluster(2)" else "-"
        io = (f"{c['mb_written'] / 16:.1f} | {c['mb_read'] / 16:.1f}"
              if name != "LocalCluster(2)" else "- | -")
        print(f"| {name} | {c['driver_cpu']:.2f} | {kids} | {io} |")
    print("\n(the driver's CPU time is a serial part of the sweep, and the bytes written and read"
          " are counts that do not depend on the load: both are what per-point overhead costs; "
          "the LocalCluster's workers are not this process's children, so not counted)")
    print("\n(cores obtained: the CPU time this benchmark's processes got per wall second; on a "
          "machine busy with other jobs the pool gets less than 2 cores, and its speed-up "
          "cannot exceed that)")
    print(f"\nresults.csv identical across the three: {same}")
    goal = times["serial"] / times["pool(2)"]
    print(f"pool(2) speed-up {goal:.2f}x (goal >= 1.7x on 2 cores): "
          f"{'met' if goal >= 1.7 else 'not met'}")
    if args.json:
        write_json(args.json, {"machine": info, "steps": args.steps, "seconds": times,
                               "cores_obtained": cores, "costs": costs, "identical_csv": same,
                               "load_after": load()})
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
