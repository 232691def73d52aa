"""Shared helpers of the benchmarks: the machine, best-of-N timing, a plain table.

Every benchmark prints :func:`machine` first, times with :func:`best_of` (wall clock by
``time.perf_counter``, the minimum over repeats: the least disturbed run on a shared
machine) and prints its numbers with :func:`table`.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
# A benchmark measures the tree it belongs to, not whichever netsim is installed (an
# editable install of another checkout would otherwise be imported: `python bench/x.py`
# puts bench/, not the tree, first on the path).  machine() prints the one imported.
if sys.path[:1] != [str(REPO)]:
    sys.path.insert(0, str(REPO))


def cpu_model() -> str:
    """The ``model name`` of the first processor in ``/proc/cpuinfo`` (else platform's)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas() -> str:
    """The BLAS numpy uses: threadpoolctl's view if it is installed, else numpy's build
    configuration."""
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        threadpool_info = None
    if threadpool_info is not None:
        infos = [i for i in threadpool_info() if i.get("user_api") == "blas"]
        if infos:
            return "; ".join(f"{i.get('internal_api')} {i.get('version')} "
                             f"({i.get('num_threads')} threads)" for i in infos)
    try:
        dep = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        return f"{dep.get('name')} {dep.get('version')} (numpy build config; no threadpoolctl)"
    except Exception:  # noqa: BLE001 - show_config's layout is not a stable API
        return "unknown"


def machine() -> dict[str, Any]:
    """What the numbers were measured on.

    Examples
    --------
    >>> m = machine()
    >>> all(k in m for k in ("cpu", "cores", "numpy", "blas", "python"))
    True
    """
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    out = {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": usable,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "blas": blas(),
        "platform": platform.platform(),
    }
    if hasattr(os, "getloadavg"):  # other jobs on a shared machine inflate the times
        out["load_average"] = " ".join(f"{v:.2f}" for v in os.getloadavg())
    for var in ("OPENBLAS_CORETYPE", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                "NETSIM_THREADS", "NETSIM_KERNELS"):
        if os.environ.get(var):
            out[var] = os.environ[var]
    mod = sys.modules.get("netsim")
    if mod is not None and getattr(mod, "__file__", None):  # the tree being measured
        out["netsim"] = str(Path(mod.__file__).resolve().parent)
    return out


def print_machine(info: dict[str, Any], file=None) -> None:
    """One ``key: value`` line per entry of :func:`machine`."""
    file = sys.stdout if file is None else file
    for k, v in info.items():
        print(f"{k:>14}: {v}", file=file)


def best_of(fn: Callable[[], object], repeats: int) -> float:
    """Minimum wall time in seconds of ``fn()`` over ``repeats`` calls.

    Examples
    --------
    >>> best_of(lambda: sum(range(10)), 3) >= 0.0
    True
    """
    best = float("inf")
    for _ in range(int(repeats)):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def interleaved(fns: dict[str, Callable[[], object]], repeats: int, rounds: int = 1
                ) -> dict[str, float]:
    """:func:`best_of` for several functions, alternating between them ``repeats`` times
    so that a slow spell of a shared machine affects all alike; minimum seconds each."""
    best = {k: float("inf") for k in fns}
    for _ in range(int(repeats)):
        for k, fn in fns.items():
            best[k] = min(best[k], best_of(fn, rounds))
    return best


def table(rows: Sequence[dict[str, Any]], columns: Sequence[tuple[str, str, str]],
          file=None) -> None:
    """Print ``rows`` as a fixed-width table; ``columns`` are ``(key, heading, format)``.

    Examples
    --------
    >>> table([{"a": 1.5, "b": "x"}], [("a", "A", ".2f"), ("b", "B", "")])
       A  B
    1.50  x
    """
    file = sys.stdout if file is None else file
    cells = [[format(r[k], fmt) if r.get(k) is not None else "-" for k, _, fmt in columns]
             for r in rows]
    widths = [max([len(h)] + [len(c[i]) for c in cells]) for i, (_, h, _) in
              enumerate(columns)]
    print("  ".join(h.rjust(w) for (_, h, _), w in zip(columns, widths)), file=file)
    for c in cells:
        print("  ".join(v.rjust(w) for v, w in zip(c, widths)), file=file)


def write_json(path: str | Path, data: dict[str, Any]) -> None:
    """Write ``data`` as indented JSON (atomically: a temporary file, then rename)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def bandwidth(mbytes: int = 256, repeats: int = 5) -> dict[str, float]:
    """Memory bandwidth in GB/s (bytes read + written per second), best of ``repeats``:
    ``one_core`` from ``numpy.copyto`` of a ``mbytes`` array (numpy uses one thread) and,
    with numba, ``all_cores`` from a ``prange`` copy on every usable core."""
    n = mbytes * 2**20 // 8
    a = np.ones(n)
    b = np.empty_like(a)
    out = {"one_core": 2 * a.nbytes / best_of(lambda: np.copyto(b, a), repeats) / 1e9}
    try:
        import numba
    except ImportError:
        return out

    @numba.njit(parallel=True, cache=False)
    def copy(dst, src):
        for i in numba.prange(src.size):
            dst[i] = src[i]

    copy(b, a)
    out["all_cores"] = 2 * a.nbytes / best_of(lambda: copy(b, a), repeats) / 1e9
    return out
