"""``netsim figures --combined``: the combined flow-and-motion network in the report.

:func:`run_combined` runs ``configs/combined_<scene>.yaml`` (``networks/combined.yaml``)
twice for the same number of steps, with the feedback (masks onto the smoothing links and
the votes) and without it (``populations.gate.unit.enabled=false``, the network otherwise
unchanged), recording the curves of :func:`netsim.paper.combined.run_curves`.  Everything
the report says is measured on these two runs: the boundary-band and interior endpoint
error of ``flow0`` against the scene's exact flow, the motion errors of the readouts, the
``members`` segmentation's IoU, the links the masks deleted.
:func:`write_combined_figures` draws the Figure 5 counterpart, the segmentation overlay and
the convergence curves; :func:`report_lines` is the report's section, each acceptance
target of issue 10 beside the number measured and "FAILS" where it is not met.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from netsim.shipped import COMBINED_NETWORKS

__all__ = ["ACCEPTANCE", "CombinedRun", "report_lines", "run_combined", "summary_line",
           "write_combined_figures"]

#: Issue 10's acceptance on the combined network: the boundary-band endpoint error with
#: feedback at least 30 % below the run without, the interior no more than 2 % above;
#: from image-derived flow the axis within 2 deg, |Omega| within 3 %, v_T within 3 % of the
#: RMS point speed, the segmentation IoU at least 0.9.
ACCEPTANCE = {"band_change": -0.30, "interior_change": 0.02, "axis_deg": 2.0,
              "magnitude_rel": 0.03, "v_T_rel": 0.03, "iou": 0.9}

#: The captions of the three figures (alt text in report.md, caption in report.html).
CAPTIONS = {
    5: "Figure 5 counterpart: the records consistent with the found motion dark, the "
       "smoothing links the masks deleted red (combined network, with feedback)",
    "segmentation": "Segmentation: the network's members (the records satisfying (4.6)) "
                    "over the frame, with the true outline of each body",
    "convergence": "Convergence with and without feedback: boundary and interior endpoint "
                   "error, axis error, deleted links against step",
}
FILES = {5: "figure5.png", "segmentation": "combined_segmentation.png",
         "convergence": "combined_convergence.png"}


@dataclass
class CombinedRun:
    """The two runs (feedback on and off) and their curves."""

    scene: str
    config: str
    overrides: list
    steps: int
    curves: dict  # {"feedback": run_curves(...), "no feedback": ...}, without "sim"
    sims: dict    # the same keys: the simulators after the run
    seconds: float
    errors: dict = field(default_factory=dict)  # per key: flow, motion, IoU, deleted

    @property
    def sim(self):
        """The feedback run (its resolved config goes under Figure 5 in report.html)."""
        return self.sims["feedback"]

    def summary(self) -> dict:
        """The measured numbers, the relative changes and the acceptance verdicts."""
        on, off = self.errors["feedback"], self.errors["no feedback"]
        out = {"scene": self.scene, "steps": self.steps, "feedback": on, "no_feedback": off,
               "band_change": on["band"] / off["band"] - 1.0,
               "interior_change": on["interior"] / off["interior"] - 1.0,
               "image_size": list(self.sim.stimulus.meta["labels"][0].shape),
               "rotation_deg_per_frame": on["rotation_deg_per_frame"]}
        out["met"] = {k: _met(k, out[k] if k.endswith("change") else on[k])
                      for k in ACCEPTANCE}
        return out


def _met(key: str, value: float) -> bool:
    if value is None or not np.isfinite(value):
        return False
    return value >= ACCEPTANCE[key] if key == "iou" else value <= ACCEPTANCE[key]


#: The one-body combined networks ``netsim figures --combined-network`` may name
#: (``networks/<name>.yaml``; docs/combined.md).
NETWORKS = COMBINED_NETWORKS


def run_combined(scene: str = "one_body", *, size: int | None = None,
                 steps: int | None = None, every: int = 10, progress: bool = False,
                 overrides=(), network: str | None = None) -> CombinedRun:
    """Run ``configs/combined_<scene>.yaml`` with and without feedback for ``steps`` steps
    (default: the config's ``run.steps``), at ``size`` x ``size`` px (default: the
    config's 128; the focal length follows, :func:`~netsim.paper.combined.size_overrides`),
    recording the curves every ``every`` steps; ``network``: one of :data:`NETWORKS`
    instead of the config's (``networks/combined.yaml``).

    Examples
    --------
    >>> run = run_combined(size=32, steps=4, every=2)
    >>> run.curves["feedback"]["step"].tolist(), sorted(run.summary()["met"])[:2]
    ([2, 4], ['axis_deg', 'band_change'])
    """
    import netsim
    from netsim.paper.combined import (
        FEEDBACK_OFF,
        deleted_links,
        flow_errors,
        motion_errors,
        run_curves,
        segmentation_iou,
        size_overrides,
    )
    from netsim.shipped import shipped_dir

    config = shipped_dir() / "configs" / f"combined_{scene}.yaml"
    extra = list(overrides)
    if network is not None:
        if network not in NETWORKS:
            from netsim.errors import NetsimError

            raise NetsimError(f"network {network!r} is not a one-body combined network; "
                              f"expected one of {', '.join(NETWORKS)}", key="--combined-network")
        extra = [f"network=../networks/{network}.yaml", *extra]
    if size is not None:
        extra = [f"stimulus.image_size=[{size}, {size}]", f"stimulus.focal_length={size}"] \
            + size_overrides(size, size, size) + extra
    if steps is None:
        steps = int(netsim.load(config, extra).experiment.config["run"]["steps"])
    start = time.perf_counter()
    curves, sims, errors = {}, {}, {}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=2, unit="run", desc=f"combined {scene}", leave=False)
    for key, more in (("feedback", []), ("no feedback", [FEEDBACK_OFF])):
        c = run_curves(str(config), steps, extra + more, every)
        sim = c.pop("sim")
        curves[key], sims[key] = c, sim
        errors[key] = dict(flow_errors(sim), deleted=deleted_links(sim),
                           iou=segmentation_iou(sim), **motion_errors(sim))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return CombinedRun(scene, str(config), extra, steps, curves, sims,
                       time.perf_counter() - start, errors)


def write_combined_figures(run: CombinedRun, out: Path) -> dict:
    """The Figure 5 counterpart, the segmentation overlay and the convergence curves as
    PNG in ``out``; returns {key: path} with the keys of :data:`CAPTIONS`.

    Examples
    --------
    Skipped: two runs of the combined network and three figures (about 10 s;
    ``tests/paper/test_combined_report.py`` runs it).

    >>> import tempfile
    >>> run = run_combined(size=32, steps=4, every=2)  # doctest: +SKIP
    >>> paths = write_combined_figures(run, Path(tempfile.mkdtemp()))  # doctest: +SKIP
    >>> {k: p.name for k, p in paths.items()}  # doctest: +SKIP
    {5: 'figure5.png', 'segmentation': 'combined_segmentation.png',
     'convergence': 'combined_convergence.png'}
    """
    import matplotlib.pyplot as plt

    from netsim.paper.figures import _finish
    from netsim.viz.combined import (
        plot_convergence,
        plot_recursive_filtering,
        plot_segmentation,
    )

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sim = run.sim
    frame = sim.stimulus.frames[0]
    gate = sim["gate"]
    paths = {}
    from netsim.viz.combined import deleted_segments

    fig, ax = plt.subplots(figsize=(6, 6.3))
    n = len(deleted_segments(sim.model.links["avg0"]))
    plot_recursive_filtering(frame, gate.field("marks") > 0.5, sim.model.links["avg0"],
                             ax=ax, axes_in_px=True,
                             title=f"Figure 5 counterpart ({run.scene}, step {sim.n_steps}, "
                                   f"with feedback):\nthe records consistent with the motion "
                                   f"dark, {n} smoothing links deleted (red)")
    ax.title.set_fontsize(9)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.08, top=0.9)
    paths[5] = _finish(fig, out / FILES[5], 100)
    labels = sim.stimulus.meta["labels"][0]
    fig, axs = plt.subplots(1, 2, figsize=(11, 5.5))
    for ax, key in zip(axs, ("feedback", "no feedback")):
        s = run.sims[key]
        m = s.model.populations["members"]
        plot_segmentation(frame, (m.state[m.index["output"]] > 0.5).reshape(labels.shape),
                          labels, ax=ax,
                          title=f"{key}: IoU {run.errors[key]['iou']:.3f} (body 1)")
    fig.suptitle(f"Segmentation after {sim.n_steps} steps ({run.scene})", fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.09, top=0.86, wspace=0.25)
    paths["segmentation"] = _finish(fig, out / FILES["segmentation"], 100)
    fig = plot_convergence(run.curves, fig=plt.figure(figsize=(10, 6.5)),
                           targets=True)
    fig.suptitle(f"Convergence with and without feedback ({run.scene}, same steps)",
                 fontsize=10)
    fig.subplots_adjust(top=0.93)
    paths["convergence"] = _finish(fig, out / FILES["convergence"], 100)
    return paths


def _pct(x: float) -> str:
    return "nan" if not np.isfinite(x) else f"{100 * x:+.1f} %"


def report_lines(run: CombinedRun, figures: dict) -> list[str]:
    """The report's section on the combined network (Markdown lines): what was run, the
    acceptance table (target, measured with feedback, without, verdict), where the paper's
    claim fails, and the three figures with their "Paper: ... Measured: ..." paragraphs.

    Examples
    --------
    Skipped as :func:`write_combined_figures`' example (about 10 s).

    >>> import tempfile
    >>> run = run_combined(size=32, steps=4, every=2)  # doctest: +SKIP
    >>> out = Path(tempfile.mkdtemp())
    >>> text = "\\n".join(report_lines(run, write_combined_figures(run, out)))  # doctest: +SKIP
    >>> text.count("| target |"), "figure5.png" in text  # doctest: +SKIP
    (1, True)
    """
    s = run.summary()
    on, off = s["feedback"], s["no_feedback"]
    met = s["met"]

    def verdict(key):
        return "ok" if met[key] else "FAILS"

    h, w = s["image_size"]
    rows = [
        ("boundary-band EPE, feedback vs without", "<= -30 %",
         f"{on['band']:.3f} px", f"{off['band']:.3f} px", _pct(s["band_change"]),
         verdict("band_change")),
        ("interior EPE, feedback vs without", "<= +2 %", f"{on['interior']:.3f} px",
         f"{off['interior']:.3f} px", _pct(s["interior_change"]), verdict("interior_change")),
        ("axis omega (body 1)", "<= 2 deg", f"{on['axis_deg']:.2f} deg",
         f"{off['axis_deg']:.2f} deg", "", verdict("axis_deg")),
        ("abs(Omega) (body 1)", "<= 3 %", _pct(on["magnitude_rel"]).lstrip("+"),
         _pct(off["magnitude_rel"]).lstrip("+"), "", verdict("magnitude_rel")),
        ("v_T, of the RMS point speed", "<= 3 %", _pct(on["v_T_rel"]).lstrip("+"),
         _pct(off["v_T_rel"]).lstrip("+"), "", verdict("v_T_rel")),
        ("segmentation IoU (members vs body 1)", ">= 0.9", f"{on['iou']:.3f}",
         f"{off['iou']:.3f}", "", verdict("iou")),
        ("smoothing links deleted (avg0)", "", f"{on['deleted']}", f"{off['deleted']}", "",
         ""),
    ]
    table = ["| quantity | target | with feedback | without | change | verdict |",
             "|---|---|---|---|---|---|"]
    table += ["| " + " | ".join(r) + " |" for r in rows]
    failed = [r[0] for r, k in zip(rows, ACCEPTANCE) if not met[k]]
    claim = ("**The paper's claim fails here** on: " + "; ".join(failed) + "."
             if failed else "Every acceptance target is met on this scene.")
    name = Path(run.config).name
    net = next((o.split("=", 1)[1] for o in run.overrides if o.startswith("network=")),
               "combined.yaml")
    return [
        "## The combined flow-and-motion network (`netsim figures --combined`)",
        "",
        f"`{name}` through `networks/{Path(net).name}`: {h} x {w} px, "
        f"{on['rotation_deg_per_frame']:.2f} deg of rotation per frame, {run.steps} steps, "
        "once with the feedback (the members' masks cut the Horn-Schunck smoothing links "
        "and gate the votes) and once without (`populations.gate.unit.enabled=false`, the "
        f"network otherwise unchanged); {run.seconds:.1f} s.  Every number below is measured "
        "on these two runs against the scene's exact flow, labels and motion.",
        "",
        *table,
        "",
        claim + "  `docs/combined.md` explains the failures, measured (the acceleration "
        "method needs better flow than Horn-Schunck gives; the sweep of the rotation per "
        "frame, `configs/sweeps/combined_rotation*.yaml`, shows where it stops working).",
        "",
        "### Figure 5: recursive filtering",
        "",
        "Paper: 'dark points have flow measurements which have the same rigid body "
        "parameters'; the smoothing links between them and their other neighbours are "
        "deleted, so that relaxation no longer averages across the boundary (described, "
        "not implemented: 'this part is currently not implemented').  Measured: the masks "
        f"deleted {on['deleted']} smoothing links of `avg0`; the boundary-band error "
        f"changed by {_pct(s['band_change'])} against the run without feedback "
        f"({on['band']:.3f} px against {off['band']:.3f} px; target -30 %: "
        f"{verdict('band_change')}).",
        "",
        f"![{CAPTIONS[5]}]({Path(figures[5]).name})",
        "",
        "### Segmentation",
        "",
        "Paper: the records consistent with the found parameters are the body (the "
        "recursive-filtering test, Figure 12 from 3-d flow).  Measured: the `members` "
        f"population against body 1's pixels, IoU {on['iou']:.3f} with feedback, "
        f"{off['iou']:.3f} without (target 0.9: {verdict('iou')}); the axis "
        f"{on['axis_deg']:.2f} deg from the truth (target 2 deg: {verdict('axis_deg')}).",
        "",
        f"![{CAPTIONS['segmentation']}]({Path(figures['segmentation']).name})",
        "",
        "### Convergence with and without feedback",
        "",
        "Paper: the interior flow converges first, gives approximate parameters, whose "
        "masks then stop smoothing across the object boundaries.  Measured: at step "
        f"{run.steps} the band error is {on['band']:.3f} px with feedback and "
        f"{off['band']:.3f} px without, the interior {on['interior']:.3f} px and "
        f"{off['interior']:.3f} px ({_pct(s['interior_change'])}, target at most +2 %: "
        f"{verdict('interior_change')}).",
        "",
        f"![{CAPTIONS['convergence']}]({Path(figures['convergence']).name})",
        "",
    ]


def summary_line(summary: dict) -> str:
    """One line for ``netsim figures --combined``'s output.

    Examples
    --------
    >>> summary_line({"scene": "one_body", "band_change": -0.01, "interior_change": 0.02,
    ...               "feedback": {"axis_deg": 60.0, "iou": 0.1},
    ...               "met": {"band_change": False, "iou": False}})
    ... # doctest: +NORMALIZE_WHITESPACE
    'combined one_body: band EPE -1.0 %, interior +2.0 %, axis 60.00 deg,
     IoU 0.100; 0 of 2 targets met'
    """
    met = summary["met"]
    return (f"combined {summary['scene']}: band EPE {_pct(summary['band_change'])}, "
            f"interior {_pct(summary['interior_change'])}, axis "
            f"{summary['feedback']['axis_deg']:.2f} deg, IoU {summary['feedback']['iou']:.3f}; "
            f"{sum(met.values())} of {len(met)} targets met")
