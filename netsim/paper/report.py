"""``report.md``: the paper's claims figure by figure beside what this run measured."""

from __future__ import annotations

import json
import platform
from pathlib import Path

import numpy as np

from netsim import __version__, atomic
from netsim.analysis.rigid import has_truth
from netsim.paper.experiments import RigidRun

__all__ = ["ACCEPTANCE", "CAPTIONS", "summary_rows", "write_report"]

# The targets (docs/rigid-body.md): omega within 0.1 deg, |Omega| within 0.5 %,
# v_T within 0.5 % of the RMS point speed, recursive filtering P, R >= 0.99; the FOE
# from exact flow within 0.5 px (docs/constraint-transforms.md).
ACCEPTANCE = {"omega_deg": 0.1, "magnitude_rel": 0.005, "v_T_rel": 0.005,
              "precision": 0.99, "recall": 0.99, "foe_px": 0.5}


#: The caption of each figure (its alt text in report.md, its caption in report.html).
CAPTIONS = {
    4: "Figure 4: the focus of expansion by two Hough levels: (a) the flow vectors and their "
       "lines, (b) the level-1 maxima on the circle through the origin and the FOE, (c) the "
       "(r, theta) space, (d) the FOE space, (e) the FOE space rescaled; winner and truth "
       "marked",
    6: "Figure 6: Experiment 1, the body's 3-d flow vectors at TIME = 1, 5 and 9",
    7: "Figure 7: Experiment 1, H(omega_y, omega_z) after three frames (a) and after nine frames "
        "in the space rescaled around the maximum (b); winner and truth marked",
    8: "Figure 8: Experiment 1, the (|Omega|, v_Tk) spaces at the third frame (a) and over nine "
        "frames (b); winner and truth marked",
    9: "Figure 9: Experiment 2, the 3-d flow with as many noise vectors as body points",
    10: "Figure 10: Experiment 2, H(omega_y, omega_z), deliberately overexposed to show the "
        "noise's singleton rotation directions",
    11: "Figure 11: Experiment 2, the (|Omega|, v_Tk) spaces with the noise's spurious values",
    12: "Figure 12: Experiment 2, recursive filtering: the vectors satisfying (4.6) with the "
        "found parameters highlighted",
}


def _image(figures: dict, number: int) -> str:
    return f"![{CAPTIONS[number]}]({Path(figures[number]).name})"


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:+.5f}" for x in v) + ")"


def _ok(value: float, key: str) -> str:
    if value is None or not np.isfinite(value):
        return "not found"
    lim = ACCEPTANCE[key]
    good = value >= lim if key in ("precision", "recall") else abs(value) <= lim
    return "ok" if good else "FAILS"


def summary_rows(err: dict) -> list[tuple[str, str, str, str]]:
    """(parameter, truth, estimate, error) rows of one experiment.

    ``err`` is :func:`~netsim.paper.experiments.motion_errors`' dict; every error is
    checked against :data:`ACCEPTANCE` (``ok``, ``FAILS`` or ``not found``).

    Examples
    --------
    >>> from netsim.paper import motion_errors, run_rigid
    >>> run = run_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> rows = summary_rows(run.errors())
    >>> len(rows), [row[3] for row in rows[:3]]
    (7, ['0.0443 deg [ok]', '+0.005 % [ok]', '0.099 % of RMS speed [ok]'])
    >>> rows[-1]
    ('recursive filtering precision / recall', '1 / 1', '1.0000 / 1.0000', '[ok / ok]')
    >>> summary_rows(motion_errors(run.frames[1], run.stimulus))[0][3]  # no axis yet
    'nan deg [not found]'
    """
    if err.get("truth") is None:
        return _rows_without_truth(err)
    t, e = err["truth"], err.get("estimate", {})
    rows = [
        ("omega (axis, sign resolved)", _vec(t["omega"]), _vec(e.get("omega", [np.nan] * 3)),
         f"{err['omega_deg']:.4f} deg [{_ok(err['omega_deg'], 'omega_deg')}]"),
        ("abs(Omega) (rad/frame)", f"{t['magnitude']:.6f}",
         f"{e.get('magnitude', np.nan):.6f}",
         f"{100 * err['magnitude_rel']:+.3f} % [{_ok(err['magnitude_rel'], 'magnitude_rel')}]"),
        # The true v_T at the estimated origin; with no estimate, at the true origin.
        ("v_T at the (4.2) origin", _vec(e.get("v_b_true_at_x_b", t["v_b"])),
         _vec(e.get("v_b", [np.nan] * 3)),
         f"{100 * err['v_T_rel']:.3f} % of RMS speed [{_ok(err['v_T_rel'], 'v_T_rel')}]"),
        ("origin x_b (4.2) at the last frame", _vec(t["x_b"]), _vec(e.get("x_b", [np.nan] * 3)),
         f"{err['x_b_error']:.2e} (world units)"),
        ("screw axis point (nearest x_b)", _vec(t["screw_point"]),
         _vec(e.get("screw_point", [np.nan] * 3)),
         f"axis lines {err['screw_distance']:.2e} apart"),
        ("screw translation along the axis", f"{t['screw_translation']:+.6f}",
         f"{e.get('screw_translation', np.nan):+.6f}",
         f"{err['screw_translation_error']:+.2e}"),
    ]
    return rows + _filtering_row(err, "1 / 1")


def _rows_without_truth(err: dict) -> list[tuple[str, str, str, str]]:
    """:func:`summary_rows` for tracks without the generator's truth: the estimate, no
    error; recursive filtering scored against the labels when the tracks have them."""
    e = err.get("estimate", {})
    none = "no truth"
    rows = [
        ("omega (axis, sign resolved)", none, _vec(e.get("omega", [np.nan] * 3)), "not scored"),
        ("abs(Omega) (rad/frame)", none, f"{e.get('magnitude', np.nan):.6f}", "not scored"),
        ("v_T at the (4.2) origin", none, _vec(e.get("v_b", [np.nan] * 3)), "not scored"),
        ("origin x_b (4.2) at the last frame", none, _vec(e.get("x_b", [np.nan] * 3)),
         "not scored"),
        ("screw axis point (nearest x_b)", none, _vec(e.get("screw_point", [np.nan] * 3)),
         "not scored"),
        ("screw translation along the axis", none,
         f"{e.get('screw_translation', np.nan):+.6f}", "not scored"),
    ]
    return rows + _filtering_row(err, "the labels")


def _filtering_row(err: dict, truth: str) -> list[tuple[str, str, str, str]]:
    """Recursive filtering's precision and recall row, when the members were scored."""
    if not np.isfinite(err.get("precision", np.nan)):
        return []
    return [("recursive filtering precision / recall", truth,
             f"{err['precision']:.4f} / {err['recall']:.4f}",
             f"[{_ok(err['precision'], 'precision')} / {_ok(err['recall'], 'recall')}]")]


def _scored(rows) -> str:
    """How many of the rows scored against the targets met them."""
    scored = [row[3] for row in rows if "[" in row[3]]
    met = sum("FAILS" not in e and "not found" not in e for e in scored)
    return (f"the table below; {met} of {len(scored)} errors scored against the targets "
            "meet them.")


def _table(rows) -> str:
    lines = ["| parameter | truth | estimate | error |", "|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows]
    return "\n".join(lines)


def _choices(run: RigidRun) -> str:
    st = run.stimulus.meta or {}
    cfg = run.sim.experiment.config
    net = run.sim.model.populations
    ax = {n: net[n].axes for n in ("omega", "omega_fine", "Tx", "Tx_fine") if n in net}

    def axis_text(name):
        return ", ".join(f"{a['name']} [{a['range'][0]:g}, {a['range'][1]:g}] x {a['bins']}"
                         for a in ax[name])

    links = run.sim.model.links
    cond = links["omega_votes"].params
    if has_truth(run.stimulus):
        stimulus = [
            f"- body: {st['shape']} of radius {st['size']}, {st['n_body']} points, centre "
            f"{_vec(st['centre'])} (paper convention, eye at z = 1); noise vectors: "
            f"{st['n_noise']} (ratio {st['noise_ratio']:g}), Gaussian velocity noise "
            f"{st['velocity_noise']:g} of the RMS speed {st['rms_speed']:.4f}",
            f"- motion: origin at the viewer at t = 0 (4.2), v_b = "
            f"{_vec(st['truth']['v_b'][0])}, Omega = {_vec(st['truth']['Omega'][0])}, "
            f"dt = {st['dt']:g}, {run.stimulus.n_frames} frames, sampling {st['sampling']}"]
    else:
        labels = run.stimulus.labels
        stimulus = [
            f"- tracks: {run.stimulus.n_points} records over {run.stimulus.n_frames} frames"
            + (f" from `{st['path']}`" if "path" in st else "") + "; no generator truth"
            + ("" if labels is None else
               f"; labels: {int((np.asarray(labels) == 0).sum())} records of body 0")]
    return "\n".join([
        *stimulus,
        f"- omega space: {axis_text('omega')}; rescaled: {axis_text('omega_fine')} "
        f"(gnomonic tangent coordinates around the coarse maximum); pair conditioning kept "
        f"in [{cond.get('min_conditioning', 0):g}, {cond.get('max_conditioning', 1):g}]",
        f"- (|Omega|, v_Tk) spaces: {axis_text('Tx')}; finer: {axis_text('Tx_fine')}",
        f"- recursive filtering tolerance: "
        f"{links['member_votes'].params['tolerance']:g} of the predicted velocities' spread",
        f"- schedule: {cfg['input']['every']} network steps per frame, "
        f"{run.sim.n_steps} steps in {run.seconds:.2f} s",
    ])


def write_report(runs: dict[str, RigidRun], figures: dict, out: Path,
                 seconds: float | None = None, *, foe=None, combined=None) -> Path:
    """Write ``out/report.md`` (figures inline) and ``out/results.json``.

    ``figures`` maps figure numbers 6-12 (and 4 with ``foe``, a
    :class:`~netsim.paper.foe.FoeRun`) to their files (only the names are written, as
    links beside the report).  ``combined``: a
    :class:`~netsim.paper.combined_report.CombinedRun`, whose section
    (:func:`~netsim.paper.combined_report.report_lines`) ends the report.

    Examples
    --------
    >>> import tempfile
    >>> from netsim.paper import run_rigid
    >>> runs = {n: run_rigid(f"configs/{n}.yaml", ["stimulus.n_frames=3"])
    ...         for n in ("experiment1", "experiment2")}
    >>> out = Path(tempfile.mkdtemp())
    >>> figures = {n: out / f"figure{n}.png" for n in range(6, 13)}
    >>> text = write_report(runs, figures, out).read_text(encoding="utf-8")
    >>> text.count("| parameter | truth | estimate | error |"), "FAILS" in text
    (2, False)
    >>> sorted(json.loads((out / "results.json").read_text()))
    ['experiment1', 'experiment2']
    """
    out = Path(out)
    errs = {name: run.errors() for name, run in runs.items()}
    own = [name for name, run in runs.items() if not has_truth(run.stimulus)]
    e1, e2 = errs["experiment1"], errs["experiment2"]
    r1, r2 = runs["experiment1"], runs["experiment2"]
    first = next((f for f in r1.frames if f.estimate.omega_folded is not None), r1.frames[-1])
    f7a = float(np.max(first.spaces["omega"]))
    e2_noise_votes = float(1.0 - np.max(r2.frames[-1].spaces["omega"]))
    f12 = r2.final
    n_kept = int((f12.members > 0.5).sum()) if f12.members is not None else 0
    text = [
        "# Ballard & Kimball, Rigid Body Motion from Depth and Optical Flow: reproduction",
        "",
        f"Written by `netsim figures` (netsim {__version__}, Python "
        f"{platform.python_version()})" + (f" in {seconds:.1f} s" if seconds else "") + ".",
        "Experiments 1 and 2 run through `networks/rigid_motion.yaml` (configs "
        f"`{_shown(r1.config)}`, `{_shown(r2.config)}`); every number below is "
        "read from the network's readouts at the last frame.",
        *(["", f"The stimuli of {', '.join(own)} carry no generator truth (tracks of your "
            "own): their estimates are reported and not scored against the paper's "
            "targets; recursive filtering is scored against the tracks' labels where "
            "they have them."] if own else []),
        "",
        "## Summary: Experiment 1 " + ("(noise-free, nine frames)" if "experiment1" not in own
                                        else f"(your tracks: {_records(r1)})"),
        "",
        "Paper: the parameters of a rigid body fixed a priori are detected from its 3-d "
        "flow: a single maximum in H(omega) (Figure 7), then |Omega| and v_T by the "
        "decomposition (Figure 8); no numbers are given.  Measured: "
        + _scored(summary_rows(e1)),
        "",
        _table(summary_rows(e1)),
        "",
        "## Summary: Experiment 2 " + ("(1:1 random noise vectors, nine frames)"
                                        if "experiment2" not in own
                                        else f"(your tracks: {_records(r2)})"),
        "",
        "Paper: with about as many noise vectors as the body's, 'the techniques are "
        "extremely noise insensitive', and recursive filtering selects a noise vector "
        "with 'very low' probability; no numbers are given.  Measured: "
        + _scored(summary_rows(e2)),
        "",
        _table(summary_rows(e2)),
        "",
        "Targets: omega within 0.1 deg, |Omega| within 0.5 %, v_T within 0.5 % of the "
        "body's RMS point speed, recursive filtering precision and recall >= 0.99.  v_T is "
        "the velocity of the body point at the origin the network advanced by (4.2) "
        "(x_b(t) = x_b(0) + t v_b from the viewer's origin); the screw axis is the "
        "description the paper wished for (its point nearest x_b, and the slide along it).",
        "",
        "## Choices the paper leaves open",
        "",
        "Experiment 1:",
        _choices(r1),
        "",
        "Experiment 2: the same, with the noise above.",
        _choices(r2),
        "",
        "## Figure by figure",
        "",
        *(_foe_section(foe, figures) if foe is not None else []),
        "### Figure 6: the 3-d flow of Experiment 1",
        "",
        "Paper: 3-d flow vectors generated from a rigid body whose parameters were fixed a "
        "priori, used as the input.  Here: the body's tracks at three of the nine frames.",
        "",
        _image(figures, 6),
        "",
        "### Figure 7: H(omega_1, omega_2)",
        "",
        "Paper: a single maximum after the first three frames (7a); after nine frames, with "
        "the space rescaled to be finer around the maximum (7b).  Measured: after TIME = "
        f"{first.index + 1} the maximum holds {100 * f7a:.1f} % of all votes (C at the "
        "peak; noise-free pairs agree exactly, the corrected (4.4) gives one bin); "
        + _axis_sentence(e1),
        "",
        _image(figures, 7),
        "",
        "### Figure 8: the (|Omega|, v_Tk) spaces",
        "",
        "Paper: the four-parameter space as three two-parameter spaces (|Omega|, v_Tx), "
        "(|Omega|, v_Ty), (|Omega|, v_Tz), at the third frame with omega known (8a) and "
        "over nine frames (8b).  Measured: the three |Omega| agree to "
        f"{_spread(e1):.2e} rad/frame; " + _translation_sentence(e1),
        "",
        _image(figures, 8),
        "",
        "### Figures 9-11: Experiment 2",
        "",
        "Paper: noise vectors about as many as the body's; the techniques are 'extremely "
        "noise insensitive' (no numbers given); Figure 10 overexposed to show the noise's "
        "singleton rotation directions, Figure 11 spurious (|Omega|, v_T) values.  "
        f"Measured: {_records(r2)}; the coarse omega maximum still holds "
        f"{100 * (1 - e2_noise_votes):.1f} % of the votes after nine frames; "
        + _errors_sentence(e2),
        "",
        _image(figures, 9),
        "",
        _image(figures, 10),
        "",
        _image(figures, 11),
        "",
        "### Figure 12: recursive filtering",
        "",
        "Paper: each vector tested against (4.6) with the found parameters; 'naturally a "
        "noise vector could be selected in this manner, but the probability of this "
        "happening is very low'.  Measured at the last frame: the network's `members` "
        f"population keeps {n_kept} of {len(f12.members) if f12.members is not None else 0}"
        " vectors" + (f": precision {e2['precision']:.4f}, recall {e2['recall']:.4f} "
                      "against the " + ("generator's" if e2.get("truth") else "tracks'")
                      + " labels." if np.isfinite(e2.get("precision", np.nan))
                      else " (the tracks have no labels to score them against)."),
        "",
        _image(figures, 12),
        "",
    ]
    results = dict(errs)
    if foe is not None:
        results["figure4"] = {"config": foe.config, "error_px": foe.error_px(),
                              "truth": foe.truth, "estimate": foe.estimate}
    if combined is not None:
        from netsim.paper.combined_report import report_lines

        text += report_lines(combined, figures)
        results["combined"] = combined.summary()
    path = out / "report.md"
    atomic.write_text(path, "\n".join(text))
    atomic.write_text(out / "results.json", json.dumps(_plain(results), indent=2) + "\n")
    return path


def _shown(config: str) -> str:
    """A config's path as the report shows it: from the shipped folder as
    ``configs/NAME.yaml``, else as given."""
    path = Path(config)
    return f"configs/{path.name}" if path.parent.name == "configs" and \
        path.parent.parent.joinpath("networks").is_dir() else str(config)


def _axis_sentence(err: dict) -> str:
    """Figure 7's measured axis: its error, or the estimate when there is no truth."""
    if err.get("truth") is not None:
        return f"the rescaled space puts the axis {err['omega_deg']:.4f} deg from the truth."
    omega = err.get("estimate", {}).get("omega")
    return ("the rescaled space found no axis." if omega is None else
            f"the rescaled space puts the axis at {_vec(omega)} (no truth to score it).")


def _translation_sentence(err: dict) -> str:
    """Figure 8's measured |Omega| and v_T: errors, or the estimate without truth."""
    if err.get("truth") is not None:
        return (f"|Omega| error {100 * err['magnitude_rel']:+.3f} %, v_T error "
                f"{100 * err['v_T_rel']:.3f} % of the RMS speed.  The nine-frame coarse sums "
                "(8b, origin advanced by (4.2) so that every frame votes for the same v_b) "
                f"put v_b {100 * err.get('v_T_frames_rel', np.nan):.2f} % of the RMS speed "
                "from the truth: that is their bin size; the numbers above come from the "
                "finer spaces.")
    e = err.get("estimate", {})
    if "magnitude" not in e:
        return "no motion was found."
    return (f"|Omega| = {e['magnitude']:.6f} rad/frame, v_b = {_vec(e['v_b'])} per frame "
            f"at x_b = {_vec(e['x_b'])} (no truth to score them).")


def _errors_sentence(err: dict) -> str:
    """Experiment 2's measured errors, or its estimate without truth."""
    if err.get("truth") is not None:
        return (f"omega error {err['omega_deg']:.4f} deg, |Omega| "
                f"{100 * err['magnitude_rel']:+.3f} %, v_T {100 * err['v_T_rel']:.3f} % of "
                "the RMS speed.")
    return _translation_sentence(err)


def _records(run: RigidRun) -> str:
    """What the run's stimulus holds per frame, in words."""
    meta = run.stimulus.meta or {}
    if "n_noise" in meta and "n_body" in meta:
        return f"{meta['n_noise']} noise vectors per frame beside {meta['n_body']} body points"
    return f"{run.stimulus.n_points} records per frame"


def _foe_section(foe, figures: dict) -> list[str]:
    """Figure 4's section: the paper's claim beside what the FOE network measured."""
    st = foe.sim.stimulus.meta
    lines = foe.sim.model.populations["lines"].axes
    space = foe.sim.model.populations["foe"].axes
    fine = foe.sim.model.populations["foe_fine"].axes
    err = foe.error_px()
    t, e = foe.truth, foe.estimate
    found = "not found" if e is None else f"({e[0]:.3f}, {e[1]:.3f}) px"
    return [
        "### Figure 4: the focus of expansion (Section 3)",
        "",
        "Paper: under pure translation the flow is radially outward from the focus of "
        "expansion; two levels of constraint transform find it: each flow vector maps to "
        "one point (r, theta) of line space, radial flow forms a circle of local maxima "
        "through the origin there, and each maximum votes in (a, b) along r/2 = a cos(theta) "
        "+ b sin(theta), the FOE at (2a, 2b); no numbers are given.  Measured: "
        f"`{Path(foe.config).name}` through `networks/foe.yaml` ({foe.sim.n_steps} steps, "
        f"{foe.seconds:.2f} s): {foe.n_vectors()} flow vectors ({_scene(st)}, exact flow) leave "
        f"{foe.n_line_peaks()} level-1 maxima; the true FOE ({t[0]:.2f}, {t[1]:.2f}) px, "
        f"found {found}: error {err:.3f} px [{_ok(err, 'foe_px')}: target "
        f"{ACCEPTANCE['foe_px']:g} px].  Choices: the angle convention tan(theta) = -u/v "
        "(the paper's u/v measures "
        f"theta from the line, not its normal); r over {_axis(lines[0])}, theta over "
        f"{_axis(lines[1])}; the FOE space {_axis(space[0])} each way, then "
        f"{_axis(fine[0])} around its maximum (every vector's line again).",
        "",
        _image(figures, 4),
        "",
    ]


def _scene(meta: dict) -> str:
    """The FOE stimulus in words (random points or a plane approach)."""
    if "depth_range" in meta:
        lo, hi = meta["depth_range"]
        return f"{meta.get('n_points')} points at random depths {lo:g}-{hi:g}"
    return f"an approach to a plane at depth {meta['depth']:g}" if "depth" in meta else \
        "the config's stimulus"


def _axis(a: dict) -> str:
    lo, hi, n = float(a["range"][0]), float(a["range"][1]), int(a["bins"])
    return f"[{lo:.4g}, {hi:.4g}] {a.get('units', '')} in {n} bins ({(hi - lo) / (n - 1):.3g})"


def _spread(err: dict) -> float:
    mags = err.get("estimate", {}).get("magnitudes")
    if not mags:
        return float("nan")
    m = np.abs(np.asarray(mags))
    return float(m.max() - m.min())


def _plain(x):
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, np.bool_):
        return bool(x)
    return x
