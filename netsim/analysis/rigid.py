"""The rigid-body estimate of a running network, in physical units, and its errors.

The shipped rigid-motion networks (``networks/rigid_motion*.yaml``) hold the answer as
network state: the population ``motion`` (:data:`ESTIMATE`), fed by a ``rigid_estimate``
link that combines the decomposition's readouts (the sign of the folded axis resolved by
the magnitude stage, |Omega| the spin stage's M*, the spaces' v_T carried from the
records' centroid to the viewer's origin, x_b(t) = x_b(0) + t v_b by (4.2)), ``motion_frames``
the nine-frame sums' (Figure 8b), and ``members`` recursive filtering's records.
:func:`snapshot` reads them at the end of an input frame into a :class:`Frame`;
:func:`estimate_dict` says it in physical units, :func:`motion_errors` against the truth
of a stimulus that has one.

Fallback: a network without a ``motion`` population fed by a ``rigid_estimate`` link (a
user's network written before it, or one whose link was removed) still has its readouts;
:func:`snapshot` then combines them here, after the run, exactly as the link would
(:func:`_estimate`), marks the frame ``source = "python"`` and says why
(:func:`estimate_source`); ``netsim run`` turns that into a warning.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.relations.rigid import (
    RigidEstimate,
    advanced_translation,
    estimate_from_readouts,
    magnitude_from_readouts,
)
from netsim.rigid.filtering import precision_recall
from netsim.rigid.motion import ScrewAxis, change_origin, screw_axis
from netsim.rigid.rotation import axis_angle, directed_axis_angle, fold_hemisphere

#: The population holding the per-frame estimate, and the one holding the nine-frame sums'.
ESTIMATE, ESTIMATE_FRAMES = "motion", "motion_frames"
OMEGA = ("omega_star", "omega_fine_star")
TRANS = ("Tx_star", "Ty_star", "Tz_star")
TRANS_FINE = ("Tx_fine_star", "Ty_fine_star", "Tz_fine_star")
SPACES = ("omega", "omega_fine", "Tx", "Ty", "Tz", "Tx_frames", "Ty_frames", "Tz_frames")


@dataclass
class Frame:
    """The network at the end of one input frame."""

    index: int
    time: float
    spaces: dict[str, np.ndarray]
    members: np.ndarray | None
    estimate: RigidEstimate
    v_b: np.ndarray | None  # translation at the origin advanced by (4.2)
    x_b: np.ndarray | None  # that origin, x_b(t) = x_b(0) + t v_b
    v_b_frames: np.ndarray | None  # the nine-frame spaces' v_T (Figure 8b)
    magnitude_frames: np.ndarray | None
    frames_origin: str = "advanced"  # the nine-frame spaces' origin: advanced or screw
    #: Where the estimate came from: ``network:motion`` (the population) or ``python``
    #: (the fallback, :func:`_estimate` after the run).
    source: str = "python"


def is_rigid(model) -> bool:
    """Whether ``model`` has the readouts of a rigid-motion network.

    Examples
    --------
    >>> import netsim
    >>> is_rigid(netsim.load("configs/experiment1.yaml").model)
    True
    >>> is_rigid(netsim.load("configs/foe_points.yaml").model)
    False
    """
    return all(n in model.readouts for n in (OMEGA[0], *TRANS))


def voting(model) -> tuple[str, list[str]]:
    """``(origin, magnitude readouts)`` of the network's per-frame (|Omega|, v_Tk) spaces:
    the origin they vote about (``fixed``: origin0; ``centroid``: the frame's records'
    centroid) and the spin readout their |Omega| axis is relative to (none: absolute).

    Examples
    --------
    >>> import netsim
    >>> voting(netsim.load("configs/experiment1.yaml").model)
    ('centroid', ['spin_star'])
    """
    params = model.links["Tx_votes"].params if "Tx_votes" in model.links else {}
    return str(params.get("origin", "fixed")), list(params.get("magnitude") or [])


def _estimate(readouts: dict, x: np.ndarray, t: float, origin0: np.ndarray, t0: float,
              origin: str = "fixed", magnitude: tuple[str, ...] | list[str] = ()
              ) -> tuple[RigidEstimate, np.ndarray | None, np.ndarray | None]:
    """The fallback: ``(estimate, v_b, x_b)`` combined from the readouts after the run, as
    the ``rigid_estimate`` link does in the network (the centroid of the finite records
    ``x``, |Omega| from ``magnitude``, v_T carried to origin0 by (2.5), (4.2) at ``t``)."""
    centre = None
    if origin == "centroid":
        good = x[np.all(np.isfinite(x), axis=1)]
        centre = good.mean(axis=0) if len(good) else np.zeros(3)
    est = estimate_from_readouts(readouts, OMEGA, TRANS, TRANS_FINE, rho=x - origin0,
                                 magnitude=magnitude, origin=centre, origin0=origin0)
    if est.Omega is None:
        return est, None, None
    v_b = advanced_translation(est.v_T, est.Omega, t, t0)
    return est, v_b, origin0 + (t - t0) * v_b


def origin_of(model) -> tuple[np.ndarray, float]:
    """``(x_b(0), reference time)`` the network advances its origin from (4.2).

    Examples
    --------
    >>> import netsim
    >>> origin_of(netsim.load("configs/experiment1.yaml").model)
    (array([0., 0., 0.]), 0.0)
    """
    params = model.links["Tx_frames_votes"].params if "Tx_frames_votes" in model.links \
        else {"origin0": [0.0, 0.0, 0.0], "reference_time": 0.0}
    return np.asarray(params["origin0"], float), float(params["reference_time"])


def estimate_link(model, population: str = ESTIMATE):
    """The ``rigid_estimate`` link family that feeds ``population``, or None.

    Examples
    --------
    >>> import netsim
    >>> estimate_link(netsim.load("configs/experiment1.yaml").model).name
    'motion_hold'
    """
    if population not in model.populations:
        return None
    return next((f for f in model.links.values() if f.spec.kind == "rigid_estimate"
                 and f.target.name == population), None)


def estimate_source(model) -> tuple[str, str]:
    """``(source, why)``: ``network:motion`` when the network holds its estimate in a
    ``motion`` population fed by a ``rigid_estimate`` link, else ``python`` and the reason.

    Examples
    --------
    >>> import netsim
    >>> estimate_source(netsim.load("configs/experiment1.yaml").model)
    ('network:motion', '')
    >>> estimate_source(netsim.load("configs/combined_one_body.yaml").model)
    ('python', "the network has no population 'motion'")
    """
    if estimate_link(model) is not None:
        return f"network:{ESTIMATE}", ""
    if ESTIMATE in model.populations:
        return "python", (f"population '{ESTIMATE}' is fed by no rigid_estimate link, so it "
                          f"holds no estimate")
    return "python", f"the network has no population '{ESTIMATE}'"


def _held(values: np.ndarray, link) -> tuple[RigidEstimate, np.ndarray | None,
                                              np.ndarray | None]:
    """``(estimate, v_b, x_b)`` from the 26 numbers a ``rigid_estimate`` link delivers
    (:data:`netsim.builder.links.estimate.ESTIMATE_FIELDS`; only units change here)."""
    found = float(values[0])
    if not found >= 1.0:
        return RigidEstimate(None, None, None, None, None), None, None
    w = np.asarray(values[1:4], float)
    if found < 2.0:
        return RigidEstimate(w, w, None, None, None), None, None
    folded = fold_hemisphere(w)[0] + 0.0
    Omega = np.asarray(values[4:7], float)
    mag = float(np.linalg.norm(Omega))
    origin = v_origin = None
    if link.origin != "fixed":
        origin, v_origin = np.asarray(values[17:20], float), np.asarray(values[20:23], float)
    est = RigidEstimate(folded, w, np.asarray(values[23:26], float), mag,
                        np.asarray(values[7:10], float), origin, v_origin)
    return est, np.asarray(values[13:16], float), np.asarray(values[10:13], float)


def _unit_values(model, population: str) -> np.ndarray:
    pop = model.populations[population]
    return pop.state.reshape(len(pop.fields), -1)[:, 0].astype(float)


def snapshot(sim, k: int, python: bool = False) -> Frame:
    """The network's estimate at the end of input frame ``k`` (the state now).

    Read from the ``motion`` population when the network has one fed by a
    ``rigid_estimate`` link (``Frame.source`` ``network:motion``); the nine-frame sums'
    from what ``motion_frames``'s link delivers now (the sums integrate on the frame's
    last step, so the population itself, a ``frame_delay`` on the same phase, holds them
    at the next frame's last step).  Otherwise (the
    fallback) from the readouts, combined here by :func:`_estimate`; ``python=True``
    takes that path even when the network holds the estimate (to compare the two).

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> sim.step(21)
    >>> f = snapshot(sim, 2)
    >>> f.index, f.source, f.estimate.omega is not None, round(float(np.linalg.norm(f.x_b)), 3) > 0
    (2, 'network:motion', True, True)
    """
    origin0, t0 = origin_of(sim.model)
    readouts = {n: r.read() for n, r in sim.model.readouts.items()}
    t = float(sim.stimulus.meta.get("dt", 1.0)) * k
    link = None if python else estimate_link(sim.model)
    source = "python" if python else estimate_source(sim.model)[0]
    if link is not None:
        est, v_b, x_b = _held(_unit_values(sim.model, ESTIMATE), link)
    else:
        x = sim.stimulus.positions[k]
        est, v_b, x_b = _estimate(readouts, x, t, origin0, t0, *voting(sim.model))
    vf = mf = None
    frames_link = None if python else estimate_link(sim.model, ESTIMATE_FRAMES)
    if frames_link is not None:
        values = frames_link.value()  # what motion_frames holds a frame later
        if values[0] >= 2.0:
            vf, mf = np.asarray(values[20:23], float), np.asarray(values[23:26], float)
    elif all(readouts.get(f"T{c}_frames_star") is not None
             and readouts[f"T{c}_frames_star"].found for c in "xyz"):
        vals = np.array([readouts[f"T{c}_frames_star"].best for c in "xyz"])
        mf, vf = vals[:, 0], vals[:, 1]
        spin = magnitude_from_readouts(readouts, voting(sim.model)[1])
        if spin is not None:  # the first axis is |Omega| / M*
            mf = mf * spin
    pops = sim.model.populations
    members = pops["members"].state[pops["members"].index["potential"]].copy() \
        if "members" in pops else None
    spaces = {s: pops[s].state[pops[s].index["output"]].copy() for s in SPACES if s in pops}
    frames_origin = str(sim.model.links["Tx_frames_votes"].params.get("origin", "advanced")) \
        if "Tx_frames_votes" in sim.model.links else "advanced"
    return Frame(k, t, spaces, members, est, v_b, x_b, vf, mf, frames_origin, source)


def estimate_dict(frame: Frame) -> dict:
    """The estimate of ``frame`` in physical units (plain numbers and lists).

    Keys: ``omega`` (the unit axis, sign resolved), ``omega_angles_deg`` (its azimuth in
    the x-y plane and elevation from it), ``magnitude`` (|Omega|, rad per frame) and
    ``rotation_deg_per_frame``, ``Omega``, ``x_b`` (the origin advanced by (4.2), length
    units) and ``v_b`` (the translation there, length units per frame), ``origin`` and
    ``v_origin`` (the point the (|Omega|, v_Tk) spaces voted about, the records'
    centroid, and the velocity found there), the screw axis
    (``screw_point``, ``screw_translation``), ``members`` (the record indices recursive
    filtering keeps) and ``n_members``; ``found`` says how far the network got.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> sim.step(21)
    >>> e = estimate_dict(snapshot(sim, 2))
    >>> e["found"], round(e["rotation_deg_per_frame"], 2), e["n_members"]
    ('motion', 4.05, 200)
    """
    est = frame.estimate
    out: dict = {"found": "nothing"}
    if est.omega is not None:
        w = np.asarray(est.omega, float)
        out.update(found="axis", omega=w.tolist(), omega_angles_deg=[
            float(np.degrees(np.arctan2(w[1], w[0]))),
            float(np.degrees(np.arcsin(np.clip(w[2], -1.0, 1.0))))])
    if est.Omega is not None and frame.v_b is not None:
        screw = screw_axis(frame.x_b, frame.v_b, est.Omega)
        out.update(found="motion", magnitude=float(est.magnitude),
                   rotation_deg_per_frame=float(np.degrees(abs(est.magnitude))),
                   Omega=est.Omega.tolist(), x_b=frame.x_b.tolist(), v_b=frame.v_b.tolist(),
                   screw_point=screw.point.tolist(),
                   screw_translation=float(screw.translation))
        if est.origin is not None:
            out.update(origin=est.origin.tolist(), v_origin=est.v_origin.tolist())
    if frame.members is not None:
        kept = np.flatnonzero(frame.members > 0.5)
        out["n_members"] = int(kept.size)
        out["members"] = kept.tolist()
    return out


def _screw_distance(a: ScrewAxis, b: ScrewAxis) -> float:
    """Distance between two (nearly parallel) axis lines: ``b.point``'s offset from line a."""
    d = a.direction / np.linalg.norm(a.direction)
    off = b.point - a.point
    return float(np.linalg.norm(off - (off @ d) * d))


def motion_errors(frame: Frame, stimulus) -> dict:
    """Estimate, truth and error of every parameter at ``frame``.

    ``v_T`` is compared with the true velocity of the body point at the origin the
    network advanced by (4.2) (:func:`netsim.rigid.motion.change_origin`), as a fraction
    of the body's RMS point speed; ``omega`` as the angle to the true axis (sign
    included: a wrong sign counts as 180 - angle); ``|Omega|`` relatively.  Precision and
    recall of the members against the generator's labels (body = 0).

    Returns
    -------
    dict
        Keys ``omega_deg``, ``sign_ok``, ``magnitude_rel``, ``v_T_rel``, ``x_b_error``,
        ``screw_distance``, ``screw_translation_error``, ``precision``, ``recall``,
        ``rms_speed`` and ``estimate`` / ``truth`` sub-dicts (plain lists); NaN where
        nothing was found.  Once an axis is found also ``omega_axis_deg`` (the angle
        before the sign check), and with the nine-frame spaces' peaks ``v_T_frames_rel``
        and ``magnitude_frames_rel``.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> sim.step(21)
    >>> err = motion_errors(snapshot(sim, 2), sim.stimulus)
    >>> err["sign_ok"], round(float(err["omega_deg"]), 3), float(err["precision"])
    (True, 0.044, 1.0)
    >>> np.round(err["truth"]["omega"], 5).tolist()  # the config's (0.03, 0.05, 0.04), unit
    [0.42426, 0.70711, 0.56569]

    A stimulus without the generator's truth (a user's own tracks) gets the same keys,
    every error NaN and ``truth`` None, the estimate, and precision and recall when the
    tracks carry labels:

    >>> from netsim.stimuli.tracks import Tracks
    >>> own = Tracks(sim.stimulus.positions, sim.stimulus.velocities, sim.stimulus.labels)
    >>> err = motion_errors(snapshot(sim, 2), own)
    >>> err["truth"], float(err["omega_deg"]), float(err["precision"])
    (None, nan, 1.0)
    >>> round(err["estimate"]["magnitude"], 4)
    0.0707
    """
    if not has_truth(stimulus):
        return _errors_without_truth(frame, stimulus)
    truth = stimulus.meta["truth"]
    k = frame.index
    W = np.asarray(truth["Omega"][k], float)
    rms = float(stimulus.meta["rms_speed"])
    est = frame.estimate
    out = {"omega_deg": np.nan, "sign_ok": False, "magnitude_rel": np.nan, "v_T_rel": np.nan,
           "x_b_error": np.nan, "screw_distance": np.nan, "screw_translation_error": np.nan,
           "precision": np.nan, "recall": np.nan, "rms_speed": rms}
    t_xb, t_vb = np.asarray(truth["x_b"][k], float), np.asarray(truth["v_b"][k], float)
    true_screw = screw_axis(t_xb, t_vb, W)
    out["truth"] = {"omega": (W / np.linalg.norm(W)).tolist(),
                    "magnitude": float(np.linalg.norm(W)), "x_b": t_xb.tolist(),
                    "v_b": t_vb.tolist(), "screw_point": true_screw.point.tolist(),
                    "screw_translation": float(true_screw.translation)}
    if est.omega is not None:
        angle = float(axis_angle(est.omega, W))
        out["omega_deg"] = angle
        out["omega_axis_deg"] = angle
    if est.Omega is None or frame.v_b is None:
        return out
    out["sign_ok"] = bool(est.omega @ W > 0)
    out["omega_deg"] = directed_axis_angle(est.omega, W)
    out["magnitude_rel"] = float(est.magnitude / np.linalg.norm(W) - 1.0)
    v_true = change_origin(t_xb, t_vb, W, frame.x_b)
    out["v_T_rel"] = float(np.linalg.norm(frame.v_b - v_true) / rms)
    out["x_b_error"] = float(np.linalg.norm(frame.x_b - t_xb))
    screw = screw_axis(frame.x_b, frame.v_b, est.Omega)
    out["screw_distance"] = _screw_distance(true_screw, screw)
    out["screw_translation_error"] = float(screw.translation - true_screw.translation)
    out["estimate"] = {"omega": est.omega.tolist(), "magnitude": est.magnitude,
                       "magnitudes": est.magnitudes.tolist(), "x_b": frame.x_b.tolist(),
                       "v_b": frame.v_b.tolist(), "v_b_true_at_x_b": v_true.tolist(),
                       "screw_point": screw.point.tolist(),
                       "screw_translation": float(screw.translation)}
    if frame.v_b_frames is not None:
        # The nine-frame spaces' origin: on the screw axis (their v_T the slide along it),
        # or advanced by (4.2) (v_T = v_b).
        v_frames = true_screw.translation * W / np.linalg.norm(W) \
            if frame.frames_origin == "screw" else t_vb
        out["v_T_frames_rel"] = float(np.linalg.norm(frame.v_b_frames - v_frames) / rms)
        out["magnitude_frames_rel"] = float(
            np.mean(np.abs(frame.magnitude_frames)) / np.linalg.norm(W) - 1.0)
    if frame.members is not None and stimulus.labels is not None:
        p, r = precision_recall(frame.members > 0.5, stimulus.labels)
        out["precision"], out["recall"] = p, r
    return out


def _errors_without_truth(frame: Frame, stimulus) -> dict:
    """:func:`motion_errors` for tracks with no generator truth: NaN errors, the estimate,
    precision and recall against the labels when there are labels."""
    vel = np.asarray(stimulus.velocities[min(frame.index, stimulus.n_frames - 1)], float)
    out = {"omega_deg": np.nan, "sign_ok": False, "magnitude_rel": np.nan, "v_T_rel": np.nan,
           "x_b_error": np.nan, "screw_distance": np.nan, "screw_translation_error": np.nan,
           "precision": np.nan, "recall": np.nan,
           "rms_speed": float(np.sqrt(np.nanmean((vel ** 2).sum(-1)))), "truth": None}
    est = frame.estimate
    if est.Omega is not None and frame.v_b is not None:
        screw = screw_axis(frame.x_b, frame.v_b, est.Omega)
        out["estimate"] = {"omega": est.omega.tolist(), "magnitude": est.magnitude,
                           "magnitudes": est.magnitudes.tolist(), "x_b": frame.x_b.tolist(),
                           "v_b": frame.v_b.tolist(), "screw_point": screw.point.tolist(),
                           "screw_translation": float(screw.translation)}
    elif est.omega is not None:
        out["estimate"] = {"omega": est.omega.tolist()}
    if frame.members is not None and getattr(stimulus, "labels", None) is not None:
        p, r = precision_recall(frame.members > 0.5, stimulus.labels)
        out["precision"], out["recall"] = p, r
    return out


def has_truth(stimulus) -> bool:
    """Whether the stimulus carries the rigid-motion truth :func:`motion_errors` needs.

    Examples
    --------
    >>> from netsim.stimuli.tracks import Tracks
    >>> has_truth(Tracks(np.zeros((1, 2, 3)), np.zeros((1, 2, 3))))
    False
    """
    meta = getattr(stimulus, "meta", None) or {}
    truth = meta.get("truth") or {}
    return all(k in truth for k in ("Omega", "x_b", "v_b")) and "rms_speed" in meta
