"""Reproduce the paper: Experiments 1 and 2, Figures 6-12 and the report.

``netsim figures [--out DIR]`` calls :func:`make_paper`.  Modules:

- :mod:`~netsim.paper.experiments`: run a rigid-motion config through the network, frame
  by frame, and score its readouts against the ground truth;
- :mod:`~netsim.paper.figures`: Figures 6-12 as PNG;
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
               configs: str | Path | None = None) -> dict:
    """Run both experiments, write Figures 6-12, ``report.md`` and ``report.html`` into
    ``out``.

    ``configs``: the folder holding ``experiment1.yaml`` and ``experiment2.yaml`` (see
    :func:`find_configs`).

    Returns
    -------
    dict
        ``report`` (path of ``report.md``), ``html`` (``report.html``), ``figures``
        ({number: path}), ``errors`` ({experiment: dict}), ``seconds``.

    Examples
    --------
    Skipped: it runs both full experiments and draws seven figures (about 4 s).

    >>> import tempfile
    >>> paper = make_paper(tempfile.mkdtemp(), progress=False)  # doctest: +SKIP
    >>> paper["report"].name, sorted(paper["figures"])  # doctest: +SKIP
    ('report.md', [6, 7, 8, 9, 10, 11, 12])
    >>> round(paper["errors"]["experiment1"]["omega_deg"], 3)  # doctest: +SKIP
    0.044
    """
    from netsim.paper.figures import write_figures
    from netsim.paper.html import write_html
    from netsim.paper.report import require_truth, write_report

    start = time.perf_counter()
    out = Path(out)
    runs = {name: run_rigid(cfg, progress=progress)
            for name, cfg in find_configs(configs).items()}
    require_truth(runs)  # before anything is written
    figures = write_figures(runs, out, progress=progress)
    seconds = time.perf_counter() - start
    report = write_report(runs, figures, out, seconds)
    page = write_html(runs, figures, out)
    return {"report": report, "html": page, "figures": figures, "seconds": seconds,
            "errors": {n: r.errors() for n, r in runs.items()}}
