"""Figure 4 of Ballard & Kimball (Section 3): the focus of expansion by two Hough levels.

:func:`run_foe` runs a shipped FOE config (``networks/foe.yaml``: flow vectors -> lines
(r, theta), ``r = x cos(theta) + y sin(theta)``, ``tan(theta) = -u/v`` -> the FOE (a, b)
with ``r/2 = a cos(theta) + b sin(theta)``, FOE = (2a, 2b)) for its pipeline depth and
keeps the simulator; every number of the figure and the report is read from the network's
populations and its readout ``foe_star``.  ``netsim figures`` runs ``foe_points`` (2,000
points at random depths, exact flow: about 0.2 s).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["FoeRun", "find_foe_config", "run_foe"]

#: The config ``netsim figures`` runs for Figure 4 (in the experiments' folder, else shipped).
FOE_CONFIG = "foe_points.yaml"


@dataclass
class FoeRun:
    """One run of an FOE config: the stepped simulator, the truth and the readout."""

    name: str
    config: str
    sim: object
    seconds: float

    @property
    def truth(self) -> np.ndarray | None:
        """The true FOE (x, y) in px, when the stimulus knows it."""
        t = (self.sim.stimulus.meta or {}).get("truth") or {}
        return np.array([t["foe_x"], t["foe_y"]], float) if "foe_x" in t else None

    @property
    def estimate(self) -> np.ndarray | None:
        """The network's FOE (readout ``foe_star``: the coarse maximum plus the fine offset)."""
        ro = self.sim.model.readouts["foe_star"].read()
        return np.asarray(ro.best, float) if ro.found else None

    @property
    def coarse(self) -> np.ndarray | None:
        """The coarse level-2 maximum (readout ``foe_coarse_star``)."""
        ro = self.sim.model.readouts["foe_coarse_star"].read()
        return np.asarray(ro.best, float) if ro.found else None

    def error_px(self) -> float:
        """|found - true FOE| in px (NaN when either is missing)."""
        if self.truth is None or self.estimate is None:
            return float("nan")
        return float(np.hypot(*(self.estimate - self.truth)))

    def n_vectors(self) -> int:
        """Flow vectors that vote (speed above the line relation's ``min_speed``)."""
        flow = self.sim["flow"]
        speed = np.hypot(flow.field("u"), flow.field("v"))
        return int((speed > float(self.sim.model.links["line_votes"].params["min_speed"])).sum())

    def n_line_peaks(self) -> int:
        """Units of the level-1 winner-take-all population ``line_peaks`` still active."""
        p = self.sim.model.populations["line_peaks"]
        return int((p.state[p.index["output"]] > 0).sum())


def find_foe_config(folder: str | Path | None = None) -> Path:
    """:data:`FOE_CONFIG` in ``folder`` (the experiments' folder), else the shipped one.

    Examples
    --------
    >>> find_foe_config("configs").as_posix()
    'configs/foe_points.yaml'
    """
    from netsim.shipped import shipped_dir

    for base in ([Path(folder)] if folder is not None else []) + [shipped_dir() / "configs"]:
        if (base / FOE_CONFIG).is_file():
            return base / FOE_CONFIG
    return shipped_dir() / "configs" / FOE_CONFIG


def run_foe(config: str | Path, overrides=()) -> FoeRun:
    """Load an FOE config (``networks/foe.yaml``) and step it for its ``run.steps`` (the
    pipeline depth: lines, their peaks, coarse FOE votes, its peak, fine votes).

    Examples
    --------
    >>> run = run_foe("configs/foe_points.yaml")
    >>> run.sim.n_steps, run.truth.tolist(), run.error_px() < 0.1
    (5, [50.0, 75.0], True)
    """
    import netsim

    start = time.perf_counter()
    sim = netsim.load(config, list(overrides))
    sim.step(int(sim.experiment.config["run"]["steps"]))
    return FoeRun(sim.experiment.name, str(config), sim, time.perf_counter() - start)
