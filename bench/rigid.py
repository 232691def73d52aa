"""Speed of the rigid-motion network: seconds per input frame for 10^5 records.

The network is ``networks/rigid_motion.yaml`` (the paper's pair method) loaded through
``configs/experiment2.yaml`` with ``--records`` 3-d flow records (half body points, half
Experiment 2's random noise vectors), 9 frames: omega in 129 x 129 bins (and the
rescaled 257 x 257 space), the three (|Omega|, v_Tk) spaces in 129 x 129 bins (and
their 257 x 257 finer spaces, and the nine-frame sums), recursive filtering.  One frame is
the config's ``input.every`` synchronous steps; the time per frame is the median over the
frames 3..9 (all stages voting).  The baseline is least squares of (4.6) with six
unknowns (:func:`netsim.rigid.baselines.least_squares_motion`, ``numpy.linalg.lstsq``)
over the same frame's records, best of ``--repeats``.  Both use the same data; the
network's estimate is checked against the truth so that a fast wrong answer is seen.

    python bench/rigid.py                  # 10^5 records, numba and numpy kernels
    python bench/rigid.py --records 20000 --kernels numpy --json /tmp/rigid.json
    python bench/rigid.py --kernels numba --threads 1,0   # one thread against one per core
    python bench/rigid.py --kernels numba --threads 1 --per-population   # where the CPU goes
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, best_of, machine, print_machine, table, write_json  # noqa: E402

#: Issue 14: the network within this factor of least squares per frame at 10^5 records.
GOAL = 5.0


def _time_units(sim) -> dict[str, float]:
    """Wrap every population's unit function to add its CPU seconds (its thread's) to
    the returned dict, by population."""
    spent: dict[str, float] = {}
    seen = set()
    for pop in sim.model.populations.values():
        if pop.unit is None or id(pop.unit) in seen:  # one unit object may serve several
            continue
        seen.add(id(pop.unit))

        def timed(ctx, fn=pop.unit.fn):
            c0 = time.thread_time()
            try:
                return fn(ctx)
            finally:
                name = ctx.pop.name
                spent[name] = spent.get(name, 0.0) + time.thread_time() - c0

        object.__setattr__(pop.unit, "fn", timed)  # a frozen dataclass
    return spent


def run_network(overrides: list[str], kernels: str, threads: int = 0,
                per_population: bool = False) -> dict:
    """Step experiment 2 frame by frame under ``kernels`` with ``run.threads`` = ``threads``;
    time and score it (with ``per_population``, also each population's unit-function CPU
    seconds per frame over frames 3..9)."""
    import netsim
    from netsim.analysis.rigid import motion_errors, snapshot

    t0 = time.perf_counter()
    sim = netsim.load(REPO / "configs" / "experiment2.yaml",
                      [*overrides, f"run.kernels={kernels}", f"run.threads={threads}"])
    build = time.perf_counter() - t0
    spent = _time_units(sim) if per_population else None
    every = int(sim.experiment.config["input"]["every"])
    times, cpu = [], []
    for f in range(sim.stimulus.n_frames):
        if spent is not None and f == 2:  # frames 3..9: every stage votes
            spent.clear()
        t0, c0 = time.perf_counter(), time.process_time()
        sim.step(every)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    x, v = sim.stimulus.positions[-1], sim.stimulus.velocities[-1]
    # Score the network's answer (as netsim.paper.experiments.run_rigid does).
    frame = snapshot(sim, sim.stimulus.n_frames - 1)
    err = motion_errors(frame, sim.stimulus)
    return {"kernels": kernels, "threads": sim.threads, "build_s": build, "frames_s": times,
            "s_per_frame": float(np.median(times[2:])),  # frames 3..9: every stage votes
            # the fastest of those frames: the statistic least squares is timed by (best of)
            "best_frame_s": float(np.min(times[2:])),
            # CPU seconds of the process (all its threads): less moved by other jobs
            "cpu_per_frame": float(np.median(cpu[2:])),
            "x": x, "v": v,
            "units_cpu_per_frame": None if spent is None else {
                k: v / (len(times) - 2) for k, v in sorted(spent.items(), key=lambda kv: -kv[1])},
            "errors": {k: err[k] for k in ("omega_deg", "magnitude_rel", "v_T_rel",
                                           "precision", "recall")}}


def main(argv=None) -> int:
    from netsim.kernels import numba_available
    from netsim.rigid.baselines import least_squares_motion

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--records", type=int, default=100_000)
    p.add_argument("--repeats", type=int, default=5, help="best of this many lstsq runs")
    p.add_argument("--kernels", default="numba,numpy" if numba_available() else "numpy",
                   help="comma-separated kernels to time the network with (default: numba "
                        "and numpy when numba is installed)")
    p.add_argument("--threads", default="0",
                   help="comma-separated run.threads to time the network with (0: one per "
                        "core, the default; 1: the populations of a step one after another)")
    p.add_argument("--per-population", action="store_true",
                   help="also print each population's unit-function CPU ms per frame")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)

    info = machine()
    print_machine(info)
    n_body = args.records // 2
    n = 2 * n_body
    overrides = [f"stimulus.n_points={n_body}", "stimulus.noise_ratio=1.0",
                 f"populations.members.axis.bins={n}",
                 f"populations.members.axis.range=[0, {n - 1}]"]
    runs = [run_network(overrides, k.strip(), int(t), args.per_population)
            for k in args.kernels.split(",")
            if k.strip() for t in args.threads.split(",") if t.strip()]
    x, v = runs[0]["x"], runs[0]["v"]
    lstsq = best_of(lambda: least_squares_motion(x, v), args.repeats)
    rows = [{"what": f"network ({r['kernels']}, {r['threads']} threads), one frame",
             "records": n,
             "seconds": r["s_per_frame"], "ratio": r["s_per_frame"] / lstsq} for r in runs]
    rows += [{"what": f"  the same ({r['threads']} threads), its fastest frame of 3..9",
              "records": n, "seconds": r["best_frame_s"],
              "ratio": r["best_frame_s"] / lstsq} for r in runs]
    rows.append({"what": "lstsq (4.6), one frame, best of --repeats", "records": n,
                 "seconds": lstsq, "ratio": 1.0})
    print()
    table(rows, [("what", "method", ""), ("records", "records", "d"),
                 ("seconds", "s/frame", ".4f"), ("ratio", "x lstsq", ".1f")])
    for r in runs:
        err = r["errors"]
        print(f"\n{r['kernels']}, {r['threads']} threads: build {r['build_s']:.2f} s; frames (s): "
              + ", ".join(f"{s:.2f}" for s in r["frames_s"])
              + f"; CPU s/frame (all threads, median of frames 3..9) {r['cpu_per_frame']:.4f}")
        print(f"  network estimate: omega {err['omega_deg']:.4f} deg, |Omega| "
              f"{100 * err['magnitude_rel']:+.3f} %, v_T {100 * err['v_T_rel']:.3f} % of RMS "
              f"speed, precision {err['precision']:.4f}, recall {err['recall']:.4f}")
        if r["units_cpu_per_frame"] is not None:
            print("  unit functions, CPU ms a frame (frames 3..9): " + ", ".join(
                f"{k} {1e3 * s:.1f}" for k, s in r["units_cpu_per_frame"].items() if s > 5e-4))
    for r in runs:
        ratio = r["s_per_frame"] / lstsq
        print(f"goal ({r['kernels']}, {r['threads']} threads): network <= {GOAL:g}x least "
              f"squares per frame: {ratio:.1f}x ({'met' if ratio <= GOAL else 'NOT met'}; the "
              f"median frame against the best least squares; fastest frame "
              f"{r['best_frame_s'] / lstsq:.1f}x)")
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.json:
        write_json(args.json, {"machine": info, "records": n, "lstsq_s": lstsq, "runs": [
            {k: val for k, val in r.items() if k not in ("x", "v")} | {
                "ratio": r["s_per_frame"] / lstsq} for r in runs]})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
