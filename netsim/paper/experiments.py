"""Run the paper's Experiments 1 and 2 through the rigid-motion network and score them.

:func:`run_rigid` loads a config (``configs/experiment1.yaml``, ``configs/experiment2.yaml``
or any config of ``networks/rigid_motion*.yaml``), steps the network frame by frame,
keeps a snapshot of every parameter space at the end of each frame (for the figures),
and turns the readouts into the motion estimate: the axis omega (coarse + rescaled
space, the sign resolved by the magnitude stage), |Omega| (the three (|Omega|, v_Tk)
spaces agreeing), the translation at the origin advanced by (4.2), and the screw axis.
:func:`motion_errors` compares it with the stimulus's ground truth.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from netsim.relations.rigid import RigidEstimate, advanced_translation, estimate_from_readouts
from netsim.rigid.filtering import precision_recall
from netsim.rigid.motion import ScrewAxis, change_origin, screw_axis
from netsim.rigid.rotation import axis_angle, directed_axis_angle
from netsim.shipped import shipped_dir

__all__ = ["Frame", "RigidRun", "motion_errors", "run_rigid"]

SHIPPED = shipped_dir()  # holds the shipped configs/ and networks/
SPACES = ("omega", "omega_fine", "Tx", "Ty", "Tz", "Tx_frames", "Ty_frames", "Tz_frames")
OMEGA = ("omega_star", "omega_fine_star")
TRANS = ("Tx_star", "Ty_star", "Tz_star")
TRANS_FINE = ("Tx_fine_star", "Ty_fine_star", "Tz_fine_star")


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


@dataclass
class RigidRun:
    """One experiment: the simulator, the per-frame snapshots and the final answers."""

    name: str
    config: str
    sim: object
    frames: list[Frame]
    seconds: float
    axes: dict[str, tuple] = field(default_factory=dict)

    @property
    def stimulus(self):
        return self.sim.stimulus

    @property
    def final(self) -> Frame:
        return self.frames[-1]

    def errors(self) -> dict:
        return motion_errors(self.final, self.stimulus)


def _estimate(readouts: dict, x: np.ndarray, t: float, origin0: np.ndarray, t0: float
              ) -> tuple[RigidEstimate, np.ndarray | None, np.ndarray | None]:
    est = estimate_from_readouts(readouts, OMEGA, TRANS, TRANS_FINE, rho=x - origin0)
    if est.Omega is None:
        return est, None, None
    v_b = advanced_translation(est.v_T, est.Omega, t, t0)
    return est, v_b, origin0 + (t - t0) * v_b


def run_rigid(config: str | Path, overrides=(), *, progress: bool = False,
              tracks=None) -> RigidRun:
    """Run a rigid-motion config frame by frame, keeping a snapshot of each frame.

    Parameters
    ----------
    config : path
        A config of ``networks/rigid_motion.yaml`` (or a variant) with a ``rigid_tracks``
        stimulus.
    overrides : sequence of str
        ``KEY=VALUE`` as for ``netsim run --set``.
    progress : bool
        Show a progress bar over the frames.
    tracks : Tracks, optional
        Feed these tracks instead of the config's stimulus (e.g. tracks from an image +
        depth sequence, :mod:`netsim.paper.image_tracks`); the network is sized for them.

    Examples
    --------
    >>> run = run_rigid("configs/experiment1.yaml")   # doctest: +SKIP
    >>> run.errors()["omega_deg"] < 0.1                # doctest: +SKIP
    True
    """
    import netsim

    overrides = list(overrides)
    if tracks is not None:
        n = tracks.n_points
        overrides += [f"stimulus.n_points={n}", "stimulus.noise_ratio=0.0",
                      f"stimulus.n_frames={tracks.n_frames}",
                      f"populations.members.axis.bins={n}",
                      f"populations.members.axis.range=[0, {max(n - 1, 1)}]"]
    sim = netsim.load(config, overrides)
    if tracks is not None:
        sim = _with_tracks(sim, tracks)
    every = int(sim.experiment.config["input"]["every"])
    members = sim.model.populations.get("members")
    if members is not None and members.shape[-1] != sim.stimulus.n_points:
        from netsim.errors import NetsimError

        n = sim.stimulus.n_points
        raise NetsimError(f"population 'members' has {members.shape[-1]} record bins but the "
                          f"stimulus has {n} records; set populations.members.axis to "
                          f"{{bins: {n}, range: [0, {max(n - 1, 1)}]}}",
                          file=str(config), key="populations.members.axis")
    for pop in sim.model.populations.values():  # the clocks must tick with the input
        if pop.unit is not None and pop.unit.name == "frame_accumulator" \
                and int(pop.params["every"]) != every:
            from netsim.errors import NetsimError

            raise NetsimError(f"population '{pop.name}' counts frames of "
                              f"{pop.params['every']} steps but input.every is {every}",
                              file=str(config), key="input.every")
    n_frames = sim.stimulus.n_frames
    params = sim.model.links["Tx_frames_votes"].params if "Tx_frames_votes" in \
        sim.model.links else {"origin0": [0.0, 0.0, 0.0], "reference_time": 0.0}
    origin0 = np.asarray(params["origin0"], float)
    t0 = float(params["reference_time"])
    frames: list[Frame] = []
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_frames, unit="frame", desc=sim.experiment.name, leave=False)
    start = time.perf_counter()
    pops = sim.model.populations
    for k in range(n_frames):
        sim.step(every)
        readouts = {n: r.read() for n, r in sim.model.readouts.items()}
        t = float(sim.stimulus.meta.get("dt", 1.0)) * k
        x = sim.stimulus.positions[k]
        est, v_b, x_b = _estimate(readouts, x, t, origin0, t0)
        vf = mf = None
        if all(readouts.get(f"T{c}_frames_star") is not None
               and readouts[f"T{c}_frames_star"].found for c in "xyz"):
            vals = np.array([readouts[f"T{c}_frames_star"].best for c in "xyz"])
            mf, vf = vals[:, 0], vals[:, 1]
        members = pops["members"].state[pops["members"].index["potential"]].copy() \
            if "members" in pops else None
        spaces = {s: pops[s].state[pops[s].index["output"]].copy() for s in SPACES if s in pops}
        frames.append(Frame(k, t, spaces, members, est, v_b, x_b, vf, mf))
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    seconds = time.perf_counter() - start
    axes = {s: tuple(pops[s].axes) for s in SPACES if s in pops}
    return RigidRun(sim.experiment.name, str(config), sim, frames, seconds, axes)


def _with_tracks(sim, tracks):
    """A simulator of the same model whose input schedule plays ``tracks``."""
    from netsim.simulate import InputSchedule, Simulator
    from netsim.stimuli.rigid import tracks_frames

    old = sim.inputs
    frames = tracks_frames(tracks, old.fields).astype(old.frames.dtype)
    inputs = InputSchedule(frames, old.population, old.fields, old.every, old.start,
                           stacked=True)
    cfg = sim.experiment.config
    probes = [(p["population"], p["fields"], p["every"]) for p in cfg["probes"]]
    new = Simulator(sim.model, seed=cfg["seed"], inputs=inputs, probes=probes)
    new.experiment = sim.experiment
    new.stimulus = tracks
    return new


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
    >>> run = run_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> err = motion_errors(run.final, run.stimulus)
    >>> err["sign_ok"], round(float(err["omega_deg"]), 3), float(err["precision"])
    (True, 0.044, 1.0)
    >>> np.round(err["truth"]["omega"], 5).tolist()  # the config's (0.03, 0.05, 0.04), unit
    [0.42426, 0.70711, 0.56569]
    >>> float(motion_errors(run.frames[1], run.stimulus)["omega_deg"])  # no axis from 2 frames
    nan
    """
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
        out["v_T_frames_rel"] = float(np.linalg.norm(frame.v_b_frames - t_vb) / rms)
        out["magnitude_frames_rel"] = float(
            np.mean(np.abs(frame.magnitude_frames)) / np.linalg.norm(W) - 1.0)
    if frame.members is not None and stimulus.labels is not None:
        p, r = precision_recall(frame.members > 0.5, stimulus.labels)
        out["precision"], out["recall"] = p, r
    return out
