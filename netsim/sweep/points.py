"""Point functions: what a sweep runs at one point, and the worker side of a point.

A point function is ``fn(exp, out, params, seed) -> dict``: ``exp`` the point's validated
config (:class:`~netsim.spec.config.ExperimentSpec`, every override applied), ``out`` an
empty folder it may write the run into, ``params`` its parameters from the sweep file
(``point:`` and ``point.NAME`` grid keys, validated against its schema), ``seed`` the
point's seed or None.  It returns the point's metrics: a mapping of names to numbers or
strings, nested mappings allowed (``results.csv`` flattens them with dots).

The built-in ``run`` runs the config as ``netsim run`` does (:func:`netsim.rundir.
run_experiment`) and returns result.json's ``metrics``, ``readouts`` and ``steps``.  The
studies of the docs register ``rigid_noise`` and ``foe_outliers``
(:mod:`netsim.sweep.studies`).

Examples
--------
>>> import numpy as np
>>> from netsim.spec.schema import Scalar
>>> @point_function("_example_mean_u", params={"scale": Scalar("float", default=1.0)})
... def mean_u(exp, out, params, seed):
...     '''The mean u of the config's stimulus flow, times scale.'''
...     from netsim.experiment import make_stimulus
...     return {"mean_u": params["scale"] * float(np.mean(make_stimulus(exp).flow[..., 0]))}
>>> "_example_mean_u" in POINT_FUNCTIONS
True
>>> del POINT_FUNCTIONS["_example_mean_u"]
"""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import os
import shutil
import socket
import sys
import tempfile
import threading
import time
import traceback
import types
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from netsim.spec.schema import Node, Scalar


@dataclass(frozen=True)
class PointFunctionInfo:
    """A registered point function and the schema of its parameters."""

    name: str
    fn: Callable
    params: Mapping[str, Node] = field(default_factory=dict)
    doc: str = ""


POINT_FUNCTIONS: dict[str, PointFunctionInfo] = {}


class PointInterrupted(Exception):
    """A point's run stopped early (SIGINT in the worker): not a finished point."""


def point_function(name: str, *, params: Mapping[str, Node] | None = None
                   ) -> Callable[[Callable], Callable]:
    """Register ``fn(exp, out, params, seed) -> metrics`` as point function ``name``.

    Examples
    --------
    >>> @point_function("_example_steps")
    ... def steps(exp, out, params, seed):
    ...     '''The config's run.steps.'''
    ...     return {"steps": exp.config["run"]["steps"]}
    >>> POINT_FUNCTIONS["_example_steps"].doc
    "The config's run.steps."
    >>> del POINT_FUNCTIONS["_example_steps"]
    """

    def deco(fn: Callable) -> Callable:
        import inspect

        POINT_FUNCTIONS[name] = PointFunctionInfo(name, fn, dict(params or {}),
                                                  inspect.cleandoc(fn.__doc__ or ""))
        return fn

    return deco


def ensure_builtins() -> None:
    """Register the built-in point functions (``run`` and the studies').

    Examples
    --------
    >>> ensure_builtins()
    >>> {"foe_outliers", "rigid_noise", "run"} <= set(POINT_FUNCTIONS)
    True
    """
    import netsim.sweep.studies  # noqa: F401  (registers rigid_noise, foe_outliers)


@point_function("run", params={
    "figures": Scalar("bool", default=True, doc="Write the config's figures into each "
                                                "point's folder."),
})
def run_point(exp, out: Path, params: Mapping[str, Any], seed: int | None) -> dict:
    """Run the config as ``netsim run`` does into the point's folder; the metrics are
    result.json's ``metrics``, ``readouts``, ``steps`` and ``last_change``.

    Examples
    --------
    >>> import tempfile
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]",
    ...                                                 "run.steps=3"])
    >>> m = run_point(exp, Path(tempfile.mkdtemp()), {"figures": False}, None)
    >>> m["steps"], sorted(m["metrics"])[:3]
    (3, ['aae_deg', 'aae_std_deg', 'border'])
    """
    from netsim.rundir import run_experiment

    if not params.get("figures", True):
        from dataclasses import replace

        from netsim.spec.schema import frozen, thawed

        cfg = thawed(exp.config)
        cfg["figures"] = []
        exp = replace(exp, config=frozen(cfg))
    with signals_off_main_thread():
        result = run_experiment(exp, out, progress=False)
    if result["interrupted"]:
        raise PointInterrupted(f"interrupted at step {result['steps']}")
    out_metrics = {"steps": result["steps"], "metrics": result["metrics"]}
    if "readouts" in result:
        out_metrics["readouts"] = result["readouts"]
    if "last_change" in result:
        out_metrics["last_change"] = result["last_change"]
    return out_metrics


_SHIM_LOCK = threading.Lock()
_SHIM_USERS = [0]


@contextlib.contextmanager
def signals_off_main_thread() -> Iterator[None]:
    """Let :func:`netsim.rundir.run_experiment` run outside the main thread (a Dask
    worker runs tasks in a thread, where ``signal.signal`` raises): there its SIGINT
    handler is not installed (a worker is stopped by its scheduler, not by Ctrl-C).  In
    the main thread nothing changes.

    Examples
    --------
    >>> import netsim.rundir, signal
    >>> with signals_off_main_thread():
    ...     netsim.rundir.signal is signal
    True
    """
    if threading.current_thread() is threading.main_thread():
        yield
        return
    import signal

    import netsim.rundir as rundir

    shim = types.SimpleNamespace(SIGINT=signal.SIGINT,
                                 signal=lambda sig, handler: signal.getsignal(sig))
    with _SHIM_LOCK:
        if _SHIM_USERS[0] == 0:
            rundir.signal = shim
        _SHIM_USERS[0] += 1
    try:
        yield
    finally:
        with _SHIM_LOCK:
            _SHIM_USERS[0] -= 1
            if _SHIM_USERS[0] == 0:
                rundir.signal = signal


def import_module(name: str, base: Path | None = None) -> None:
    """Import ``name``: a module name, or a ``.py`` file (relative to ``base``).

    Examples
    --------
    >>> import_module("netsim.sweep.studies")
    >>> import_module("no_such_module_here")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: imports: cannot import 'no_such_module_here': No module named \
'no_such_module_here'
    """
    from netsim.errors import NetsimError

    try:
        if name.endswith(".py"):
            import hashlib

            path = (Path(name) if base is None else (Path(base) / name)).resolve()
            digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
            mod_name = f"_netsim_import_{path.stem}_{digest}"  # one module per file
            if mod_name in sys.modules:
                return
            spec = importlib.util.spec_from_file_location(mod_name, path)
            if spec is None or not path.is_file():
                raise FileNotFoundError(f"no file {path}")
            mod = importlib.util.module_from_spec(spec)
            sys.modules[mod_name] = mod
            spec.loader.exec_module(mod)
        else:
            importlib.import_module(name)
    except Exception as exc:  # noqa: BLE001  (the user's module: any error is theirs)
        raise NetsimError(f"cannot import '{name}': {exc}", key="imports") from None


def _read_files(folder: Path) -> dict[str, bytes]:
    from netsim.rundir import LOCK_NAME

    # The run's lock file guards the folder while it runs; the point's folder needs none.
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != LOCK_NAME}


def execute(task: Mapping[str, Any], into: str | os.PathLike | None = None) -> dict:
    """Run one point (in a worker): returns ``{"name", "record", "files"}``.

    ``task`` holds the point's resolved config as YAML text, so a worker needs no access to
    the sweep's files; the run is written into a private temp folder whose files come back
    as bytes, and the caller puts them in place atomically
    (:func:`netsim.sweep.runner.materialise`).  A point that raises is returned with
    ``record["status"] == "error"`` and its error; nothing escapes but worker death.

    ``into``, a folder on the sweep's own file system (the local pool and a serial sweep
    pass ``OUT/points``): the run is written straight into a new hidden temp folder there,
    returned as ``"folder"`` (``files`` empty; emptied when the point did not finish), so
    the caller renames it into place instead of the files travelling back as bytes and
    being written a second time.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> from netsim.rundir import resolved_config
    >>> from netsim.spec.yamlio import dump_yaml
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]",
    ...                                                 "run.steps=2"])
    >>> task = {"name": "0000-x", "config": dump_yaml(resolved_config(exp)),
    ...         "function": "run", "params": {"figures": False}, "seed": None,
    ...         "imports": [], "base_dir": "."}
    >>> res = execute(task)
    >>> res["record"]["status"], res["record"]["metrics"]["steps"], sorted(res["files"])
    ('ok', 2, ['checkpoint.npz', 'config.resolved.yaml', 'probes.npz', 'result.json'])
    >>> res = execute({**task, "function": "no_such_function"})
    >>> res["record"]["status"], res["record"]["error"]
    ('error', "KeyError: 'no_such_function'")
    >>> res = execute(task, into=tempfile.mkdtemp())
    >>> res["files"], sorted(p.name for p in Path(res["folder"]).iterdir())
    ({}, ['checkpoint.npz', 'config.resolved.yaml', 'probes.npz', 'result.json'])
    """
    from netsim.errors import NetsimError
    from netsim.spec.config import load_config

    start, cpu = time.perf_counter(), time.process_time()
    record: dict[str, Any] = {"host": socket.gethostname(), "pid": os.getpid()}
    files: dict[str, bytes] = {}
    work = Path(tempfile.mkdtemp(prefix="netsim-point-"))
    folder = None if into is None else \
        Path(tempfile.mkdtemp(dir=into, prefix=f".tmp-{task['name']}-"))
    try:
        for name in task.get("imports", ()):
            import_module(name, Path(task.get("base_dir", ".")))
        ensure_builtins()
        info = POINT_FUNCTIONS[task["function"]]
        cfg = work / "input" / "config.yaml"
        cfg.parent.mkdir()
        cfg.write_text(task["config"], encoding="utf-8")
        exp = load_config(cfg)
        out = work / "run" if folder is None else folder
        out.mkdir(exist_ok=folder is not None)
        metrics = info.fn(exp, out, dict(task["params"]), task["seed"])
        if folder is None:
            files = _read_files(out)
        else:  # the run's lock guarded the folder while it ran; the point needs none
            from netsim.rundir import LOCK_NAME

            (folder / LOCK_NAME).unlink(missing_ok=True)
        record.update(status="ok", metrics=_plain(dict(metrics)))
    except PointInterrupted as exc:
        record.update(status="interrupted", error=str(exc))
    except KeyboardInterrupt:
        record.update(status="interrupted", error="KeyboardInterrupt")
    except Exception as exc:  # noqa: BLE001  (recorded; the sweep goes on)
        one = exc.one_line() if isinstance(exc, NetsimError) else \
            " ".join(f"{type(exc).__name__}: {exc}".split())  # one line; details: traceback
        record.update(status="error", error=one, traceback=traceback.format_exc())
    finally:
        shutil.rmtree(work, ignore_errors=True)
        if folder is not None and record.get("status") != "ok":  # an unfinished run's files
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir(exist_ok=True)
    record["seconds"] = round(time.perf_counter() - start, 4)
    record["cpu_seconds"] = round(time.process_time() - cpu, 4)
    res = {"name": task["name"], "record": record, "files": files}
    if folder is not None:
        res["folder"] = str(folder)
    return res


def _plain(x: Any) -> Any:
    """JSON-ready: numpy scalars and arrays to Python, non-finite floats to None."""
    import math

    import numpy as np

    if isinstance(x, Mapping):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x
