"""Benchmark the generic constraint link (netsim.builder.links.constraint).

1. The line transform through the generic ``line_through_point`` relation against
   ``skimage.transform.hough_line`` on the same 2,000 edge pixels (256 x 256 image, 180
   angles), with both kernels (``numba``, compiled, and ``numpy``, the reference;
   :mod:`netsim.kernels`): the accumulators are checked identical to hough_line's, then
   timed, alternating between the contenders so that a slow spell of a shared machine
   hits all alike; the ratios are printed (the issue's goal: <= 2x).
2. Votes per second for 10^6 flow vectors (a 1000 x 1000 radial flow field) into a
   256 x 256 focus-of-expansion space: the direct transform ``foe_from_flow`` (each
   vector votes along its line, 256 samples) and level 1 of ``networks/foe.yaml``
   (``flow_line``, one (r, theta) vote per vector), with each kernel.

Run: python bench/hough.py [--repeat 20]   (pip install '.[bench]' for numba)
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np
from skimage.transform import hough_line

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_of, interleaved, machine, print_machine  # noqa: E402  (this tree)

from netsim.builder.builder import build  # noqa: E402
from netsim.kernels import numba_available, threads  # noqa: E402
from netsim.spec.network import network_from_data  # noqa: E402

KERNELS = ("numba", "numpy") if numba_available() else ("numpy",)


def line_bench(repeat: int) -> None:
    rng = np.random.default_rng(0)
    image = np.zeros((256, 256), bool)
    image.flat[rng.choice(image.size, 2000, replace=False)] = True
    theta = np.linspace(-np.pi / 2, np.pi / 2, 180, endpoint=False)
    d = int(np.ceil(np.hypot(256, 256)))
    spec = network_from_data({"name": "bench", "retina": [256, 256], "populations": {
        "edges": {"kind": "retinotopic", "fields": ["edge"]},
        "lines": {"kind": "parameter", "axes": [
            {"name": "r", "range": [-d, d], "bins": 2 * d + 1},
            {"name": "theta", "range": [float(theta[0]), float(theta[-1])], "bins": 180}],
            "unit": {"function": "accumulator", "normalise": False},
            "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "edges", "to": "lines.votes",
                            "relation": "line_through_point", "weight": "edge",
                            "params": {"sampling": "bins"}}}})
    ref, _, _ = hough_line(image, theta)
    fns = {"hough_line": lambda: hough_line(image, theta)}
    for k in KERNELS:
        model = build(spec, kernels=k)
        model.populations["edges"].state[0] = image
        family = model.links["votes"]
        assert np.array_equal(family.votes(), ref), f"accumulators differ ({k})"
        fns[k] = family.votes
        if k == "numba" and threads() > 1:
            fns["numba, 1 thread"] = _one_thread(family.votes)
    floor = numpy_line_hough(image, theta, d)
    assert np.array_equal(floor(), ref), "hand-written numpy accumulator differs"
    fns["hand-written numpy"] = floor
    t = interleaved(fns, repeat, rounds=3)
    votes = 2000 * 180
    print(f"line transform, 2,000 edge pixels x 180 angles ({votes:,} votes), identical "
          f"accumulators (best of {repeat} x 3, interleaved):")
    labels = {"numba": f"constraint link, kernels: numba ({threads()} threads)",
              "numba, 1 thread": "constraint link, numba, 1 thread", "numpy":
              "constraint link, kernels: numpy", "hough_line": "skimage hough_line",
              "hand-written numpy": "hand-written numpy (fewest passes)"}
    for k, sec in t.items():
        print(f"  {labels[k]:<36}{1e3 * sec:8.3f} ms  ({votes / sec / 1e6:6.1f} M votes/s)"
              f"  {sec / t['hough_line']:5.2f}x hough_line")
    best = min(KERNELS, key=lambda k: t[k])
    ratio = t[best] / t['hough_line']
    print(f"  ratio constraint link ({best}) / hough_line: {ratio:.2f}x (goal <= 1.0x: "
          f"{'met' if ratio <= 1.0 else 'NOT met'}; threads {threads()}, load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())})"
          + ("" if "numba" in KERNELS else "  [numba not installed: pip install '.[bench]']"))


def _one_thread(fn):
    """``fn`` run with ``NETSIM_THREADS=1`` (the compiled scatter on one thread)."""
    def run():
        old = os.environ.get("NETSIM_THREADS")
        os.environ["NETSIM_THREADS"] = "1"
        try:
            return fn()
        finally:
            if old is None:
                del os.environ["NETSIM_THREADS"]
            else:
                os.environ["NETSIM_THREADS"] = old
    return run


def numpy_line_hough(image: np.ndarray, theta: np.ndarray, d: int):
    """The line transform as the fewest numpy passes that give hough_line's accumulator:
    r = x cos + y sin (two outer products), round half away from zero, one bincount.
    A yardstick for the generic link, not part of netsim."""
    y, x = np.nonzero(image)
    xf, yf = x.astype(np.float64), y.astype(np.float64)
    c, s = np.cos(theta), np.sin(theta)
    cols = np.arange(theta.size)
    size = (2 * d + 1) * theta.size

    def run():
        r = np.multiply.outer(xf, c)
        r += np.multiply.outer(yf, s)
        ri = np.trunc(r + np.copysign(0.5, r)).astype(np.intp)  # C round(): half away
        ri += d
        ri *= theta.size
        ri += cols
        return np.bincount(ri.ravel(), minlength=size).reshape(2 * d + 1, theta.size)

    return run


def foe_bench(repeat: int) -> None:
    n = 1000
    y, x = np.mgrid[0:n, 0:n].astype(np.float64)
    foe = (612.3, 401.7)
    u, v = 0.01 * (x - foe[0]), 0.01 * (y - foe[1])
    pops = {"flow": {"kind": "retinotopic", "fields": ["u", "v"]},
            "foe": {"kind": "parameter", "axes": [
                {"name": "foe_x", "range": [0.0, 999.0], "bins": 256},
                {"name": "foe_y", "range": [0.0, 999.0], "bins": 256}],
                "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}},
            "lines": {"kind": "parameter", "axes": [
                {"name": "r", "range": [-1415.0, 1415.0], "bins": 2831},
                {"name": "theta", "range": [-np.pi / 2, np.pi / 2 - np.pi / 256],
                 "bins": 256}],
                "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}}
    links = {"direct": {"kind": "constraint", "from": "flow", "fields": ["u", "v"],
                        "to": "foe.votes", "relation": "foe_from_flow"},
             "level1": {"kind": "constraint", "from": "flow", "fields": ["u", "v"],
                        "to": "lines.votes", "relation": "flow_line"}}
    for kernels in KERNELS:
        model = build(network_from_data({"name": "foe_bench", "retina": [n, n],
                                         "populations": pops, "links": links}),
                      kernels=kernels)
        fl = model.populations["flow"]
        fl.state[0], fl.state[1] = u, v
        for name, label in (("direct", "foe_from_flow into 256 x 256 (FOE space)"),
                            ("level1", "flow_line into 2831 x 256 (r, theta)")):
            family = model.links[name]
            h = family.votes()
            t = best_of(family.votes, max(1, repeat // 10))
            count = family.last_votes
            peak = np.unravel_index(int(np.argmax(h)), h.shape)
            print(f"10^6 flow vectors, {label}, kernels: {kernels}: {count:,} votes in "
                  f"{t:.3f} s = {count / t / 1e6:.1f} M votes/s "
                  f"({n * n / t / 1e6:.2f} M vectors/s); peak bin "
                  f"{tuple(int(i) for i in peak)}")
        cx = model.populations["foe"].axis_centres()
        h = model.links["direct"].votes()
        i, j = np.unravel_index(int(np.argmax(h)), h.shape)
        print(f"  (direct FOE peak at ({cx[0][i]:.1f}, {cx[1][j]:.1f}) px; true {foe}; bin "
              f"{cx[0][1] - cx[0][0]:.2f} px)")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeat", type=int, default=20, help="best of this many runs")
    args = p.parse_args(argv)
    print_machine(machine())
    line_bench(args.repeat)
    foe_bench(args.repeat)


if __name__ == "__main__":
    main()
