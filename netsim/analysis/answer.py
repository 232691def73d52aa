"""What a run found, said in physical units, with its errors and warnings.

:func:`answer` is what ``netsim run`` prints and writes to ``result.json`` beside the raw
readouts:

``estimate``
    One entry per *final* readout (one that no link of the network reads: ``foe_star``,
    ``tta_star``, ...) with its best value on each axis in the axis's units; for a
    rigid-motion network also ``rigid``: omega, |Omega|, x_b, v_b, the screw axis and the
    members (:func:`netsim.analysis.rigid.estimate_dict`); for a several-bodies network
    ``bodies``: the number found and each body's parameters, screw axis and members
    (:func:`netsim.analysis.bodies.read_bodies`).
``errors``
    Against the stimulus's truth where it has one: per readout axis, and the rigid
    motion's (:func:`netsim.analysis.rigid.motion_errors`); per body, matched by its
    members' labels (:func:`netsim.analysis.bodies.body_errors`: duplicates, phantoms,
    missed bodies, precision, recall and IoU of the segments).
``warnings``
    A space whose winner sits on the edge of an axis, within the readout's refinement
    radius of it (the truth may lie outside the range: widen it, or size it from the
    data), or that holds almost no votes (fewer than ``min_votes``): each names the
    population, the axis and the setting to change.
"""

from __future__ import annotations

import math

import numpy as np

#: A space with fewer votes than this (the sum of its accumulator's H) is "almost empty".
DEFAULT_MIN_VOTES = 3.0
#: Along an axis where the bin farthest from the winner still holds this fraction of its
#: votes, the space is a ridge, not a peak: no edge warning (:func:`space_warnings`).
DEFAULT_RIDGE = 0.5


def final_readouts(model) -> list[str]:
    """Readout families no link reads: the network's answers.

    Examples
    --------
    >>> import netsim
    >>> final_readouts(netsim.load("configs/tta_plane.yaml").model)
    ['tta_star']
    """
    read = set()
    for link in model.links.values():
        read |= set(getattr(link, "readouts", {}) or {})
    for ro in model.readouts.values():
        if ro.offset_by is not None:
            read.add(ro.offset_by.name)
    return [n for n in model.readouts if n not in read]


def _axis_units(model, ro) -> list[tuple[str, str]]:
    # An offset readout reports on its base's axes.
    return [(a["name"], a.get("units", "") or "") for a in ro.base.source.axes]


def space_warnings(model, min_votes: float = DEFAULT_MIN_VOTES,
                   ridge: float = DEFAULT_RIDGE) -> list[dict]:
    """Warnings for the spaces behind every readout: a winner on an edge, almost no votes.

    An edge is not warned of on an axis whose range covers the domain the relations
    voting into the space declare (``domain``, :class:`netsim.relations.RelationInfo`:
    the coarse omega spaces' unit-vector components, [-1, 1]), nor along a ridge: where,
    through the winner, the bin of that axis farthest from it still holds at least
    ``ridge`` of the winner's votes (flat vote lines, e.g. a (|Omega|, v_Tk) space whose
    k-th component does not depend on |Omega|: any bin along the ridge could win, and
    the estimate takes that value from the other spaces).

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/foe_points.yaml", ["populations.foe.axes.0.range=[0, 40]",
    ...                                              "populations.foe_peaks.axes.0.range=[0, 40]"])
    >>> sim.step(5)
    >>> [(w["kind"], w["population"], w["axis"]) for w in space_warnings(sim.model)]
    [('edge', 'foe_peaks', 'foe_x')]
    """
    out = []
    for name, ro in model.readouts.items():
        pop = ro.values_pop
        key = "potential" if "potential" in pop.index else pop.fields[ro.values_field]
        total = float(np.nansum(pop.state[pop.index[key]]))
        r = ro.read()
        setting = f"populations.{ro.source.name}.axes"
        if total < min_votes or not r.found:
            out.append({
                "kind": "empty", "readout": name, "population": pop.name, "axis": None,
                "votes": total,
                "message": f"space '{pop.name}' (readout {name}) holds "
                           f"{'no' if total <= 0 else f'only {total:.3g}'} votes"
                           f"{'' if r.found else ' and no winner'}: the data may lie outside "
                           f"its ranges ({setting}), or nothing reached it (check the links "
                           f"into '{pop.name}')"})
            continue
        # Within the refinement window of an edge: the window is cut there, and a winner
        # there is where votes from beyond the range pile up.  Not on an axis whose range
        # holds every value its relations can vote (a unit vector's components), nor along
        # a ridge (the votes do not resolve that axis: its value comes from elsewhere).
        margin = max(1, ro.radius)
        covered = _covered_axes(model, ro.source)
        H = ro.source.state[ro.source.index["potential"]] \
            if "potential" in ro.source.index else None
        for i, (b, a) in enumerate(zip(r.bins[0], ro.source.axes)):
            if i in covered or (H is not None and _ridge(H, r.bins[0], i, ridge)):
                continue
            if a["bins"] > 2 * margin + 2 and (b <= margin or b >= a["bins"] - 1 - margin):
                side = "low" if b <= margin else "high"
                lo, hi = a["range"]
                out.append({
                    "kind": "edge", "readout": name, "population": ro.source.name,
                    "axis": a["name"], "side": side,
                    "message": f"the winner of '{ro.source.name}' (readout {name}) is on the "
                               f"{side} edge of axis {a['name']} (range [{lo:g}, {hi:g}]): the "
                               f"truth may lie outside; widen {setting}.{i}.range, or size "
                               f"it from the data (docs/your-data.md)"})
    return out


def _covered_axes(model, pop) -> set[int]:
    """Axes of ``pop`` whose range covers the domain every constraint family voting into
    it declares (none when a family declares none)."""
    out: set[int] | None = None
    for link in model.links.values():
        info = getattr(link, "info", None)
        if getattr(link, "target", None) is not pop or info is None or \
                not hasattr(info, "domain"):
            continue
        dom = info.domain(link.params) if info.domain is not None else None
        axes = set()
        for i, (lo, hi) in (dom or {}).items():
            a = pop.axes[i]
            half = (a["range"][1] - a["range"][0]) / max(1, a["bins"] - 1) / 2
            if a["range"][0] <= lo + half and a["range"][1] >= hi - half:
                axes.add(i)
        out = axes if out is None else out & axes
    return out or set()


def _ridge(H: np.ndarray, bins, axis: int, ridge: float) -> bool:
    """Whether, through the winner at ``bins``, the bin of ``axis`` farthest from it
    holds at least ``ridge`` of the winner's value."""
    b = [int(x) for x in bins]
    peak = float(H[tuple(b)])
    if not peak > 0:
        return False
    b[axis] = 0 if b[axis] >= H.shape[axis] / 2 else H.shape[axis] - 1
    return float(H[tuple(b)]) >= ridge * peak


def answer(sim, min_votes: float = DEFAULT_MIN_VOTES) -> dict:
    """The run's estimate in physical units, its errors against the truth, and warnings.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/foe_points.yaml")
    >>> sim.step(5)
    >>> a = answer(sim)
    >>> a["estimate"]["foe_star"]["units"], a["warnings"]
    (['px', 'px'], [])
    >>> round(a["errors"]["foe_star"]["error_norm"], 3)
    0.014
    """
    from netsim.builder.links.readout import readout_report

    report = readout_report(sim.model, getattr(sim, "stimulus", None))
    estimate: dict = {}
    errors: dict = {}
    for name in final_readouts(sim.model):
        entry = report[name]
        if not entry["values"]:
            estimate[name] = None
            continue
        axes = _axis_units(sim.model, sim.model.readouts[name])
        estimate[name] = {"values": dict(zip(entry["axes"], entry["values"][0])),
                          "units": [u for _, u in axes],
                          "confidence": entry["confidence"][0]}
        if "error" in entry:
            errors[name] = {"error": entry["error"], "error_norm": entry["error_norm"],
                            "truth": entry["truth"]}
    from netsim.analysis import rigid

    notes: list[dict] = []
    if rigid.is_rigid(sim.model) and getattr(sim, "stimulus", None) is not None \
            and hasattr(sim.stimulus, "positions"):
        k = min(sim.frame, sim.stimulus.n_frames - 1)
        frame = rigid.snapshot(sim, k)
        estimate["rigid"] = rigid.estimate_dict(frame)
        if frame.source == "python":
            notes.append(estimate_warning(sim.model))
        if rigid.has_truth(sim.stimulus):
            err = rigid.motion_errors(frame, sim.stimulus)
            errors["rigid"] = {k: v for k, v in err.items() if k != "estimate"}
        elif frame.members is not None and getattr(sim.stimulus, "labels", None) is not None:
            from netsim.rigid.filtering import precision_recall

            # Labels alone (a user's tracks): the members against body 0.
            p, r = precision_recall(frame.members > 0.5, sim.stimulus.labels)
            errors["rigid"] = {"precision": p, "recall": r}
    from netsim.analysis import bodies, scenes

    stim = getattr(sim, "stimulus", None)
    scene = scenes.has_scene_truth(stim)
    if bodies.is_bodies(sim.model):
        found = bodies.read_bodies(sim.model)
        estimate["bodies"] = found
        if scene and "rec0" in sim.model.populations:
            # an image network on a rendered scene: the numbers netsim figures reports
            errors["bodies"] = scenes.bodies_errors(sim)
        elif stim is not None and "bodies" in (getattr(stim, "meta", None) or {}) \
                and getattr(stim, "labels", None) is not None:
            errors["bodies"] = bodies.body_errors(found, stim)
    elif scenes.is_image_rigid(sim.model) and "rigid" not in estimate:
        estimate["rigid"], source = scenes.scene_rigid(sim)
        if source == "python":
            notes.append(estimate_warning(sim.model))
        if scene:
            err = scenes.motion_errors(sim, 1)
            if "members" in sim.model.populations:
                err["iou"] = scenes.segmentation_iou(sim, 1)
            errors["rigid"] = err
    if scene and "flow0" in sim.model.populations:
        errors["flow"] = scenes.flow_errors(sim)
    warnings = space_warnings(sim.model, min_votes)
    if "bodies" in estimate:
        # The spaces of the bodies after the last one found hold the residue (nothing, or
        # records of no body): their winners are no body, which the residue count says.
        last = max((b["body"] for b in estimate["bodies"]["bodies"]), default=0)
        warnings = [w for w in warnings if not (
            w["population"].rsplit("_", 1)[-1].isdigit()
            and int(w["population"].rsplit("_", 1)[-1]) > last)]
    warnings += scenes.prior_warnings(sim)
    if "rigid" in estimate and hasattr(sim.stimulus, "n_points"):
        # tracks: the records are the body's and noise; an image's are mostly background
        warnings += coverage_warnings(sim.model, estimate["rigid"], sim.stimulus.n_points)
        warnings += noise_warnings(sim.model)
    warnings += notes
    return {"estimate": estimate, "errors": errors, "warnings": warnings}


def estimate_warning(model) -> dict:
    """The warning of a rigid-motion network that does not hold its estimate: the
    ``rigid`` answer was combined from the readouts in Python after the run (the
    fallback of :func:`netsim.analysis.rigid.snapshot`), and why.

    Examples
    --------
    >>> import netsim
    >>> model = netsim.load("configs/combined_one_body.yaml").model  # no 'motion' yet
    >>> print(estimate_warning(model)["message"][:62])
    the network has no population 'motion': the rigid estimate was
    """
    from netsim.analysis.rigid import ESTIMATE, estimate_source

    why = estimate_source(model)[1]
    return {"kind": "estimate", "readout": None, "population": ESTIMATE, "axis": None,
            "message": f"{why}: the rigid estimate was combined from the readouts in Python "
                       f"after the run (netsim.analysis.rigid fallback); add a '{ESTIMATE}' "
                       f"value population fed by a rigid_estimate link "
                       f"(networks/rigid_motion.yaml) to hold it in the network"}


#: Recursive filtering keeping fewer than this fraction of the records suggests that the
#: motion lies outside the (|Omega|, v_Tk) spaces: their peaks are then crossings of
#: unrelated lines, not the motion, and (4.6) holds for almost no record.
MIN_MEMBER_FRACTION = 0.1


def coverage_warnings(model, rigid_estimate: dict, n_records: int) -> list[dict]:
    """A rigid-motion estimate that (4.6) holds for on almost no record: the motion is
    likely outside the spaces' ranges, which an edge test cannot see (the vote lines still
    cross inside the space).

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/experiment1.yaml")
    >>> coverage_warnings(sim.model, {"found": "motion", "n_members": 3}, 200)[0]["kind"]
    'coverage'
    >>> coverage_warnings(sim.model, {"found": "motion", "n_members": 200}, 200)
    []
    """
    if rigid_estimate.get("found") != "motion" or "n_members" not in rigid_estimate:
        return []
    kept = rigid_estimate["n_members"]
    if kept >= MIN_MEMBER_FRACTION * n_records:
        return []
    ranges = []
    for k in "xyz":
        pop = model.populations.get(f"T{k}")
        if pop is not None:
            (m_lo, m_hi), (v_lo, v_hi) = (a["range"] for a in pop.axes)
            m_units = pop.axes[0].get("units") or "rad/frame"
            ranges.append(f"v_T{k} in [{v_lo:g}, {v_hi:g}]")
    mag = f"|Omega| in [{m_lo:g}, {m_hi:g}] {m_units}, " if ranges else ""
    link = model.links.get("Tx_votes")
    origin = "the records' centroid" if link is not None and \
        link.params.get("origin") == "centroid" else "the origin x_b(0)"
    return [{
        "kind": "coverage", "readout": "members", "population": "members", "axis": None,
        "message": f"recursive filtering kept {kept} of {n_records} records: the motion is "
                   f"probably outside the spaces ({mag}{', '.join(ranges)} per frame, about "
                   f"{origin}); widen populations.T<k>.axes (and the T<k>_frames "
                   f"spaces) with --set, or check that the records are 3-d flow of one "
                   f"rigid body"}]


#: The populations that hold a rigid network's axis space (coarse and rescaled).
AXIS_SPACES = ("omega", "omega_fine")


def noise_warnings(model) -> list[dict]:
    """Velocity noise declared (``measurement.velocity_noise``, or the archive's
    ``velocity_noise``) to a network whose axis votes (4.5) are the paper's exact votes,
    which carry no band: the pair and great-circle methods difference the velocities twice,
    and at 1 % noise they miss most motions (docs/rigid-body.md, "Where each breaks").

    Examples
    --------
    >>> import netsim
    >>> noisy = ["measurement={velocity_noise: 0.01}"]
    >>> noise_warnings(netsim.load("configs/experiment2.yaml", noisy).model)[0]["kind"]
    'noise'
    >>> noise_warnings(netsim.load("configs/experiment2.yaml").model)
    []
    >>> noise_warnings(netsim.load("configs/experiment2.yaml",
    ...                            noisy + ["network=rigid_motion_velocity_pairs"]).model)
    []
    """
    declared = [float(v) for link in model.links.values()
                for k, v in (getattr(link, "params", None) or {}).items()
                if k == "velocity_noise" and isinstance(v, (int, float))]
    noise = max(declared, default=0.0)
    if noise <= 0:
        return []
    exact = sorted(name for name, link in model.links.items()
                   if getattr(getattr(link, "target", None), "name", None) in AXIS_SPACES
                   and getattr(link, "info", None) is not None
                   and "velocity_noise" not in link.info.params)
    if not exact:
        return []
    relations = sorted({model.links[n].info.name for n in exact})
    return [{
        "kind": "noise", "readout": None,
        "population": min((model.links[n].target.name for n in exact), key=AXIS_SPACES.index),
        "axis": None,
        "message": f"velocity noise {noise:g} of the RMS speed is declared, but the axis "
                   f"votes ({', '.join(exact)}: {', '.join(relations)}) are the paper's exact "
                   f"votes, with no band; this method differences the velocities twice and "
                   f"misses most motions at 1 % noise (docs/rigid-body.md, 'Where each "
                   f"breaks'); use --set network=rigid_motion_velocity_pairs, whose axis "
                   f"votes carry the noise"}]


def format_answer(ans: dict) -> list[str]:
    """The lines ``netsim run`` prints: the estimate in units, errors, warnings.

    Examples
    --------
    >>> ans = {"estimate": {"foe_star": {"values": {"foe_x": 70.0012, "foe_y": 57.9988},
    ...                     "units": ["px", "px"], "confidence": 0.9}},
    ...        "errors": {"foe_star": {"error_norm": 0.0017}}, "warnings": []}
    >>> print("\\n".join(format_answer(ans)))
    foe_star: foe_x = 70.0012 px, foe_y = 57.9988 px (error 0.0017 px against the truth)
    """
    lines = []
    for name, est in ans["estimate"].items():
        if name == "rigid":
            lines += _rigid_lines(est, ans["errors"].get("rigid"))
            continue
        if name == "bodies":
            from netsim.analysis.bodies import format_bodies

            lines += format_bodies(est, ans["errors"].get("bodies"))
            continue
        if est is None:
            lines.append(f"{name}: no winner")
            continue
        vals = ", ".join(f"{a} = {_num(v)}{' ' + u if u else ''}"
                         for (a, v), u in zip(est["values"].items(), est["units"]))
        err = ans["errors"].get(name)
        # The error is the Euclidean norm over the axes: it has their unit when they share one.
        unit = est["units"][0] if len(set(est["units"])) == 1 and est["units"][0] else ""
        tail = (f" (error {_num(err['error_norm'])}{' ' + unit if unit else ''} against the "
                "truth)") if err else ""
        lines.append(f"{name}: {vals}{tail}")
    flow = ans["errors"].get("flow")
    if flow:
        lines.append(f"flow0 endpoint error against the exact flow: {_num(flow['band'])} px "
                     f"within 3 px of the motion boundaries, {_num(flow['interior'])} px "
                     f"elsewhere")
    for w in ans["warnings"]:
        lines.append(f"warning: {w['message']}")
    return lines


def _rigid_lines(est: dict, err: dict | None) -> list[str]:
    if est.get("found") == "nothing":
        return ["rigid motion: nothing found (no axis)"]
    w = est["omega"]
    lines = [f"rigid motion: axis omega = ({w[0]:.4f}, {w[1]:.4f}, {w[2]:.4f}) "
             f"(azimuth {est['omega_angles_deg'][0]:.2f} deg, elevation "
             f"{est['omega_angles_deg'][1]:.2f} deg)"]
    if est.get("found") == "motion":
        xb, vb = est["x_b"], est["v_b"]
        lines.append(f"  |Omega| = {est['magnitude']:.6g} rad/frame "
                     f"({est['rotation_deg_per_frame']:.4g} deg/frame); x_b = "
                     f"({xb[0]:.4g}, {xb[1]:.4g}, {xb[2]:.4g}); v_b = ({vb[0]:.4g}, "
                     f"{vb[1]:.4g}, {vb[2]:.4g}) per frame")
        p = est["screw_point"]
        lines.append(f"  screw axis through ({p[0]:.4g}, {p[1]:.4g}, {p[2]:.4g}), sliding "
                     f"{est['screw_translation']:.4g} per frame along it")
    if "n_members" in est:
        lines.append(f"  members (recursive filtering): {est['n_members']} records")
    if err and "axis_deg" in err:   # an image network on a rendered scene (unsigned |Omega|)
        bits = _motion_bits(f"axis {_num(err['axis_deg'])} deg", err, "")
        if _finite(err.get("iou")):
            bits.append(f"members IoU {err['iou']:.3f}")
        lines.append(f"  errors against body 1 of the scene (turning "
                     f"{err['rotation_deg_per_frame']:.3g} deg/frame): " + "; ".join(bits))
    elif err and "omega_deg" not in err:
        lines.append(f"  members against the labels: precision {err['precision']:.3f}, "
                     f"recall {err['recall']:.3f}")
    elif err:
        bits = _motion_bits(f"omega {_num(err['omega_deg'])} deg", err, "+")
        if _finite(err.get("precision")):
            bits.append(f"precision {err['precision']:.3f}, recall {err['recall']:.3f}")
        lines.append("  errors against the truth: " + "; ".join(bits))
    return lines


def _motion_bits(axis: str, err: dict, sign: str) -> list[str]:
    # the axis, then |Omega| (signed when the error keeps its sign) and v_T where known
    bits = [axis]
    if _finite(err.get("magnitude_rel")):
        bits.append(f"|Omega| {100 * err['magnitude_rel']:{sign}.3f} %")
    if _finite(err.get("v_T_rel")):
        bits.append(f"v_T {100 * err['v_T_rel']:.3f} % of the RMS speed")
    return bits


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _num(x) -> str:
    return f"{x:.6g}" if _finite(x) else "n/a"
