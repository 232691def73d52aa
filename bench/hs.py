"""Speed of the Horn-Schunck network: milliseconds per relaxation iteration.

One iteration is the synchronous (Jacobi) update of Ballard & Kimball (2.16)-(2.17),
``u <- u_ave - f_x P / D``, ``v <- v_ave - f_y P / D``, ``P = f_x u_ave + f_y v_ave + f_t``,
``D = lambda^2 + f_x^2 + f_y^2``, with Horn & Schunck's 1/6 (edge), 1/12 (diagonal)
neighbour average.  Measured, in one run, on the same derivatives and lambda:

(a) ``netsim``: :meth:`netsim.Simulator.step` on ``networks/horn_schunck.yaml`` (loaded
    through a ``configs/hs_*.yaml`` config with ``dtype`` overridden) after the derivative
    step and the first relaxation step, so only relaxation iterations are timed, with
    ``run.kernels=numba`` (the fused kernel, :mod:`netsim.kernels.relax`; checked bit for
    bit against the numpy path first) and ``run.kernels=numpy``;
(b) ``hand 2-D``: plain numpy written for this one problem: shifted 2-D slices of a
    zero-padded array, preallocated buffers, f_x/D and f_y/D and the border weights
    precomputed (:class:`HandSlices2D`);
(b') ``hand flat``: the same arithmetic on a zero-padded array viewed flat, so that every
    shift is a contiguous 1-D slice (:class:`HandFlat`), the fastest plain-numpy kernel
    found;
(c) ``pyoptflow``: :func:`pyoptflow.HornSchunck`, whose derivatives are computed before
    its loop: its per-iteration time is ``(T(Niter=N+1) - T(Niter=1)) / N``, each ``T``
    a best-of-repeats wall time.  pyoptflow casts its inputs to float32 whatever they are,
    so its numbers are float32 in both sections.

All hand kernels use the network's border rule: the average is over the neighbours that
exist, with the weights renormalised (``netsim/builder/links/stencil.py``).  Before timing,
both hand kernels are started from the network's state and compared with it after a few
iterations (the ``check`` column: the largest difference relative to the largest |u|, |v|).

Times are best-of-``--repeats`` wall clock (``time.perf_counter``) of ``--iters``
iterations; netsim and the hand kernels are timed alternately.  Run from the repository:

    python bench/hs.py                      # 256 and 1024, float32 then float64
    python bench/hs.py --sizes 256 --dtypes float32 --json /tmp/hs.json
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np
from _common import REPO, bandwidth, best_of, interleaved, machine, print_machine, table, write_json

import netsim

#: Goals (issue 14), float32: the numpy path within this factor of the best
#: hand-written numpy kernel ...
GOAL_HAND = 1.3
#: ... the network (numba, fused kernel) at least this many times faster than pyoptflow
#: at 256 x 256 ...
GOAL_PYOPTFLOW = 30.0
#: ... and at most this many ms per iteration at these sizes.
GOAL_MS = {256: 0.15, 1024: 3.0}
#: Bytes streamed per pixel and iteration by one fused pass: u, v read and written,
#: f_x, f_y, f_t, f_x/D, f_y/D read (9 arrays; the issue's bound counts 8).
ARRAYS_PER_PIXEL = 9

CONFIGS = {"camera": "configs/hs_camera_translate.yaml", "sinusoid": "configs/hs_sinusoid1.yaml"}


def neighbour_weights(shape: tuple[int, int]) -> np.ndarray:
    """``1 / (2 n_edge + n_diag)`` at every pixel: with the sum ``2 S_edge + S_diag`` it
    gives the 1/6, 1/12 average renormalised over the neighbours that exist.

    Examples
    --------
    >>> (1 / neighbour_weights((3, 3))).round().astype(int).tolist()  # 12 inside
    [[5, 8, 5], [8, 12, 8], [5, 8, 5]]
    """
    one = np.zeros((shape[0] + 2, shape[1] + 2))
    one[1:-1, 1:-1] = 1.0
    edge = one[:-2, 1:-1] + one[2:, 1:-1] + one[1:-1, :-2] + one[1:-1, 2:]
    diag = one[:-2, :-2] + one[:-2, 2:] + one[2:, :-2] + one[2:, 2:]
    return 1.0 / (2.0 * edge + diag)


class HandSlices2D:
    """Horn-Schunck relaxation in plain numpy with 2-D shifted slices.

    ``u`` and ``v`` live in two zero-padded (2, H+2, W+2) buffers (Jacobi: read one,
    write the other's interior).  Per iteration: ``a = 2 (edge sum) + (diagonal sum)`` by
    eight shifted slices, ``a *= 1 / (12 (weights present))``, then the update.

    Parameters
    ----------
    fx, fy, ft : ndarray (H, W)
        Brightness derivatives.
    lam : float
        lambda of (2.13).
    dtype : numpy dtype
    uv : ndarray (2, H, W), optional
        Starting flow; default zero.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.ones((4, 5))
    >>> hs = HandSlices2D(g, 0 * g, -g, 1.0, np.float64)  # f_x = 1, f_t = -1: u -> 1
    >>> hs.run(200)
    >>> bool(np.allclose(hs.uv[0], 1.0, atol=1e-6)), bool(np.allclose(hs.uv[1], 0.0))
    (True, True)
    """

    def __init__(self, fx, fy, ft, lam, dtype, uv=None) -> None:
        fx, fy, ft = (np.asarray(a, dtype) for a in (fx, fy, ft))
        H, W = fx.shape
        d = lam * lam + fx * fx + fy * fy
        self.fx, self.fy, self.ft = fx, fy, ft
        self.cx, self.cy = fx / d, fy / d
        self.c = neighbour_weights((H, W)).astype(dtype)
        self.buf = [np.zeros((2, H + 2, W + 2), dtype), np.zeros((2, H + 2, W + 2), dtype)]
        if uv is not None:
            self.buf[0][:, 1:-1, 1:-1] = uv
        self.a = np.empty((2, H, W), dtype)
        self.p = np.empty((H, W), dtype)

    @property
    def uv(self) -> np.ndarray:
        return self.buf[0][:, 1:-1, 1:-1].copy()

    def run(self, n: int) -> None:
        fx, fy, ft, cx, cy, c, a, p = (self.fx, self.fy, self.ft, self.cx, self.cy, self.c,
                                       self.a, self.p)
        for _ in range(n):
            x, out = self.buf
            u, v = out[0, 1:-1, 1:-1], out[1, 1:-1, 1:-1]  # also the temporaries
            np.copyto(a, x[:, :-2, 1:-1])
            a += x[:, 2:, 1:-1]
            a += x[:, 1:-1, :-2]
            a += x[:, 1:-1, 2:]
            a += a
            a += x[:, :-2, :-2]
            a += x[:, :-2, 2:]
            a += x[:, 2:, :-2]
            a += x[:, 2:, 2:]
            a *= c
            ua, va = a
            np.multiply(fx, ua, out=p)
            np.multiply(fy, va, out=v)
            p += v
            p += ft
            np.multiply(cx, p, out=u)
            np.subtract(ua, u, out=u)
            np.multiply(cy, p, out=v)
            np.subtract(va, v, out=v)
            self.buf.reverse()


class HandFlat:
    """Horn-Schunck relaxation in plain numpy on a flat zero-padded layout.

    The (H+2, W+2) zero-padded image is stored flat (plus one guard element at each end),
    so the neighbour at (dr, dc) is the contiguous slice shifted by ``dr (W+2) + dc``:
    numpy's fastest loop.  The update is computed over whole padded rows; the pad columns
    stay zero because the averaging weight and f_x/D, f_y/D are zero there.  Same
    parameters as :class:`HandSlices2D`.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> fx, fy, ft = rng.standard_normal((3, 6, 7))
    >>> a, b = HandFlat(fx, fy, ft, 0.5, np.float64), HandSlices2D(fx, fy, ft, 0.5, np.float64)
    >>> a.run(7); b.run(7)
    >>> bool(np.allclose(a.uv, b.uv, rtol=0, atol=1e-12))
    True
    """

    def __init__(self, fx, fy, ft, lam, dtype, uv=None) -> None:
        fx, fy, ft = (np.asarray(a, dtype) for a in (fx, fy, ft))
        H, W = fx.shape
        self.H, self.W, self.W2 = H, W, W + 2
        self.L = H * self.W2  # the rows 1..H of the padded image, pad columns included
        self.b0 = 1 + self.W2  # flat index of padded pixel (1, 0)
        d = lam * lam + fx * fx + fy * fy

        def rows(z):  # (H, W) -> (H * (W + 2),) with zero pad columns
            o = np.zeros((H, self.W2), dtype)
            o[:, 1:-1] = z
            return o.reshape(-1)

        self.fx, self.fy, self.ft = rows(fx), rows(fy), rows(ft)
        self.cx, self.cy = rows(fx / d), rows(fy / d)
        self.c = rows(neighbour_weights((H, W)))
        n = (H + 2) * self.W2 + 2
        self.buf = [np.zeros((2, n), dtype), np.zeros((2, n), dtype)]
        if uv is not None:
            self._image(self.buf[0])[...] = uv
        self.a = np.empty((2, self.L), dtype)
        self.p = np.empty(self.L, dtype)
        L, W2, b0 = self.L, self.W2, self.b0
        self._edge = [slice(b0 + s, b0 + s + L) for s in (-W2, W2, -1, 1)]
        self._diag = [slice(b0 + s, b0 + s + L) for s in (-W2 - 1, -W2 + 1, W2 - 1, W2 + 1)]
        self._rows = slice(b0, b0 + L)

    def _image(self, buf: np.ndarray) -> np.ndarray:
        return buf[:, 1:-1].reshape(2, self.H + 2, self.W2)[:, 1:-1, 1:-1]

    @property
    def uv(self) -> np.ndarray:
        return self._image(self.buf[0]).copy()

    def run(self, n: int) -> None:
        fx, fy, ft, cx, cy, c, a, p = (self.fx, self.fy, self.ft, self.cx, self.cy, self.c,
                                       self.a, self.p)
        (e0, e1, e2, e3), diag, rows = self._edge, self._diag, self._rows
        for _ in range(n):
            x, out = self.buf
            u, v = out[0, rows], out[1, rows]  # also the temporaries
            np.add(x[:, e0], x[:, e1], out=a)
            a += x[:, e2]
            a += x[:, e3]
            a += a
            for s in diag:
                a += x[:, s]
            a *= c
            ua, va = a
            np.multiply(fx, ua, out=p)
            np.multiply(fy, va, out=v)
            p += v
            p += ft
            np.multiply(cx, p, out=u)
            np.subtract(ua, u, out=u)
            np.multiply(cy, p, out=v)
            np.subtract(va, v, out=v)
            self.buf.reverse()


def load_network(size: int, dtype: str, stimulus: str, kernels: str = "numpy"
                 ) -> netsim.Simulator:
    """The Horn-Schunck network on a ``size`` x ``size`` stimulus, at ``dtype``."""
    over = [f"dtype={dtype}", "probes=[]", f"run.kernels={kernels}"]
    if stimulus == "camera":
        over.append(f"stimulus.size={size}")
    else:
        over.append(f"stimulus.shape=[{size}, {size}]")
    return netsim.load(REPO / CONFIGS[stimulus], over)


def bench_one(size: int, dtype: str, stimulus: str, iters: int, pyo_iters: int,
              repeats: int, with_pyoptflow: bool, bw: dict) -> dict:
    """All measurements for one image size and dtype; times in ms per iteration."""
    from netsim.kernels import numba_available

    sim = load_network(size, dtype, stimulus)
    sim.step(2)  # derivatives, then the first relaxation (fills the f_x/D cache)
    fast = None
    if numba_available():
        fast = load_network(size, dtype, stimulus, "numba")
        fast.step(2 + 5)  # compiled on its first relaxation; compared after 5 more
    grad = sim.model.populations["gradient"]
    flow = sim.model.populations["flow"]
    lam = float(flow.params["lambda"])
    fx, fy, ft = (grad.state[grad.index[f]] for f in ("fx", "fy", "ft"))
    uv0 = np.stack([flow.state[flow.index["u"]], flow.state[flow.index["v"]]])
    kernels = {"hand2d": HandSlices2D(fx, fy, ft, lam, flow.dtype, uv0),
               "handflat": HandFlat(fx, fy, ft, lam, flow.dtype, uv0)}
    # Correctness first: same start, a few iterations, same result.
    k_check = 5
    sim.step(k_check)
    ref = np.stack([sim["flow"].field("u"), sim["flow"].field("v")]).astype(np.float64)
    scale = max(float(np.abs(ref).max()), 1e-30)
    row = {"size": size, "dtype": dtype, "stimulus": stimulus, "iters": iters,
           "lambda": lam}
    for name, k in kernels.items():
        k.run(k_check)
        row[f"check_{name}"] = float(np.abs(k.uv - ref).max()) / scale
    tiny = np.finfo(flow.dtype).tiny
    row["subnormals"] = int(np.count_nonzero((np.abs(ref) < tiny) & (ref != 0)))
    timed = {"netsim": lambda: sim.step(iters)}
    if fast is not None:
        row["numba_bits_equal"] = bool(
            fast.model.populations["flow"].state.tobytes()
            == sim.model.populations["flow"].state.tobytes())
        timed["numba"] = lambda: fast.step(iters)
    timed.update({"hand2d": lambda: kernels["hand2d"].run(iters),
                  "handflat": lambda: kernels["handflat"].run(iters)})
    best = interleaved(timed, repeats)
    for name, seconds in best.items():
        row[f"{name}_ms"] = 1e3 * seconds / iters
    nbytes = ARRAYS_PER_PIXEL * np.dtype(dtype).itemsize * size * size
    gbs = max(bw.values())  # the better of one core and all cores
    row["bound_ms"] = 1e3 * nbytes / (gbs * 1e9)
    if fast is not None:
        row["numba_over_bound"] = row["numba_ms"] / row["bound_ms"]
    if with_pyoptflow:
        import pyoptflow

        seq = sim.stimulus
        im1, im2 = seq.frames[0].astype(dtype), seq.frames[1].astype(dtype)
        reps = max(2, min(repeats, 3))
        t1 = best_of(lambda: pyoptflow.HornSchunck(im1, im2, alpha=lam, Niter=1), reps)
        tn = best_of(lambda: pyoptflow.HornSchunck(im1, im2, alpha=lam, Niter=pyo_iters + 1),
                     reps)
        row["pyoptflow_ms"] = 1e3 * (tn - t1) / pyo_iters
        row["pyoptflow_iters"] = pyo_iters
        row["pyoptflow_over_netsim"] = row["pyoptflow_ms"] / row["netsim_ms"]
        if fast is not None:
            row["pyoptflow_over_numba"] = row["pyoptflow_ms"] / row["numba_ms"]
    row["netsim_over_hand2d"] = row["netsim_ms"] / row["hand2d_ms"]
    row["netsim_over_handflat"] = row["netsim_ms"] / row["handflat_ms"]
    return row


COLUMNS = [("size", "size", "d"), ("stimulus", "stimulus", ""), ("iters", "N", "d"),
           ("numba_ms", "numba ms", ".3f"), ("netsim_ms", "numpy ms", ".3f"),
           ("hand2d_ms", "hand 2-D ms", ".3f"),
           ("handflat_ms", "hand flat ms", ".3f"), ("pyoptflow_ms", "pyoptflow ms", ".2f"),
           ("bound_ms", "bound ms", ".3f"), ("numba_over_bound", "numba/bound", ".2f"),
           ("netsim_over_handflat", "numpy/flat", ".2f"),
           ("pyoptflow_over_numba", "pyoptflow/numba", ".1f"),
           ("check_handflat", "check", ".1e")]


def auto_iters(size: int, base: int) -> int:
    """``base`` iterations at 256 x 256, fewer for larger images (at least 10).

    Examples
    --------
    >>> auto_iters(256, 100), auto_iters(1024, 100), auto_iters(64, 100)
    (100, 10, 1600)
    """
    return max(10, base * 256 * 256 // (size * size))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 1024],
                    help="square image sizes (default: 256 1024)")
    ap.add_argument("--dtypes", nargs="+", default=["float32", "float64"],
                    choices=["float32", "float64"], help="one table section per dtype")
    ap.add_argument("--stimulus", choices=["auto", "camera", "sinusoid"], default="auto",
                    help="auto: camera texture up to 512 px (its source size), else "
                         "Sinusoid 1")
    ap.add_argument("--iters", type=int, default=None,
                    help="iterations per timed block (default: 20 at 256, scaled by area, "
                         "at least 10)")
    ap.add_argument("--pyoptflow-iters", type=int, default=None,
                    help="N of pyoptflow's T(N+1) - T(1) (default: 20 at 256, scaled by area, "
                         "at least 10)")
    ap.add_argument("--repeats", type=int, default=20,
                    help="best of this many blocks (short blocks, many repeats: the least "
                         "disturbed block on a shared machine; default 20)")
    ap.add_argument("--no-pyoptflow", action="store_true", help="skip pyoptflow")
    ap.add_argument("--json", metavar="FILE", help="also write the numbers as JSON")
    args = ap.parse_args(argv)

    info = machine()
    print("Horn-Schunck relaxation, ms per iteration (best of "
          f"{args.repeats}; netsim and hand kernels interleaved)")
    print_machine(info)
    bw = bandwidth()
    info["bandwidth_GBps"] = bw
    print("     bandwidth: " + ", ".join(f"{k.replace('_', ' ')} {v:.1f} GB/s"
                                          for k, v in bw.items()) + " (copy, read + write)")
    results = []
    t_start = time.perf_counter()
    for dtype in args.dtypes:
        rows = []
        for size in args.sizes:
            stim = args.stimulus if args.stimulus != "auto" else (
                "camera" if size <= 512 else "sinusoid")
            iters = args.iters or auto_iters(size, 20)
            pyo = args.pyoptflow_iters or auto_iters(size, 20)
            rows.append(bench_one(size, dtype, stim, iters, pyo, args.repeats,
                                  not args.no_pyoptflow, bw))
        print(f"\n{dtype}" + ("  (pyoptflow always computes in float32)"
                             if dtype != "float32" and not args.no_pyoptflow else ""))
        table(rows, COLUMNS)
        results.extend(rows)
    print(f"\ncheck: max |hand - netsim| / max |uv| after 5 iterations from the same state "
          f"(hand 2-D: {max(r['check_hand2d'] for r in results):.1e}); "
          f"subnormal values in the flow: {sum(r['subnormals'] for r in results)}")
    if any("numba_bits_equal" in r for r in results):
        print("numba (fused) and numpy flow after 5 iterations equal bit for bit: "
              + ", ".join(f"{r['size']} {r['dtype']} {r['numba_bits_equal']}"
                          for r in results if "numba_bits_equal" in r))
    print(f"bound: {ARRAYS_PER_PIXEL} arrays x itemsize x pixels at the better copy "
          "bandwidth (one core or all)")

    def verdict(ok: bool) -> str:
        return "met" if ok else "NOT met"

    for r in results:
        if r["dtype"] != "float32":
            continue
        parts = [f"numpy/hand flat {r['netsim_over_handflat']:.2f} (<= {GOAL_HAND}: "
                 f"{verdict(r['netsim_over_handflat'] <= GOAL_HAND)})"]
        if "numba_ms" in r and r["size"] in GOAL_MS:
            g = GOAL_MS[r["size"]]
            parts.append(f"numba {r['numba_ms']:.3f} ms (<= {g}: {verdict(r['numba_ms'] <= g)})")
        if "pyoptflow_over_numba" in r and r["size"] == 256:
            parts.append(f"pyoptflow/numba {r['pyoptflow_over_numba']:.1f} (>= "
                         f"{GOAL_PYOPTFLOW:g}: "
                         f"{verdict(r['pyoptflow_over_numba'] >= GOAL_PYOPTFLOW)})")
        print(f"goal at {r['size']}, float32: " + "; ".join(parts))
    print(f"load average: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"total {time.perf_counter() - t_start:.1f} s")
    if args.json:
        write_json(args.json, {"benchmark": "hs", "command": [sys.executable] + sys.argv,
                               "machine": info, "goal": {"numpy_over_hand": GOAL_HAND,
                                                         "pyoptflow_over_numba":
                                                             GOAL_PYOPTFLOW,
                                                         "numba_ms": GOAL_MS},
                               "results": results})
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
