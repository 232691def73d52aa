"""Point functions of the docs' studies, which compare the networks with baselines.

- ``rigid_noise`` (``configs/sweeps/noise_ratio*.yaml``, ``velocity_noise*.yaml``): one
  method of the noise study of ``docs/rigid-body.md`` on one set of noisy tracks;
- ``foe_outliers`` (``configs/sweeps/foe_outliers*.yaml``): one method of the FOE outlier
  study of ``docs/constraint-transforms.md`` on one corrupted flow field;
- ``combined_motion`` (``configs/sweeps/combined_rotation*.yaml``): the combined
  flow-and-motion network at one rotation per frame, with its own Horn-Schunck flow or the
  scene's exact flow (``docs/combined.md``);
- ``combined_count`` (``configs/sweeps/combined_count.yaml``): a several-bodies combined
  network on one random rendered scene of ``n_bodies`` bodies: are the bodies it finds the
  scene's, no duplicate, no phantom (``docs/combined.md``, issue 10's count line).

The baselines are a ``method`` parameter, swept like any other key (``point.method``), so
the network and the baselines of one condition see the same data (the same seed).

Examples
--------
>>> from netsim.sweep.points import POINT_FUNCTIONS
>>> sorted(POINT_FUNCTIONS["rigid_noise"].params)
['method', 'ratio', 'scene', 'sigma']
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from netsim.spec.schema import Scalar
from netsim.sweep.points import point_function

RIGID_METHODS = ("pair", "great_circle", "velocity_pairs", "lstsq", "ransac")
RIGID_NETWORKS = {"pair": "rigid_motion.yaml",
                  "great_circle": "rigid_motion_great_circle.yaml",
                  "velocity_pairs": "rigid_motion_velocity_pairs.yaml"}
FOE_METHODS = ("network", "least_squares", "ransac")


@point_function("rigid_noise", params={
    "method": Scalar("str", choices=RIGID_METHODS,
                     doc="pair, great_circle, velocity_pairs (the networks, "
                         "networks/rigid_motion*.yaml), lstsq or ransac (the baselines of "
                         "netsim.rigid.baselines)."),
    "ratio": Scalar("float", default=0.0, minimum=0,
                    doc="Noise vectors per body point."),
    "sigma": Scalar("float", default=0.0, minimum=0,
                    doc="Gaussian velocity noise, as a fraction of the RMS point speed."),
    "scene": Scalar("str", default="tracks", choices=("tracks", "images"),
                    doc="tracks: rigid_tracks as the paper describes; images: a textured "
                        "sphere rendered with depth, tracked along its optic flow."),
})
def rigid_noise(exp, out: Path, params: Mapping[str, Any], seed: int | None) -> dict:
    """One method of the noise study on the tracks of condition (ratio, sigma, seed)
    (:func:`netsim.paper.noise_study.scene_tracks`; the seed picks the motion).  Metrics:
    ``omega_deg`` (axis error, degrees), ``magnitude_rel`` (``|Omega|``, relative) and
    ``v_T_rel`` (velocity of the body point at the viewer's origin, as a fraction of the
    RMS point speed), at the last frame; NaN where a method finds nothing.  The networks
    run the point's config (``experiment1``) with the method's network.

    Examples
    --------
    >>> m = rigid_noise(None, Path("."), {"method": "lstsq", "ratio": 0.0, "sigma": 0.0,
    ...                                   "scene": "tracks"}, 0)
    >>> sorted(m), m["omega_deg"] < 1e-9
    (['magnitude_rel', 'omega_deg', 'v_T_rel'], True)
    """
    from netsim.paper.noise_study import ESTIMATE_LINKS, T_LINKS, _errors, scene_tracks
    from netsim.rigid.motion import change_origin
    from netsim.shipped import shipped_dir

    seed = int(seed or 0)
    tracks, p = scene_tracks(params["scene"], float(params["ratio"]), float(params["sigma"]),
                             seed)
    truth = tracks.meta["truth"]
    W = np.asarray(truth["Omega"][-1])
    v0_true = change_origin(truth["x_b"][-1], truth["v_b"][-1], W, p)
    rms = float(tracks.meta["rms_speed"])
    method = params["method"]
    if method in RIGID_NETWORKS:
        from netsim.paper.experiments import run_rigid

        net = shipped_dir() / "networks" / RIGID_NETWORKS[method]
        base = [f"links.{name}.params.origin0={p.tolist()}" for name in T_LINKS] + \
            [f"links.{name}.origin0={p.tolist()}" for name in ESTIMATE_LINKS]
        run = run_rigid(exp.file, base + [f"network={net}"], tracks=tracks)
        est = run.final.estimate
        return _errors(est.omega, est.magnitude, est.v_T, W, v0_true, rms)
    from netsim.rigid.baselines import least_squares_motion, ransac_motion

    rho, v = tracks.positions[-1] - p, tracks.velocities[-1]
    if method == "lstsq":
        v_b, Omega = least_squares_motion(rho, v)[:2]
    else:
        threshold = max(0.01 * rms, 3.5 * float(tracks.meta["velocity_sigma"]))
        v_b, Omega = ransac_motion(rho, v, threshold, rng=seed)[:2]
    mag = float(np.linalg.norm(Omega))
    return _errors(Omega / mag if mag else None, mag, v_b, W, v0_true, rms)


@point_function("foe_outliers", params={
    "method": Scalar("str", choices=FOE_METHODS,
                     doc="network (the config's FOE readout foe_star), least_squares "
                         "(foe_least_squares) or ransac (foe_ransac, 1 px, 1000 trials)."),
    "fraction": Scalar("float", default=0.0, minimum=0, maximum=1,
                       doc="Fraction of the non-zero flow vectors replaced by random ones "
                           "(netsim.analysis.foe.with_outliers, seeded by the point's seed)."),
    "flow": Scalar("str", default="truth", choices=("truth", "network"),
                   doc="truth: the stimulus's exact flow, written into population flow, "
                       "then the config's run.steps; network: the config's own flow after "
                       "its run.steps "
                       "(Horn-Schunck), no outliers."),
})
def foe_outliers(exp, out: Path, params: Mapping[str, Any], seed: int | None) -> dict:
    """FOE error in px (``error_px``) of one method on one flow field: the stimulus's
    exact flow with a fraction of random vectors (the network then steps run.steps), or the
    network's own Horn-Schunck flow; the baselines see the same vectors.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/foe_plane.yaml")
    >>> m = foe_outliers(exp, Path("."), {"method": "least_squares", "fraction": 0.0,
    ...                                   "flow": "truth"}, 0)
    >>> m["error_px"] < 1e-9
    True
    """
    from netsim.analysis.foe import flow_lines, foe_least_squares, foe_ransac, with_outliers
    from netsim.experiment import simulator_for

    seed = int(seed or 0)
    sim = simulator_for(exp)
    t = sim.stimulus.meta["truth"]
    truth = np.array([t["foe_x"], t["foe_y"]])
    method = params["method"]
    if params["flow"] == "network":
        sim.step(int(exp.config["run"]["steps"]))
        flow = np.stack([sim["flow"].field("u"), sim["flow"].field("v")], axis=-1)
    else:
        flow = with_outliers(sim.stimulus.flow[0], float(params["fraction"]), seed=seed)
        if method == "network":
            pop = sim.model.populations["flow"]
            pop.state[0], pop.state[1] = flow[..., 0], flow[..., 1]
            sim.step(int(exp.config["run"]["steps"]))  # the network's pipeline depth
    if method == "network":
        est = sim.model.readouts["foe_star"].read().best
    else:
        lines = flow_lines(flow, min_speed=1e-6)
        est = foe_least_squares(lines) if method == "least_squares" else \
            foe_ransac(lines, seed=seed)
    return {"error_px": float(np.hypot(*(np.asarray(est) - truth)))}


@point_function("combined_motion", params={
    "flow": Scalar("str", default="horn_schunck", choices=("horn_schunck", "exact"),
                   doc="horn_schunck: the network's own flow from the frames; exact: the "
                       "scene's exact flow written into flow0..2, whose Horn-Schunck units are "
                       "removed (netsim.paper.combined.exact_flow): the upper bound."),
    "rotation_deg": Scalar("float", default=None, nullable=True, exclusive_minimum=0,
                           doc="Rotation per frame in degrees: the stimulus's "
                               "angular_velocity scaled to this norm (its axis kept); null: "
                               "the config's."),
    "steps": Scalar("int", default=None, nullable=True, minimum=1,
                    doc="Steps to run; null: the config's run.steps."),
})
def combined_motion(exp, out: Path, params: Mapping[str, Any], seed: int | None) -> dict:
    """The combined flow-and-motion network (``networks/combined*.yaml``) on a scene with
    truth at one rotation per frame; its errors after the run
    (:mod:`netsim.paper.combined`): ``axis_deg``, ``magnitude_rel`` (|Omega|, relative),
    ``v_T_rel`` (v_T at the origin, relative to the body's RMS point speed), ``iou`` (the
    ``members`` segmentation against body 1), ``band`` and ``interior`` (flow0's endpoint
    error, px), ``deleted`` (smoothing links of avg0 the masks cut), ``found``, and the
    scene's ``rotation_deg_per_frame``.  NaN where the network found nothing.

    Examples
    --------
    >>> from netsim.paper.combined import SMALL
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/combined_one_body.yaml", SMALL)
    >>> m = combined_motion(exp, Path("."), {"flow": "exact", "rotation_deg": 8.0,
    ...                                      "steps": 12}, 0)
    >>> round(m["rotation_deg_per_frame"], 6), m["found"], m["band"]
    (8.0, 'motion', 0.0)
    """
    import dataclasses

    from netsim.experiment import simulator_for
    from netsim.paper.combined import (
        deleted_links,
        exact_flow,
        flow_errors,
        motion_errors,
        segmentation_iou,
    )

    if params.get("rotation_deg") is not None:
        cfg = _plain_dict(exp.config)
        stim = cfg["stimulus"]
        if "angular_velocity" not in stim:
            raise exp.error(("stimulus",), "rotation_deg scales the stimulus's "
                            "angular_velocity, which this stimulus has not")
        w = np.asarray(stim["angular_velocity"], float)
        stim["angular_velocity"] = (w / np.linalg.norm(w)
                                    * np.radians(float(params["rotation_deg"]))).tolist()
        exp = dataclasses.replace(exp, config=cfg)
    sim = simulator_for(exp)
    if params["flow"] == "exact":
        exact_flow(sim)
    sim.step(int(params.get("steps") or exp.config["run"]["steps"]))
    m = motion_errors(sim)
    f = flow_errors(sim)
    return {"axis_deg": m["axis_deg"], "magnitude_rel": m["magnitude_rel"],
            "v_T_rel": m["v_T_rel"], "iou": segmentation_iou(sim), "band": f["band"],
            "interior": f["interior"], "deleted": deleted_links(sim), "found": m["found"],
            "rotation_deg_per_frame": m["rotation_deg_per_frame"]}


def _texture_names() -> list[str]:
    from netsim.stimuli.scenes3d import TEXTURES

    return list(TEXTURES)


@point_function("combined_count", params={
    "n_bodies": Scalar("int", default=1, minimum=1,
                       doc="Bodies in the random scene (netsim.stimuli.scenes3d."
                           "random_bodies)."),
    "texture": Scalar("str", default="gravel", choices=_texture_names,
                      doc="Every body's texture (a name of scenes3d's TEXTURES)."),
    "min_visible": Scalar("float", default=0.03, exclusive_minimum=0.0, maximum=1.0,
                          doc="A drawn scene is used only if every body covers at least "
                              "this fraction of the image in frame 0; otherwise the next "
                              "draw of the seed is taken (``draws`` counts them).  Default "
                              "0.03, 1.5 times the shipped networks' confidence threshold "
                              "(min_fraction 0.02 of the records): a body at the threshold "
                              "is found or not by chance."),
    "max_draws": Scalar("int", default=50, minimum=1,
                        doc="Draws per seed before the point fails."),
    "separate": Scalar("bool", default=True,
                       doc="No two bodies intersect (random_bodies' separate: their "
                           "bounding spheres 0.1 apart).  false: the scenes before "
                           "2026-12-18, whose solids could pass through each other."),
    "steps": Scalar("int", default=None, nullable=True, minimum=0,
                    doc="Steps (default: the config's run.steps)."),
    "noise": Scalar("float", default=0.0, minimum=0.0,
                    doc="Gaussian noise on the frames, grey levels (netsim.stimuli.degrade)."),
    "depth_holes": Scalar("float", default=0.0, minimum=0.0, maximum=0.99,
                          doc="Fraction of the depth set unknown (NaN), in blobs "
                              "(netsim.stimuli.degrade)."),
})
def combined_count(exp, out: Path, params: Mapping[str, Any], seed: int | None) -> dict:
    """A several-bodies combined network (``networks/combined_bodies*.yaml``) on one random
    scene: ``n_bodies`` bodies of :func:`netsim.stimuli.scenes3d.random_bodies`, drawn
    from ``(seed, draw)`` until every body covers ``min_visible`` of the image, rendered
    with the config's image size, focal length and frames.  Returns the count
    (:func:`netsim.paper.combined.bodies_errors`: ``count_ok``, ``n_found``,
    ``duplicates``, ``phantoms``, ``missed``), ``draws``, the smallest body's
    ``min_visible_px``, per true body ``visible_px`` and ``found_truth`` (whether a found
    body matched it; keys "1", "2", ...), the worst matched body's ``worst_axis_deg``,
    ``worst_magnitude_rel``, ``worst_v_T_rel``, ``min_iou`` (of the matched bodies with an
    estimate; NaN if none), and
    flow0's ``band`` and ``interior`` endpoint errors.  ``noise`` and ``depth_holes``
    degrade the rendered scene (:func:`netsim.stimuli.degrade.degrade`, seeded by the
    seed); the truth stays the clean scene's.

    Examples
    --------
    >>> from netsim.paper.combined import SMALL_FINE
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/combined_two_bodies.yaml", SMALL_FINE + [
    ...     "network=../networks/combined_bodies_frozen_fill.yaml"])
    >>> m = combined_count(exp, Path("."), {"n_bodies": 2, "steps": 2, "texture": "gravel",
    ...                                     "min_visible": 0.03, "max_draws": 50}, 0)
    >>> m["n_true"], m["n_found"], m["count_ok"]
    (2, 0, False)
    """
    import dataclasses

    from netsim.errors import NetsimError
    from netsim.experiment import simulator_for
    from netsim.paper.combined import bodies_errors, flow_errors
    from netsim.stimuli.scenes3d import random_bodies, render_scene

    n = int(params["n_bodies"])
    cfg = _plain_dict(exp.config)
    stim = cfg["stimulus"]
    size = stim.get("image_size", [128, 128])
    focal = float(stim.get("focal_length", 128.0))
    frames = int(stim.get("n_frames", 4))
    base = 0 if seed is None else int(seed)
    for draw in range(int(params["max_draws"])):
        bodies = [dict(b, texture=params["texture"])
                  for b in random_bodies(n, np.random.default_rng([base, draw]),
                                         separate=bool(params.get("separate", True)))]
        labels = render_scene(bodies, n_frames=2, image_size=size,
                              focal_length=focal).meta["labels"][0]
        visible = np.bincount(labels.ravel(), minlength=n + 1)[1:]
        if visible.min() >= float(params["min_visible"]) * labels.size:
            break
    else:
        raise NetsimError(f"combined_count: no draw of seed {base} in "
                          f"{params['max_draws']} has every body on "
                          f"{params['min_visible']} of the image", key="point.max_draws")
    cfg["stimulus"] = {"kind": "scene3d", "n_frames": frames, "image_size": size,
                       "focal_length": focal, "bodies": bodies,
                       "noise": float(params.get("noise") or 0.0),
                       "depth_holes": float(params.get("depth_holes") or 0.0),
                       "degrade_seed": base}
    sim = simulator_for(dataclasses.replace(exp, config=cfg))
    sim.step(int(params.get("steps") if params.get("steps") is not None
                 else exp.config["run"]["steps"]))
    e = bodies_errors(sim)
    f = flow_errors(sim)
    matched = [b for b in e["bodies"] if b["truth"] > 0]

    def worst(key: str) -> float:  # the largest error among the matched bodies with one
        vals = np.array([float(b[key]) for b in matched], float)
        return float(np.nanmax(vals)) if np.isfinite(vals).any() else float("nan")

    return {"n_true": e["n_true"], "n_found": e["n_found"], "count_ok": e["count_ok"],
            "duplicates": e["duplicates"], "phantoms": e["phantoms"], "missed": e["missed"],
            "draws": draw + 1, "min_visible_px": int(visible.min()),
            "visible_px": {str(j + 1): int(px) for j, px in enumerate(visible)},
            "found_truth": {str(j + 1): any(b["truth"] == j + 1 for b in matched)
                            for j in range(n)},
            "worst_axis_deg": worst("axis_deg"), "worst_magnitude_rel": worst("magnitude_rel"),
            "worst_v_T_rel": worst("v_T_rel"),
            "min_iou": (float(np.nanmin([float(b["iou"]) for b in matched]))
                        if matched else float("nan")),
            "band": f["band"], "interior": f["interior"]}


def _plain_dict(x):
    """A config's read-only mappings and tuples as plain dicts and lists (to edit a copy)."""
    if isinstance(x, Mapping):
        return {k: _plain_dict(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain_dict(v) for v in x]
    return x
