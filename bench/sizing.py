"""What a shipped config costs to load, size, build and run here against another netsim tree
(issue 11: "sizing from the data costs at most 1.5x today's time on the shipped configs").

For each config, one worker process per tree (each importing its own tree, so the imports
are paid once and not timed) times ``netsim.load(config)`` (read and check the YAML, size
the spaces from the stimulus, make the stimulus, build the network) and ``sim.run(steps)``
(the config's ``run.steps``); the two workers are asked in turn, best of ``--repeats``, so
both trees see the same load.  ``--against`` names the other tree: a checkout of the
commit before spaces were sized from the data is made with

    git archive fe90f53^ | tar -x -C /tmp/before        # then --against /tmp/before

Run: python bench/sizing.py --against DIR [--configs foe_points foe_plane ...] [--repeats 7]
     [--cpu]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, machine, print_machine, write_json  # noqa: E402

WORKER = r"""
import json, sys, time
import netsim
CPU = sys.argv[1] == "cpu"
for line in sys.stdin:
    config = line.strip()
    clock = time.process_time if CPU else time.perf_counter
    t0 = clock()
    sim = netsim.load(config)
    t1 = clock()
    sim.run(sim.experiment.config["run"]["steps"])
    t2 = clock()
    print(json.dumps({"load": t1 - t0, "run": t2 - t1}), flush=True)
"""

DEFAULT = ["foe_points", "foe_plane", "foe_motorcycle", "tta_plane", "experiment1",
           "hs_sinusoid1", "hs_camera_translate"]


def worker(tree: Path, cpu: bool) -> subprocess.Popen:
    """A process that imports ``tree``'s netsim and times the configs it is sent (CPU
    seconds of the process with ``cpu``, one thread: robust to other jobs' load)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "NETSIM_PROGRESS": "0"}
    if cpu:
        env["NETSIM_THREADS"] = "1"
    return subprocess.Popen([sys.executable, "-c", WORKER, "cpu" if cpu else "wall"],
                            cwd=tree, env=env, text=True,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE)


def ask(proc: subprocess.Popen, config: str) -> dict:
    proc.stdin.write(config + "\n")
    proc.stdin.flush()
    line = proc.stdout.readline()
    if not line:
        raise SystemExit(f"the worker died on {config}")
    return json.loads(line)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--against", required=True, type=Path, metavar="DIR",
                   help="the other netsim tree (e.g. the commit before data-sized spaces)")
    p.add_argument("--configs", nargs="+", default=DEFAULT)
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--cpu", action="store_true",
                   help="time CPU seconds (one thread) instead of wall seconds")
    p.add_argument("--json", default=None, metavar="FILE")
    args = p.parse_args(argv)
    info = machine()
    print_machine(info)
    trees = {"this": REPO, "against": args.against.resolve()}
    procs = {k: worker(t, args.cpu) for k, t in trees.items()}
    print(f"{'CPU' if args.cpu else 'wall'} milliseconds, best of {args.repeats}")
    rows = []
    try:
        for name in args.configs:
            config = f"configs/{name}.yaml"
            if not (trees["against"] / config).is_file():
                print(f"{name}: not in {trees['against']}; skipped")
                continue
            best = {k: {"load": float("inf"), "run": float("inf"), "total": float("inf")}
                    for k in procs}
            for k in procs:  # warm-up: compiles, caches
                ask(procs[k], config)
            for _ in range(args.repeats):
                for k, proc in procs.items():
                    t = ask(proc, config)
                    b = best[k]
                    b["load"] = min(b["load"], t["load"])
                    b["run"] = min(b["run"], t["run"])
                    b["total"] = min(b["total"], t["load"] + t["run"])
            rows.append({"config": name, **{f"{k}_{m}": v for k in best
                                            for m, v in best[k].items()},
                         "ratio": best["this"]["total"] / best["against"]["total"]})
            r = rows[-1]
            print(f"{name:22s} this {r['this_total'] * 1e3:8.1f} ms (load "
                  f"{r['this_load'] * 1e3:7.1f}, run {r['this_run'] * 1e3:7.1f})   against "
                  f"{r['against_total'] * 1e3:8.1f} ms (load {r['against_load'] * 1e3:7.1f}, "
                  f"run {r['against_run'] * 1e3:7.1f})   ratio {r['ratio']:.2f}", flush=True)
    finally:
        for proc in procs.values():
            proc.stdin.close()
            proc.wait()
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    worst = max(rows, key=lambda r: r["ratio"]) if rows else None
    if worst:
        print(f"largest ratio {worst['ratio']:.2f} ({worst['config']}; goal <= 1.5)")
    if args.json:
        write_json(args.json, {"machine": info, "against": str(trees["against"]),
                               "rows": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
