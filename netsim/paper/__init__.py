"""Reproduce the paper: Figure 4, Experiments 1 and 2, Figures 6-12 and the report.

``netsim figures [--out DIR]`` calls :func:`make_paper`.  Modules:

- :mod:`~netsim.paper.experiments`: run a rigid-motion config through the network, frame
  by frame, and score its readouts against the ground truth;
- :mod:`~netsim.paper.foe`: run Figure 4's FOE network (``configs/foe_points.yaml``);
- :mod:`~netsim.paper.figures`: Figures 4 and 6-12 as PNG;
- :mod:`~netsim.paper.combined_report`: with ``netsim figures --combined``, the combined
  flow-and-motion network's figures and acceptance numbers;
- :mod:`~netsim.paper.report`: ``report.md`` and ``results.json``;
- :mod:`~netsim.paper.html`: ``report.html``, the report as one self-contained page;
- :mod:`~netsim.paper.noise_study`: the scenes and errors of the noise study of
  ``docs/rigid-body.md`` (run by the sweep files ``configs/sweeps/*noise*.yaml``).
"""

from __future__ import annotations

import time
from pathlib import Path

from netsim.paper.experiments import SHIPPED, RigidRun, motion_errors, run_rigid

__all__ = ["EXPERIMENTS", "RigidRun", "make_paper", "motion_errors", "run_rigid"]

EXPERIMENTS = {"experiment1": SHIPPED / "configs" / "experiment1.yaml",
               "experiment2": SHIPPED / "configs" / "experiment2.yaml"}


def find_configs(configs: str | Path | None = None) -> dict[str, Path]:
    """The experiment configs: ``configs`` if given, else ``./configs`` (a netsim
    checkout, where the README's command runs), else the shipped ones
    (:func:`netsim.shipped.shipped_dir`: the checkout of an editable install, or the
    installed package).

    Raises
    ------
    NetsimError
        When no folder holds ``experiment1.yaml`` and ``experiment2.yaml``.

    Examples
    --------
    >>> {name: path.as_posix() for name, path in find_configs("configs").items()}
    {'experiment1': 'configs/experiment1.yaml', 'experiment2': 'configs/experiment2.yaml'}
    >>> find_configs("docs")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: docs: --configs: no experiment1.yaml and experiment2.yaml there; ...
    """
    from netsim.errors import NetsimError

    names = ("experiment1", "experiment2")
    folders = [Path(configs)] if configs is not None else [Path("configs"), SHIPPED / "configs"]
    for folder in folders:
        if all((folder / f"{n}.yaml").is_file() for n in names):
            return {n: folder / f"{n}.yaml" for n in names}
    raise NetsimError("no experiment1.yaml and experiment2.yaml there; expected a folder "
                      "holding both (--configs DIR)", key="--configs",
                      file=str(folders[0]))


def make_paper(out: str | Path = "out/paper", *, progress: bool = True,
               configs: str | Path | None = None, combined: bool = False,
               combined_options: dict | None = None) -> dict:
    """Run Figure 4's FOE network and both experiments, write Figures 4 and 6-12,
    ``report.md`` and ``report.html`` into ``out``.

    ``configs``: the folder holding ``experiment1.yaml`` and ``experiment2.yaml`` (see
    :func:`find_configs`; Figure 4 runs ``foe_points.yaml`` from there, else the shipped
    one).  ``combined``: also run the combined flow-and-motion network
    (:mod:`netsim.paper.combined_report`: its Figure 5 counterpart, segmentation overlay and
    convergence curves with the acceptance numbers; minutes, not seconds), with
    ``combined_options`` passed to :func:`~netsim.paper.combined_report.run_combined`.

    Returns
    -------
    dict
        ``report`` (path of ``report.md``), ``html`` (``report.html``), ``figures``
        ({number or name: path}), ``errors`` ({experiment: dict}, ``foe``: the FOE error
        and ``combined`` when run), ``seconds``.

    Examples
    --------
    Skipped: it runs both full experiments and draws eight figures (about 5 s).

    >>> import tempfile
    >>> paper = make_paper(tempfile.mkdtemp(), progress=False)  # doctest: +SKIP
    >>> paper["report"].name, sorted(paper["figures"])  # doctest: +SKIP
    ('report.md', [4, 6, 7, 8, 9, 10, 11, 12])
    >>> round(paper["errors"]["experiment1"]["omega_deg"], 3)  # doctest: +SKIP
    0.044
    """
    from netsim.paper.experiments import load_rigid, step_rigid
    from netsim.paper.figures import FigureDrawer, figure_jobs
    from netsim.paper.foe import find_foe_config, run_foe
    from netsim.paper.html import write_html
    from netsim.paper.report import write_report

    start = time.perf_counter()
    out = Path(out)
    found = find_configs(configs)
    sims = {name: load_rigid(cfg) for name, cfg in found.items()}
    foe_config = find_foe_config(found["experiment1"].parent)
    # Each run's figures are drawn (in forked workers) while the next run goes on.
    with FigureDrawer(out, progress=progress, total=8) as drawer:
        foe = run_foe(foe_config)
        drawer.submit(figure_jobs(foe=foe))
        # Experiment 2 first: it has more figures to draw while Experiment 1 runs.
        e2 = step_rigid(sims["experiment2"], found["experiment2"], progress=progress)
        drawer.submit(figure_jobs(e2=e2))
        e1 = step_rigid(sims["experiment1"], found["experiment1"], progress=progress)
        drawer.submit(figure_jobs(e1=e1))
        runs = {"experiment1": e1, "experiment2": e2}
        combined_run = None
        if combined:
            from netsim.paper.combined_report import run_combined

            combined_run = run_combined(progress=progress, **(combined_options or {}))
        figures = drawer.wait()
        if combined_run is not None:
            from netsim.paper.combined_report import write_combined_figures

            figures.update(write_combined_figures(combined_run, out))
    seconds = time.perf_counter() - start
    report = write_report(runs, figures, out, seconds, foe=foe, combined=combined_run)
    made = {**runs, foe.name: foe}
    if combined_run is not None:
        made[f"combined_{combined_run.scene}"] = combined_run
    page = write_html(made, figures, out)
    errors = {n: r.errors() for n, r in runs.items()}
    errors["foe"] = {"error_px": foe.error_px()}
    if combined_run is not None:
        errors["combined"] = combined_run.summary()
    return {"report": report, "html": page, "figures": figures, "seconds": seconds,
            "errors": errors}
