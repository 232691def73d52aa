"""How one step scales with size: Horn-Schunck, constraint links, the rigid network, memory.

Times one step of each of the three heavy kinds of network against its size, under each
kernel (numba when installed, and the numpy reference), on log-log axes with the
bandwidth bound drawn, and writes the calibration table that ``netsim validate`` uses to
estimate a network's time per step (``netsim/kernels/costs.json``):

* Horn-Schunck (``configs/hs_sinusoid1.yaml``, float32): ms per relaxation iteration
  from 64^2 to 1024^2 pixels (2048^2 with ``--big``); the bound is 9 arrays x 4 B per
  pixel (u, v read and written, f_x, f_y, f_t, f_x/D, f_y/D read) at the measured copy
  bandwidth (:func:`_common.bandwidth`).
* constraint links: ``line_through_point`` (the line transform, 180 angles) from 10^3
  to 10^7 votes (random edge pixels of a 256^2 image, then of larger images); the bound
  is 16 B per vote (one 8-byte accumulator bin read and written).
* the rigid network (``configs/experiment2.yaml``, half noise vectors): seconds per input
  frame (the 4th frame, when every stage votes) from 10^3 to 10^5 records (10^6 with
  ``--big``), beside least squares of (4.6) on the same records.
* memory per unit: bytes numpy allocated while building and stepping (tracemalloc's
  peak), divided by the network's units.

Run from the repository root (a few minutes; ``--big`` adds the largest sizes):

    python bench/scaling.py                     # table, plots in docs/performance/, JSON
    python bench/scaling.py --quick             # smallest sizes only (a smoke run)
    python bench/scaling.py --calibrate         # also rewrite netsim/kernels/costs.json
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from _common import REPO, bandwidth, best_of, machine, print_machine, table, write_json

COSTS = REPO / "netsim" / "kernels" / "costs.json"
PLOTS = REPO / "docs" / "performance"


def kernels() -> list[str]:
    from netsim.kernels import numba_available

    return ["numba", "numpy"] if numba_available() else ["numpy"]


def _peak(fn):
    """(result of fn(), peak bytes numpy allocated during it)."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    try:
        out = fn()
        return out, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def hs_rows(sizes: list[int], repeats: int) -> list[dict]:
    import netsim

    rows = []
    for size in sizes:
        for k in kernels():
            def load(size=size, k=k):
                s = netsim.load(REPO / "configs/hs_sinusoid1.yaml",
                                [f"stimulus.shape=[{size}, {size}]", "dtype=float32",
                                 "probes=[]", f"run.kernels={k}"])
                s.step(3)  # derivatives, the first relaxations (compiles the kernel)
                return s

            if size == sizes[0]:
                load()  # compiles: numba's allocations are not the network's
            sim, peak = _peak(load)
            n = max(2, 20 * 256 * 256 // (size * size))
            sec = best_of(lambda sim=sim, n=n: sim.step(n), repeats) / n
            rows.append({"what": "horn_schunck", "kernels": k, "size": size * size,
                         "seconds": sec, "per_item_ns": 1e9 * sec / (size * size),
                         "bytes_per_unit": peak / sim.model.n_units})
    return rows


def _line_family(shape, n_pixels, kernel, rng):
    from netsim.builder.builder import build
    from netsim.spec.network import network_from_data

    d = int(np.ceil(np.hypot(*shape)))
    spec = network_from_data({"name": "lines", "retina": list(shape), "populations": {
        "edges": {"kind": "retinotopic", "fields": ["edge"]},
        "lines": {"kind": "parameter", "axes": [
            {"name": "r", "range": [-d, d], "bins": 2 * d + 1},
            {"name": "theta", "range": [-np.pi / 2, np.pi / 2 - np.pi / 180], "bins": 180}],
            "unit": {"function": "accumulator", "normalise": False},
            "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "edges", "to": "lines.votes",
                            "relation": "line_through_point", "weight": "edge",
                            "params": {"sampling": "bins"}}}})
    model = build(spec, kernels=kernel)
    image = np.zeros(shape)
    image.flat[rng.choice(image.size, n_pixels, replace=False)] = 1.0
    model.populations["edges"].state[0] = image
    return model.links["votes"]


def vote_rows(votes: list[int], repeats: int) -> list[dict]:
    rows = []
    for n_votes in votes:
        n_pixels = max(1, n_votes // 180)
        side = max(256, int(np.ceil(np.sqrt(4 * n_pixels))))
        for k in kernels():
            fam = _line_family((side, side), n_pixels, k, np.random.default_rng(0))
            fam.votes()  # compile
            sec = best_of(fam.votes, repeats)
            rows.append({"what": "constraint", "kernels": k, "size": fam.last_votes,
                         "seconds": sec, "per_item_ns": 1e9 * sec / fam.last_votes})
    return rows


def rigid_rows(records: list[int], repeats: int) -> list[dict]:
    import netsim
    from netsim.rigid.baselines import least_squares_motion

    rows = []
    for n in records:
        n_body = n // 2
        over = [f"stimulus.n_points={n_body}", "stimulus.noise_ratio=1.0",
                "stimulus.n_frames=4", f"populations.members.axis.bins={2 * n_body}",
                f"populations.members.axis.range=[0, {2 * n_body - 1}]", "probes=[]"]
        for k in kernels():
            def load(over=over, k=k):
                s = netsim.load(REPO / "configs/experiment2.yaml", [*over, f"run.kernels={k}"])
                s.step(18)  # three frames: from the fourth on every stage votes
                return s

            if n == records[0]:
                load()  # compiles: numba's allocations are not the network's
            sim, peak = _peak(load)
            t0 = time.perf_counter()
            sim.step(6)
            sec = time.perf_counter() - t0
            rows.append({"what": "rigid", "kernels": k, "size": 2 * n_body, "seconds": sec,
                         "per_item_ns": 1e9 * sec / (2 * n_body),
                         "bytes_per_unit": peak / sim.model.n_units})
        x, v = sim.stimulus.positions[-1], sim.stimulus.velocities[-1]
        sec = best_of(lambda x=x, v=v: least_squares_motion(x, v), repeats)
        rows.append({"what": "rigid", "kernels": "lstsq (4.6)", "size": 2 * n_body,
                     "seconds": sec, "per_item_ns": 1e9 * sec / (2 * n_body)})
    return rows


def plot(rows: list[dict], bw: dict, info: dict, folder: Path) -> list[Path]:
    """Log-log plots of seconds against size per benchmark, the bounds drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from netsim.atomic import save_figure

    folder.mkdir(parents=True, exist_ok=True)
    gbs = max(bw.values()) * 1e9
    bounds = {"horn_schunck": (36.0, "bandwidth bound, 9 arrays x 4 B per pixel"),
              "constraint": (16.0, "bandwidth bound, 16 B per vote")}
    labels = {"horn_schunck": ("pixels", "seconds per iteration", "Horn-Schunck, float32"),
              "constraint": ("votes", "seconds per call", "constraint link (line transform)"),
              "rigid": ("records", "seconds per frame", "rigid network (Experiment 2)")}
    out = []
    for what, (xl, yl, title) in labels.items():
        sel = [r for r in rows if r["what"] == what]
        if not sel:
            continue
        fig, ax = plt.subplots(figsize=(5.5, 4))
        for k in dict.fromkeys(r["kernels"] for r in sel):
            pts = sorted((r["size"], r["seconds"]) for r in sel if r["kernels"] == k)
            ax.loglog(*zip(*pts), "o-", label=k)
        if what in bounds:
            b, text = bounds[what]
            xs = np.array(sorted({r["size"] for r in sel}), float)
            ax.loglog(xs, b * xs / gbs, "k--", label=f"{text} ({gbs / 1e9:.0f} GB/s)")
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.text(0.01, 0.01, f"{info['cpu']}, {info['cores_usable']} cores, load "
                 f"{info.get('load_average', '?')}", fontsize=6)
        fig.tight_layout()
        out.append(save_figure(fig, folder / f"scaling_{what}.png", dpi=110))
        plt.close(fig)
    return out


def calibration(rows: list[dict], bw: dict, info: dict) -> dict:
    """The per-kernel costs ``netsim validate`` reads: the largest size's ns per item."""
    def largest(what, k):
        sel = [r for r in rows if r["what"] == what and r["kernels"] == k]
        return max(sel, key=lambda r: r["size"])["per_item_ns"] if sel else None

    return {"made_by": "python bench/scaling.py --calibrate",
            "date": time.strftime("%Y-%m-%d"),
            "machine": {k: info[k] for k in ("cpu", "cores_usable", "numpy", "load_average")
                        if k in info},
            "copy_bandwidth_GBps": max(bw.values()),
            "horn_schunck_ns_per_pixel_float32": {k: largest("horn_schunck", k)
                                                  for k in kernels()},
            "constraint_ns_per_vote": {k: largest("constraint", k) for k in kernels()}}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--big", action="store_true",
                   help="add Horn-Schunck 2048^2 and the rigid network at 10^6 records")
    p.add_argument("--quick", action="store_true", help="the smallest sizes only")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--calibrate", action="store_true",
                   help=f"rewrite {COSTS.relative_to(REPO)} from these numbers")
    p.add_argument("--json", default=None, help="also write every row as JSON")
    p.add_argument("--plots", default=str(PLOTS), help="folder for the PNG plots")
    args = p.parse_args(argv)

    info = machine()
    print_machine(info)
    bw = bandwidth()
    print("     bandwidth: " + ", ".join(f"{k} {v:.1f} GB/s" for k, v in bw.items()))
    hs = [64, 128] if args.quick else [64, 128, 256, 512, 1024] + ([2048] if args.big else [])
    votes = [10**3, 10**4] if args.quick else [10**3, 10**4, 10**5, 10**6, 10**7]
    recs = [1000] if args.quick else [1000, 10_000, 100_000] + ([1_000_000] if args.big else [])
    t0 = time.perf_counter()
    rows = hs_rows(hs, args.repeats) + vote_rows(votes, args.repeats) + \
        rigid_rows(recs, args.repeats)
    print()
    table(rows, [("what", "benchmark", ""), ("kernels", "kernels", ""), ("size", "size", "d"),
                 ("seconds", "seconds", ".3g"), ("per_item_ns", "ns per item", ".3g"),
                 ("bytes_per_unit", "bytes/unit", ".1f")])
    print("\nitems: pixels (Horn-Schunck, one iteration), votes (constraint link, one call), "
          "records (rigid network, one frame); bytes/unit: tracemalloc peak while "
          "building and stepping / units")
    for path in plot(rows, bw, info, Path(args.plots)):
        print(f"wrote {path}")
    if args.calibrate:
        from netsim.atomic import write_text

        write_text(COSTS, json.dumps(calibration(rows, bw, info), indent=2) + "\n")
        print(f"wrote {COSTS}")
    if args.json:
        write_json(args.json, {"machine": info, "bandwidth_GBps": bw, "rows": rows})
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"total {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
