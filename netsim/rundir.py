"""``netsim run``: the run directory contract.

``DIR/config.resolved.yaml`` (everything used, itself a runnable config),
``DIR/result.json`` (metrics, steps, whether it was interrupted), ``DIR/probes.npz``,
``DIR/checkpoint.npz`` (full state; ``--resume DIR`` continues from it) and figures.
Every file is written atomically; nothing is written before the whole input validated.

A run folder holds one run:

- a new run refuses an existing non-empty folder unless ``force`` (``--force``), which
  empties it first (only a run folder: a folder netsim did not write is never emptied);
- a lock (``DIR/.netsim.lock``, ``fcntl.flock``) keeps a second run, or a resume, out of a
  folder while one writes into it; the kernel releases it when the process dies;
- ``checkpoint.npz`` is written at step 0 and every ``run.checkpoint_every`` steps, and
  ``result.json`` after it, so ``result.json`` never claims more steps than the checkpoint;
- ``--resume DIR`` runs the folder's own ``config.resolved.yaml``
  (:func:`resume_config`): only the keys in :data:`RESUMABLE` may change;
- stale temp files of killed writers (:data:`netsim.atomic.TEMP_GLOB`) are removed when a
  run takes the lock.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np

from netsim import __version__, atomic
from netsim.errors import NetsimError
from netsim.experiment import flow_metrics_for, simulator_for, sized_experiment, truth_frame
from netsim.simulate import Simulator
from netsim.spec.config import ExperimentSpec, load_config, parse_set
from netsim.spec.schema import thawed
from netsim.spec.yamlio import dump_yaml, format_path

#: Config keys a resume may change (``--set``): they decide how long and how visibly the run
#: goes on, not what it computes (``run.kernels``: the kernels give the same bits).
RESUMABLE = ("run.steps", "run.progress", "run.checkpoint_every", "run.kernels")
#: The lock file of a run folder (``fcntl.flock``; the kernel drops it when its process dies).
LOCK_NAME = ".netsim.lock"
#: Files a run folder may hold besides figures, which ``--force`` and resume recognise.
RUN_FILES = ("config.resolved.yaml", "result.json", "probes.npz", "checkpoint.npz")


def resolved_config(exp: ExperimentSpec) -> dict:
    """The config with its network inline and overrides applied: a runnable file.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["populations.flow.unit.lambda=1.0"])
    >>> cfg = resolved_config(exp)
    >>> units = cfg["network"]["populations"]
    >>> units["flow"]["unit"]["lambda"], units["gradient"]["unit"]["variant"], cfg["overrides"]
    (1.0, 'original', {})
    """
    cfg = thawed(exp.config)
    cfg["name"] = exp.name
    cfg["network"] = thawed(exp.network.raw)
    cfg["overrides"] = {}
    # Weight files are named relative to the network file; the resolved config lives
    # elsewhere, so name them absolutely.
    net_dir = Path(exp.network.file).parent if exp.network.file else exp.base_dir
    for link in (cfg["network"].get("links") or {}).values():
        if link.get("kind") == "weights" and isinstance(link.get("file"), str):
            link["file"] = str((net_dir / link["file"]).resolve())
    st = cfg.get("stimulus")
    if st and st.get("kind") == "npz" and st.get("path"):
        st["path"] = str((exp.base_dir / st["path"]).resolve())
    return cfg


def run_experiment(exp: ExperimentSpec, out: str | Path, *, steps: int | None = None,
                   resume: bool = False, progress: bool | None = None,
                   force: bool = False) -> dict:
    """Run ``exp`` into ``out``; return the result dict (also written as result.json).

    ``out`` must be new or empty unless ``resume`` (continue its checkpoint; ``exp`` should
    come from :func:`resume_config`) or ``force`` (empty the old run folder first).

    Examples
    --------
    >>> import tempfile
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]", "run.steps=3"])
    >>> out = Path(tempfile.mkdtemp()) / "run"
    >>> result = run_experiment(exp, out, progress=False)
    >>> result["steps"], result["interrupted"], result["n_units"], result["figures"]
    (3, False, 1440, ['flow.png'])
    >>> sorted(p.name for p in out.iterdir())
    ['.netsim.lock', 'checkpoint.npz', 'config.resolved.yaml', 'flow.png', 'probes.npz', \
'result.json']
    >>> again = run_experiment(resume_config(out), out, steps=2, resume=True, progress=False)
    >>> again["steps"], again["steps_this_run"]
    (5, 2)
    >>> run_experiment(exp, out, progress=False)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../run: --out: holds run 'hs_sinusoid1' (5 steps); ...
    """
    out = Path(out)
    check_out(out, resume=resume, force=force)  # before anything is built or written
    sim = simulator_for(exp)  # everything is validated and built before out/ is touched
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise NetsimError(f"cannot create the run folder: {exc.strerror}", key="--out",
                          file=str(out)) from None
    with run_lock(out):
        try:
            return _run_locked(exp, sim, out, steps, resume, progress, force)
        except NetsimError:
            if created and sim.n_steps == 0:
                _empty(out)  # a run that never started leaves no folder behind
                with contextlib.suppress(OSError):
                    (out / LOCK_NAME).unlink()
                    out.rmdir()
            raise


def _run_locked(exp, sim, out: Path, steps, resume: bool, progress, force: bool) -> dict:
    for tmp in out.glob(atomic.TEMP_GLOB):  # of writers killed mid-write
        with contextlib.suppress(OSError):
            tmp.unlink()
    if resume:
        if (out / "checkpoint.npz").exists():
            sim.restore(out / "checkpoint.npz")
        # else: killed before its step-0 checkpoint; it starts again from step 0.
    else:
        left = _contents(out)
        if left and not force:  # another run got here between check_out and the lock
            raise NetsimError("is not empty; give a new --out, or --force to replace the "
                              "run there", key="--out", file=str(out))
        _empty(out)
    run = exp.config["run"]
    total = run["steps"]
    todo = steps if steps is not None else max(0, total - sim.n_steps)
    atomic.write_text(out / "config.resolved.yaml",
                      "# Written by netsim run: every value used. Run it again with\n"
                      f"#   netsim run {out / 'config.resolved.yaml'}\n"
                      "# or continue it with\n"
                      f"#   netsim run --resume {out}\n"
                      + dump_yaml(resolved_config(sim.experiment)))
    start = sim.n_steps
    if not resume or not (out / "checkpoint.npz").exists():
        sim.save_checkpoint(out / "checkpoint.npz")
    t0 = time.perf_counter()

    def partial(status: str) -> dict:
        return {"netsim_version": __version__, "config": exp.name,
                "network": exp.network.name, "steps": sim.n_steps,
                "steps_this_run": sim.n_steps - start,
                "seconds": round(time.perf_counter() - t0, 4), "status": status,
                "interrupted": status == "interrupted", "n_units": sim.model.n_units,
                "n_links": sim.model.n_links, "metrics": {}}

    # Until the run ends, result.json says how far the checkpoint got (never further).
    atomic.write_text(out / "result.json", json.dumps(partial("running"), indent=2) + "\n")
    stop = {"flag": False}

    def on_sigint(signum, frame):
        stop["flag"] = True

    previous = signal.signal(signal.SIGINT, on_sigint)
    every = run["checkpoint_every"]

    def on_step(s: Simulator):
        if every and s.n_steps % every == 0:
            s.save_checkpoint(out / "checkpoint.npz")
            atomic.write_text(out / "result.json",
                              json.dumps(partial("running"), indent=2) + "\n")

    try:
        done = sim.run(todo, progress=progress if progress is not None else run["progress"],
                       should_stop=lambda: stop["flag"], on_step=on_step,
                       settle_tol=run["settle_tol"])
    finally:
        signal.signal(signal.SIGINT, previous)
    seconds = time.perf_counter() - t0
    interrupted = stop["flag"] and done < todo
    sim.save_checkpoint(out / "checkpoint.npz")
    atomic.save_npz(out / "probes.npz", sim.probes.arrays())
    result = {
        "netsim_version": __version__,
        "config": exp.name,
        "network": exp.network.name,
        "steps": sim.n_steps,
        "steps_this_run": done,
        "seconds": round(seconds, 4),
        "status": "interrupted" if interrupted else "finished",
        "interrupted": bool(interrupted),
        "n_units": sim.model.n_units,
        "n_links": sim.model.n_links,
        "metrics": {} if interrupted else _jsonable(flow_metrics_for(sim)),
    }
    if sim.model.readouts and not interrupted:
        from netsim.builder.links.readout import readout_report

        # Winning values of every readout family; errors where the stimulus knows the truth.
        result["readouts"] = _jsonable(readout_report(sim.model, sim.stimulus))
    if not interrupted:
        result.update(_jsonable(_answer(sim)))
    if interrupted:
        result["interrupted_at_step"] = sim.n_steps
    if run["settle_tol"] is not None:
        result["last_change"] = float(sim.last_change)
    figures = [] if interrupted else write_figures(sim, out)
    result["figures"] = [str(p.name) for p in figures]
    atomic.write_text(out / "result.json", json.dumps(result, indent=2) + "\n")
    return result


def _answer(sim: Simulator) -> dict:
    """``estimate``, ``errors`` and ``warnings`` of result.json
    (:func:`netsim.analysis.answer.answer`); a network without readouts has none."""
    from netsim.analysis.answer import answer

    if not sim.model.readouts:
        return {}
    return answer(sim)


# ---------------------------------------------------------------------- the run folder


def _contents(out: Path) -> list[Path]:
    """What a folder holds besides the lock file and stale temp files."""
    temps = set(out.glob(atomic.TEMP_GLOB))
    return [p for p in out.iterdir() if p.name != LOCK_NAME and p not in temps]


def _is_run(out: Path) -> bool:
    return (out / "config.resolved.yaml").is_file()


def _empty(out: Path) -> None:
    for p in _contents(out):
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


def _describe_run(out: Path) -> str:
    try:
        r = json.loads((out / "result.json").read_text(encoding="utf-8"))
        return f"holds run '{r.get('config')}' ({r.get('steps')} steps)"
    except (OSError, ValueError, AttributeError):
        return "holds a run"


_PSEUDO = ("/proc", "/sys", "/dev")


def check_out(out: str | Path, *, resume: bool = False, force: bool = False) -> Path:
    """Refuse a run folder that cannot or must not be written, before anything is.

    A new run needs ``out`` new or empty (``force``: a run folder, emptied); a resume needs
    a run folder.  ``''``, a file, a dangling symbolic link, a folder under ``/proc``,
    ``/sys`` or ``/dev`` and an unwritable parent are refused.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> check_out(folder / "new") == folder / "new"
    True
    >>> (folder / "file").write_text("x") and None
    >>> check_out(folder / "file")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../file: --out: is a file, not a folder; ...
    >>> check_out("/proc/run")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: /proc/run: --out: is under /proc, ...
    >>> check_out(folder / "new", resume=True)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../new: --resume: not a run folder: ...
    """
    out = check_folder(out, "--out")
    where = str(out)
    if resume:
        if not _is_run(out):
            raise NetsimError("not a run folder: it has no config.resolved.yaml"
                              + ("" if (out / "checkpoint.npz").exists() else
                                 " and no checkpoint.npz") + " (netsim run writes them)",
                              key="--resume", file=where)
        if not os.access(out, os.W_OK):
            raise NetsimError("folder is not writable", key="--resume", file=where)
        return out
    if out.is_dir() and _contents(out):
        if not force:
            what = _describe_run(out) if _is_run(out) else "is not empty"
            raise NetsimError(f"{what}; continue it with --resume, replace it with --force, "
                              "or give another --out", key="--out", file=where)
        if not _is_run(out):
            raise NetsimError("is not empty and not a run folder; --force replaces only a "
                              "folder netsim run wrote", key="--out", file=where)
    return out


def check_folder(out: str | Path, key: str = "--out") -> Path:
    """Refuse an output folder that cannot be one, before anything is written: ``''``, a
    file, a dangling symbolic link, a place under ``/proc``, ``/sys`` or ``/dev``, or one
    whose nearest existing parent is not a writable folder.

    Examples
    --------
    >>> check_folder("runs/new")
    PosixPath('runs/new')
    >>> check_folder("")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: --out: is empty; give the folder's name
    >>> check_folder("/sys/kernel/out", "--out")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: /sys/kernel/out: --out: is under /sys, ...
    """
    text = os.fspath(out)
    if text.strip() == "":
        raise NetsimError("is empty; give the folder's name", key=key)
    out = Path(text)
    where = str(out)
    absolute = Path(os.path.abspath(out))
    real = Path(os.path.realpath(out))
    for top in _PSEUDO:
        if any(p == Path(top) or Path(top) in p.parents for p in (absolute, real)):
            raise NetsimError(f"is under {top}, a kernel file system, not a place for output "
                              "folders", key=key, file=where)
    if out.is_symlink() and not out.exists():
        raise NetsimError("is a dangling symbolic link; remove it or give another folder",
                          key=key, file=where)
    if out.exists() and not out.is_dir():
        raise NetsimError("is a file, not a folder; give a folder", key=key, file=where)
    parent = real
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise NetsimError(f"'{parent}' is a file, so the folder cannot be made under it",
                          key=key, file=where)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise NetsimError(f"cannot write in '{parent}' (permission denied)", key=key,
                          file=where)
    return out


@contextlib.contextmanager
def run_lock(out: Path) -> Iterator[None]:
    """Hold ``out/.netsim.lock`` (``fcntl.flock``, exclusive, not waiting) for a run.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> with run_lock(folder):
    ...     with run_lock(folder):
    ...         pass
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: ...: another netsim run is writing into this folder ...
    """
    import fcntl

    fd = os.open(out / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise NetsimError("another netsim run is writing into this folder (it holds "
                              f"{LOCK_NAME}); wait for it or give another --out",
                              file=str(out)) from None
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        yield
    finally:
        os.close(fd)


def resume_config(run_dir: str | Path, config: str | Path | None = None,
                  overrides: Sequence[str] = ()) -> ExperimentSpec:
    """The experiment ``netsim run --resume RUN_DIR`` continues: the run's own
    ``config.resolved.yaml`` with ``overrides`` (``--set``).

    ``config`` (and the overrides on it), when given, must describe the same run: any
    difference outside :data:`RESUMABLE` is refused, as are overrides outside it.

    Examples
    --------
    >>> import tempfile
    >>> from netsim.spec.config import load_config
    >>> sets = ["stimulus.shape=[20, 24]", "run.steps=2", "populations.flow.unit.lambda=1.0"]
    >>> out = Path(tempfile.mkdtemp()) / "run"
    >>> _ = run_experiment(load_config("configs/hs_sinusoid1.yaml", sets), out, progress=False)
    >>> exp = resume_config(out, overrides=["run.steps=5"])
    >>> exp.network.populations["flow"].unit.params["lambda"], exp.config["run"]["steps"]
    (1.0, 5)
    >>> resume_config(out, "configs/hs_sinusoid1.yaml", sets[:2])
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: configs/hs_sinusoid1.yaml: populations.flow.unit.lambda: \
differs from the run's config.resolved.yaml (run: 1.0, here: 0.5); ...
    """
    run_dir = Path(run_dir)
    own = run_dir / "config.resolved.yaml"
    if not own.is_file():
        raise NetsimError("not a run folder: expected config.resolved.yaml (written by "
                          "netsim run)", key="--resume", file=str(run_dir))
    base = load_config(own)
    for item in overrides:
        kp, _ = parse_set(item)
        key = format_path(kp)
        if not any(key == k or key.startswith(k + ".") for k in RESUMABLE) and config is None:
            raise NetsimError(f"may not change on resume (the run's config.resolved.yaml "
                              f"holds the value it ran with); a resume may set only "
                              f"{', '.join(RESUMABLE)}", key=f"--set {key}")
    exp = load_config(config if config is not None else own, overrides)
    # Compared as run: ranges sized from the data are numbers in the run's own file.
    a, b = resolved_config(sized_experiment(base)), resolved_config(sized_experiment(exp))
    for cfg in (a, b):
        for key in RESUMABLE:
            section, name = key.split(".")
            cfg.get(section, {}).pop(name, None)
    diff = _first_difference(a, b)
    if diff is not None:
        path, was, now = diff
        if path[:1] == ("network",) and len(path) > 1:
            path = path[1:]  # network keys as --set names them
        where = str(config) if config is not None else "--set"
        raise NetsimError(f"differs from the run's config.resolved.yaml (run: {was!r}, here: "
                          f"{now!r}); resume with the run's own config (leave out CONFIG and "
                          f"the --set), or start a new run with another --out",
                          file=where, key=format_path(path))
    return exp


def _first_difference(a, b, path=()):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if k not in a or k not in b:
                return path + (k,), a.get(k, "(absent)"), b.get(k, "(absent)")
            d = _first_difference(a[k], b[k], path + (k,))
            if d is not None:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            d = _first_difference(x, y, path + (i,))
            if d is not None:
                return d
        return None
    if type(a) is not type(b) and not (isinstance(a, (int, float)) and
                                       isinstance(b, (int, float))) or a != b:
        return path, a, b
    return None


def write_figures(sim: Simulator, out: Path) -> list[Path]:
    """Write the config's ``figures`` as PNGs in ``out`` (the metrics' population with its
    true flow beside the estimate), and for a several-bodies network ``bodies.png``
    (:func:`netsim.viz.bodies.plot_bodies`); return their paths.

    Examples
    --------
    >>> import tempfile
    >>> import netsim
    >>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> sim.step(1)
    >>> paths = write_figures(sim, Path(tempfile.mkdtemp()))
    >>> [(p.name, p.is_file()) for p in paths]
    [('flow.png', True)]
    """
    from netsim.viz.maps import plot_population

    paths = []
    truth = None
    seq = getattr(sim, "stimulus", None)
    m = sim.experiment.config["metrics"]
    if seq is not None and getattr(seq, "flow", None) is not None and m is not None:
        t = truth_frame(sim)  # the frame the metrics compare with
        truth = (seq.flow[t, ..., 0], seq.flow[t, ..., 1])
    for fig in sim.experiment.config["figures"]:
        pop = sim.model.populations[fig["population"]]
        name = fig["file"] or f"{pop.name}{'_' + fig['field'] if fig['field'] else ''}.png"
        t = truth if fig["population"] == (m or {}).get("population") else None
        paths.append(plot_population(pop, fig["field"], out / name, step=sim.n_steps,
                                     truth=t))
    from netsim.viz.bodies import is_bodies, plot_bodies

    if is_bodies(sim.model):  # several bodies: the records each body claimed, and the truth
        paths.append(plot_bodies(sim, out / "bodies.png"))
    return paths


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x
