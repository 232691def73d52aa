"""Run a sweep: validate every point, run the unfinished ones, collect the results.

The layout of the output folder ``OUT``::

    OUT/points/NNNN-HASH/      one run folder per finished point (as netsim run writes it)
        point.json             the point: index, values, status, metrics, seconds, host
    OUT/results.csv            one row per point (values, status, flattened metrics)
    OUT/results.json           the same with full metrics, and the sweep's description
    OUT/plot.png, summary.md   the sweep file's plot and tables (if it has a plot)

A point is finished exactly when its folder exists.  Its ``point.json`` keeps the point's
:func:`fingerprint` (its resolved config, network included, and point function); a
finished point whose fingerprint is not the sweep's now is refused, not skipped, so an
edited sweep run into the same ``OUT`` never mixes its results with the old ones.
On the local pool and in a serial sweep a worker runs its point straight into a hidden
temp folder ``OUT/points/.tmp-NAME-*``
(:func:`netsim.sweep.points.execute` with ``into``); a Dask worker, which may be on another
machine, runs in a private temp folder and hands the files back as bytes, which the driver
writes into such a temp folder.  Either way the driver adds ``point.json`` and renames the
temp folder into place (:func:`materialise`), so a killed worker leaves nothing but a temp
folder (removed by the next sweep) and a point run twice (Dask re-running the task of a
worker that died) is kept once.  Points that raised are kept with status ``error`` and run
again by the next sweep; finished points are skipped.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
import tempfile
import uuid
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from netsim import shipped
from netsim.errors import NetsimError
from netsim.sweep.spec import SweepSpec, expand, load_sweep

SCHEDULERS = ("local", "dask")
POINTS = "points"


def _set_text(key: str, value: Any) -> str:
    return f"{key}={json.dumps(value)}"


def prepare(spec: SweepSpec) -> list[dict]:
    """One task per point: the point's config resolved (every override applied and
    validated here, before anything runs) and its point function's parameters.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "s.yaml"
    >>> _ = p.write_text("config: hs_sinusoid1\\ngrid: {run.steps: [1, 2]}\\n")
    >>> [t["name"] for t in prepare(load_sweep(p))]
    ['0000-9db1a1ec36', '0001-cd98ba2431']
    >>> _ = p.write_text("config: hs_sinusoid1\\ngrid: {run.stpes: [1, 2]}\\n")
    >>> prepare(load_sweep(p))
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../s.yaml:2: grid.run.stpes: unknown key; expected one of \
steps, ... (did you mean 'steps'?)
    """
    from netsim.rundir import resolved_config
    from netsim.spec.config import load_config
    from netsim.spec.schema import Context, check, thawed
    from netsim.spec.yamlio import dump_yaml
    from netsim.sweep.points import POINT_FUNCTIONS, ensure_builtins, import_module

    cfg = spec.data
    for i, name in enumerate(cfg["imports"]):
        try:
            import_module(name, spec.base_dir)
        except NetsimError as exc:
            raise spec.error(("imports", i), exc.message) from None
    ensure_builtins()
    point = thawed(cfg["point"])
    info = POINT_FUNCTIONS[point["function"]]
    configs: dict[str, Path] = {}

    def base_config(name: str, at: tuple) -> Path:
        if name not in configs:
            p = Path(name)
            local = p if p.is_absolute() else spec.base_dir / p
            if local.is_file():
                configs[name] = local
            elif len(p.parts) == 1:
                try:
                    configs[name] = shipped.resolve(p.with_suffix("").name, ("configs",))
                except NetsimError as exc:
                    raise spec.error(at, exc.message) from None
            else:
                raise spec.error(at, f"config file not found (looked for {local})")
        return configs[name]

    where = {k: ("grid", k) for k in cfg["grid"]}
    where.update({k: ("sample", "keys", k) for k in (cfg["sample"] or {"keys": {}})["keys"]})
    tasks = []
    for pt in expand(spec):
        sets = [_set_text(k, thawed(v)) for k, v in cfg["set"].items()]
        params = {k: v for k, v in point.items() if k != "function" and v is not None}
        config = cfg["config"]
        for key, value in pt.values.items():
            if key == "seed":
                if cfg["seed_key"]:
                    sets.append(_set_text(cfg["seed_key"], value))
            elif key == "config":
                config = value
            elif key.startswith("point."):
                params[key[len("point."):]] = value
            else:
                sets.append(_set_text(key, value))
        path = base_config(config, where.get("config", ("config",)))
        try:
            exp = load_config(path, sets)
        except NetsimError as exc:
            if exc.file == "--set":  # name the sweep file's key the value came from
                key = next((k for k in [*pt.values, *cfg["set"]]
                            if exc.key and (exc.key == k or exc.key.startswith(k + "."))),
                           None)
                at = where.get(key, ("set", key)) if key else ("set",)
                raise spec.error(at, exc.message) from None
            raise
        params = check({"function": point["function"], **params},
                       _tagged(info), ("point",), Context(spec.lines, spec.file))
        params.pop("function")
        text = dump_yaml(resolved_config(exp))
        tasks.append({"name": pt.name, "index": pt.index, "values": dict(pt.values),
                      "config": text, "config_name": exp.name,
                      "function": point["function"], "params": params, "seed": pt.seed,
                      "imports": list(cfg["imports"]), "base_dir": str(spec.base_dir),
                      "fingerprint": fingerprint(text, point["function"], params,
                                                 cfg["imports"])})
    return tasks


def fingerprint(config: str, function: str, params: Mapping[str, Any],
                imports: Sequence[str] = ()) -> str:
    """What a point's result depends on besides netsim itself: its resolved config (the
    network with every ``extends`` and override applied, as YAML text), its point
    function and parameters, the modules imported.  A point's folder name hashes only its
    grid values, so this is what tells a finished point of an edited sweep (another
    network in ``set``, an edited config or network file) from this sweep's.

    Examples
    --------
    >>> a = fingerprint("run: {steps: 2}\\n", "run", {"figures": False})
    >>> a == fingerprint("run: {steps: 2}\\n", "run", {"figures": False}), len(a)
    (True, 16)
    >>> a == fingerprint("run: {steps: 3}\\n", "run", {"figures": False})
    False
    """
    import hashlib

    text = json.dumps({"config": config, "function": function, "params": dict(params),
                       "imports": list(imports)}, sort_keys=True, default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def _check_fingerprints(out: Path, tasks: Sequence[dict], done: Mapping[str, dict]) -> None:
    """Refuse to mix results: a finished point in ``out`` whose fingerprint is not its
    task's was run by another sweep (folders written before fingerprints existed carry
    none and are trusted)."""
    stale = [t["name"] for t in tasks if t["name"] in done
             and done[t["name"]].get("fingerprint") not in (None, t.get("fingerprint"))]
    if stale:
        raise NetsimError(
            f"{len(stale)} finished point(s) there ({stale[0]}"
            f"{', ...' if len(stale) > 1 else ''}) were run with another config, network "
            "or point function than this sweep's; expected a new --out folder, or remove "
            "those point folders to run them again", key="--out", file=str(out))


def _tagged(info):
    from netsim.spec.schema import Tagged

    return Tagged("function", lambda: {info.name: dict(info.params)})


def finished(out: Path) -> dict[str, dict]:
    """``{point name: point.json}`` of the finished points in ``out`` (status ok).

    Examples
    --------
    >>> import tempfile
    >>> finished(Path(tempfile.mkdtemp()))
    {}
    """
    done = {}
    folder = Path(out) / POINTS
    if not folder.is_dir():
        return done
    for d in sorted(folder.iterdir()):
        if d.name.startswith(".") or not (d / "point.json").is_file():
            continue
        rec = json.loads((d / "point.json").read_text(encoding="utf-8"))
        if rec.get("status") == "ok":
            done[d.name] = rec
    return done


def materialise(out: Path, task: dict, result: dict, run_id: str) -> bool:
    """Put a point's files in place as ``out/points/NAME``, atomically: written into a
    temp folder beside it and renamed.  Returns False (and writes nothing) when the point
    is already finished there, so a point computed twice is kept once.  An ``error``
    point replaces an earlier error folder.

    Examples
    --------
    >>> import tempfile
    >>> out = Path(tempfile.mkdtemp())
    >>> task = {"name": "0000-abc", "index": 0, "values": {"seed": 1}}
    >>> res = {"record": {"status": "ok", "metrics": {"x": 1.5}}, "files": {"a.txt": b"hi"}}
    >>> materialise(out, task, res, "run1"), materialise(out, task, res, "run2")
    (True, False)
    >>> sorted(p.name for p in (out / "points" / "0000-abc").iterdir())
    ['a.txt', 'point.json']
    >>> json.loads((out / "points" / "0000-abc" / "point.json").read_text())["run_id"]
    'run1'
    >>> tmp = out / "points" / ".tmp-0001-def-x"   # a worker's run, already in place
    >>> tmp.mkdir(); _ = (tmp / "b.txt").write_text("run")
    >>> res = {"record": {"status": "ok", "metrics": {}}, "files": {}, "folder": str(tmp)}
    >>> materialise(out, {**task, "name": "0001-def"}, res, "run1"), tmp.exists()
    (True, False)
    >>> sorted(p.name for p in (out / "points" / "0001-def").iterdir())
    ['b.txt', 'point.json']
    """
    folder = Path(out) / POINTS
    folder.mkdir(parents=True, exist_ok=True)
    final = folder / task["name"]
    rec = result["record"]
    given = result.get("folder")  # the worker ran straight into a temp folder here
    if rec["status"] == "interrupted" or _is_finished(final):
        if given:
            shutil.rmtree(given, ignore_errors=True)
        return False
    tmp = Path(given) if given else \
        Path(tempfile.mkdtemp(dir=folder, prefix=f".tmp-{task['name']}-"))
    try:
        for rel, data in result["files"].items():
            p = tmp / rel
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_bytes(data)
        point = {"name": task["name"], "index": task["index"], "values": task["values"],
                 **rec, "run_id": run_id}
        if task.get("fingerprint"):
            point["fingerprint"] = task["fingerprint"]
        (tmp / "point.json").write_text(json.dumps(point, indent=1) + "\n", encoding="utf-8")
        if final.exists():  # an earlier error: move it aside, then replace it
            aside = folder / f".old-{task['name']}-{uuid.uuid4().hex[:8]}"
            os.rename(final, aside)
            shutil.rmtree(aside, ignore_errors=True)
        os.rename(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return True


def _is_finished(final: Path) -> bool:
    if not (final / "point.json").is_file():
        return False
    old = json.loads((final / "point.json").read_text(encoding="utf-8"))
    return old.get("status") == "ok"


def _clean_temps(out: Path) -> None:
    folder = Path(out) / POINTS
    if folder.is_dir():
        for d in folder.iterdir():
            if d.name.startswith((".tmp-", ".old-")):
                shutil.rmtree(d, ignore_errors=True)


def _ignore_sigint() -> None:
    """A pool worker's start: Ctrl-C is the parent's to handle, and the worker's points
    run on one thread (``$NETSIM_THREADS`` = 1 unless set: the pool already has a process
    per core, and more threads would only contend for them; the numbers are the same)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.setdefault("NETSIM_THREADS", "1")


def _bar(total: int, initial: int, name: str, progress: bool):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, unit="point", desc=f"sweep {name}",
                file=sys.stderr)


def _run_serial(todo, on_result, into: Path):
    from netsim.sweep.points import execute

    for task in todo:
        res = execute(task, into)  # Ctrl-C here: run_experiment stops, the point is interrupted
        on_result(task, res)
        if res["record"]["status"] == "interrupted":
            raise KeyboardInterrupt


#: How many times the local pool may lose a worker process (killed, out of memory) before
#: the points it had not finished are recorded as errors (Dask's allowed-failures is 3 too).
ALLOWED_FAILURES = 3


def _run_local(todo, on_result, workers: int, into: Path):
    import multiprocessing as mp

    fork = "fork" in mp.get_all_start_methods()
    if fork:  # imported once here, not once per forked worker
        import netsim.experiment  # noqa: F401
        import netsim.rundir  # noqa: F401
        import netsim.viz.maps  # noqa: F401
    ctx = mp.get_context("fork" if fork else "spawn")
    left, failures = list(todo), 0
    while left:
        left = _pool_pass(left, on_result, workers, ctx, into)
        if left:  # a worker died: its points and the queued ones run again in a new pool
            failures += 1
            sys.stderr.write(f"netsim: a worker process died; running the {len(left)} "
                             f"unfinished point(s) again ({failures} of {ALLOWED_FAILURES})\n")
            if failures >= ALLOWED_FAILURES:
                for task in left:
                    on_result(task, {"name": task["name"], "files": {}, "record": {
                        "status": "error", "error": f"BrokenProcessPool: a worker process "
                        f"died {failures} times while this point was unfinished"}})
                return


def _pool_pass(todo, on_result, workers: int, ctx, into: Path) -> list[dict]:
    """Run ``todo`` in one process pool, each point straight into a temp folder in
    ``into``; returns the tasks left unfinished by a worker that died (the pool is then
    broken), or raises KeyboardInterrupt after a Ctrl-C."""
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    from netsim.sweep.points import execute

    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=ctx,
                               initializer=_ignore_sigint)
    futures = {pool.submit(execute, t, str(into)): t for t in todo}
    broken: list[dict] = []
    interrupted = abandon = False
    try:
        pending = set(futures)
        while pending:
            try:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
            except KeyboardInterrupt:
                if interrupted:
                    abandon = True
                    raise
                interrupted = True
                for f in pending:
                    f.cancel()
                pending = {f for f in pending if not f.cancelled()}
                sys.stderr.write(f"netsim: interrupted: finishing the {len(pending)} running "
                                 "point(s); Ctrl-C again abandons them\n")
                continue
            for f in done:
                if f.cancelled():
                    continue
                try:
                    res = f.result()
                except BrokenProcessPool:
                    broken.append(futures[f])
                    continue
                on_result(futures[f], res)
    finally:
        if abandon:  # the running points are lost (never half-written: see materialise)
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
    if interrupted:
        raise KeyboardInterrupt
    return sorted(broken, key=lambda t: t["index"])


def dask_client(address: str | None, workers: int):
    """A ``distributed.Client``: of the scheduler at ``address``, or of a new
    ``LocalCluster`` of ``workers`` single-threaded processes.  Without dask installed,
    a one-line user error saying how to install it.

    Examples
    --------
    >>> import importlib.util
    >>> if importlib.util.find_spec("distributed") is None:
    ...     dask_client(None, 2)
    ... else:
    ...     print("distributed is installed")  # doctest: +ELLIPSIS
    distributed is installed...
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise NetsimError("--scheduler dask needs dask.distributed, not installed here: "
                          "pip install 'netsim[distributed]' (or 'dask[distributed]')",
                          key="--scheduler") from None
    if address:
        try:
            return Client(address, timeout="20s"), None
        except OSError as exc:
            raise NetsimError(f"cannot reach the scheduler at {address}: {exc}",
                              key="--address") from None
    import logging

    # silence_logs: the workers' shutdown chatter (a worker still alive after 4 s under
    # load, closed comms) is not the user's business; errors still show.
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, scheduler_port=0,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _run_dask(todo, on_result, workers: int, address: str | None, run_id: str):
    from distributed import as_completed

    from netsim.sweep.points import execute

    client, cluster = dask_client(address, workers)
    try:
        futures = {client.submit(execute, t, key=f"netsim-point-{run_id}-{t['name']}",
                                 pure=False, retries=2): t for t in todo}
        for fut in as_completed(list(futures)):
            task = futures[fut]
            try:
                res = fut.result()
            except Exception as exc:  # noqa: BLE001  (KilledWorker after every retry)
                one = " ".join(f"{type(exc).__name__}: {exc}".split())
                res = {"name": task["name"], "files": {},
                       "record": {"status": "error", "error": one}}
            on_result(task, res)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_sweep(sweep: str | Path | SweepSpec, out: str | Path | None = None, *,
              workers: int | None = None, scheduler: str = "local",
              address: str | None = None, progress: bool = True,
              on_point: Callable[[dict], None] | None = None,
              plot_dir: str | Path | None = None) -> dict:
    """Run a sweep into ``out`` (default ``sweeps/NAME``); returns ``{"out", "rows",
    "ran", "skipped", "failed", "interrupted"}`` (``rows`` as :func:`netsim.sweep.results.
    rows`).  ``workers`` defaults to the usable cores; 1 runs in this process.
    ``scheduler`` ``dask`` uses a ``distributed.LocalCluster`` of ``workers`` processes, or
    the scheduler at ``address``.  ``plot_dir``: also write the plot and the summary
    there (e.g. the docs' figures folder).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "s.yaml").write_text("config: hs_sinusoid1\\n"
    ...     "set: {stimulus.shape: [20, 24], run.steps: 2, figures: []}\\n"
    ...     "grid: {populations.flow.unit.lambda: [0.5, 2.0]}\\n")
    >>> res = run_sweep(d / "s.yaml", d / "out", workers=1, progress=False)
    >>> res["ran"], res["skipped"], [r["status"] for r in res["rows"]]
    (2, 0, ['ok', 'ok'])
    >>> run_sweep(d / "s.yaml", d / "out", workers=1, progress=False)["skipped"]
    2
    """
    from netsim.sweep import results as results_mod

    spec = sweep if isinstance(sweep, SweepSpec) else load_sweep(sweep)
    if scheduler not in SCHEDULERS:
        raise NetsimError(f"unknown scheduler '{scheduler}'; expected local or dask",
                          key="--scheduler")
    if address and scheduler != "dask":
        raise NetsimError("--address names a Dask scheduler: add --scheduler dask",
                          key="--address")
    tasks = prepare(spec)  # every point validated before anything is written
    out = Path(out) if out is not None else Path("sweeps") / spec.name
    if out.exists() and not out.is_dir():
        raise NetsimError("exists and is not a directory", key="--out", file=str(out))
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else \
            (os.cpu_count() or 1)
    if plot_dir is not None and not Path(plot_dir).is_dir():
        raise NetsimError("folder does not exist", key="--plot-dir", file=str(plot_dir))
    if plot_dir is not None and spec.data["plot"] is None:
        raise NetsimError("the sweep file has no plot", key="--plot-dir", file=spec.file)
    if workers < 1:
        raise NetsimError(f"expected at least 1 worker, found {workers}", key="--workers")
    if scheduler == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            dask_client(None, workers)  # raises the install hint
    (out / POINTS).mkdir(parents=True, exist_ok=True)
    _clean_temps(out)
    done = finished(out)
    _check_fingerprints(out, tasks, done)
    todo = [t for t in tasks if t["name"] not in done]
    run_id = uuid.uuid4().hex[:12]
    bar = _bar(len(tasks), len(tasks) - len(todo), spec.name, progress)
    counts = {"ran": 0, "failed": 0}

    def on_result(task, res):
        if materialise(out, task, res, run_id):
            counts["ran"] += 1
            if res["record"]["status"] != "ok":
                counts["failed"] += 1
                if bar is not None:
                    bar.write(f"point {task['name']} failed: {res['record'].get('error')}",
                              file=sys.stderr)
        if bar is not None:
            bar.update(1)
        if on_point is not None:
            on_point({"task": task, "record": res["record"]})

    interrupted = False
    try:
        if not todo:
            pass
        elif scheduler == "dask":
            _run_dask(todo, on_result, workers, address, run_id)
        elif workers == 1 or len(todo) == 1:
            _run_serial(todo, on_result, out / POINTS)
        else:
            _run_local(todo, on_result, workers, out / POINTS)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
        with contextlib.suppress(OSError):
            _clean_temps(out)
    rows = results_mod.collect(out, tasks)
    results_mod.write_results(spec, out, rows, plot_dir=plot_dir)
    return {"out": out, "rows": rows, "ran": counts["ran"],
            "skipped": len(tasks) - len(todo), "failed": counts["failed"],
            "interrupted": interrupted, "n_points": len(tasks)}


def sweep(path: str | Path, out: str | Path | None = None, *, workers: int | None = None,
          scheduler: str = "local", address: str | None = None, progress: bool = False,
          as_array: bool = False) -> list[dict] | Any:
    """Run the sweep file ``path`` (restartable: finished points in ``out`` are skipped)
    and return its results table: a list of dicts, one per point (``point``, ``status``,
    the swept values, the flattened metrics), or with ``as_array`` a numpy record array.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import netsim
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "s.yaml").write_text("config: hs_sinusoid1\\n"
    ...     "set: {stimulus.shape: [20, 24], run.steps: 2, figures: []}\\n"
    ...     "seeds: [0, 1]\\n")
    >>> rows = netsim.sweep(d / "s.yaml", d / "out", workers=1)
    >>> [(r["seed"], r["status"], r["metrics.n_pixels"]) for r in rows]
    [(0, 'ok', 140), (1, 'ok', 140)]
    >>> list(rows[0])[:5]
    ['point', 'index', 'seed', 'status', 'error']
    >>> arr = netsim.sweep(d / "s.yaml", d / "out", workers=1, as_array=True)
    >>> arr["seed"].tolist(), arr.dtype["metrics.epe"]
    ([0, 1], dtype('float64'))
    """
    from netsim.sweep.results import as_records

    res = run_sweep(path, out, workers=workers, scheduler=scheduler, address=address,
                    progress=progress)
    rows = [{k: v for k, v in r.items() if not k.startswith("_")} for r in res["rows"]]
    return as_records(rows) if as_array else rows


def point_names(rows: Sequence[dict]) -> list[str]:
    """The ``point`` column of a results table.

    Examples
    --------
    >>> point_names([{"point": "0000-a"}, {"point": "0001-b"}])
    ['0000-a', '0001-b']
    """
    return [r["point"] for r in rows]
