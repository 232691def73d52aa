"""``netsim run``: the run directory contract.

``DIR/config.resolved.yaml`` (everything used, itself a runnable config),
``DIR/result.json`` (metrics, steps, whether it was interrupted), ``DIR/probes.npz``,
``DIR/checkpoint.npz`` (full state; ``--resume DIR`` continues from it) and figures.
Every file is written atomically; nothing is written before the whole input validated.
"""

from __future__ import annotations

import json
import signal
import time
from pathlib import Path

import numpy as np

from netsim import __version__, atomic
from netsim.errors import NetsimError
from netsim.experiment import flow_metrics_for, simulator_for, truth_frame
from netsim.simulate import Simulator
from netsim.spec.config import ExperimentSpec
from netsim.spec.schema import thawed
from netsim.spec.yamlio import dump_yaml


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
                   resume: bool = False, progress: bool | None = None) -> dict:
    """Run ``exp`` into ``out``; return the result dict (also written as result.json).

    Examples
    --------
    >>> import tempfile
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]", "run.steps=3"])
    >>> out = Path(tempfile.mkdtemp())
    >>> result = run_experiment(exp, out, progress=False)
    >>> result["steps"], result["interrupted"], result["n_units"], result["figures"]
    (3, False, 1440, ['flow.png'])
    >>> sorted(p.name for p in out.iterdir())
    ['checkpoint.npz', 'config.resolved.yaml', 'flow.png', 'probes.npz', 'result.json']
    >>> again = run_experiment(exp, out, steps=2, resume=True, progress=False)
    >>> again["steps"], again["steps_this_run"]
    (5, 2)
    """
    out = Path(out)
    sim = simulator_for(exp)  # everything is validated and built before out/ is touched
    if resume:
        sim.restore(out / "checkpoint.npz")
    run = exp.config["run"]
    total = run["steps"]
    todo = steps if steps is not None else max(0, total - sim.n_steps)
    if out.exists() and not out.is_dir():
        raise NetsimError("exists and is not a directory", key="--out", file=str(out))
    out.mkdir(parents=True, exist_ok=True)
    atomic.write_text(out / "config.resolved.yaml",
                           "# Written by netsim run: every value used. Run it again with\n"
                           f"#   netsim run {out / 'config.resolved.yaml'}\n"
                           + dump_yaml(resolved_config(sim.experiment)))
    stop = {"flag": False}

    def on_sigint(signum, frame):
        stop["flag"] = True

    previous = signal.signal(signal.SIGINT, on_sigint)
    every = run["checkpoint_every"]

    def on_step(s: Simulator):
        if every and s.n_steps % every == 0:
            s.save_checkpoint(out / "checkpoint.npz")

    t0 = time.perf_counter()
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


def write_figures(sim: Simulator, out: Path) -> list[Path]:
    """Write the config's ``figures`` as PNGs in ``out`` (the metrics' population with its
    true flow beside the estimate); return their paths.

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
