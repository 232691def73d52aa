"""An image network's answer against a rendered scene's truth (:mod:`netsim.stimuli.scenes3d`).

The combined flow-and-motion networks (``networks/combined*.yaml``) compute everything
themselves; these functions only read their state and compare it with the scene's exact
flow, labels and per-body motion (``ImageSequence.meta``):

- :func:`flow_errors`: the endpoint error of ``flow0`` in a band of ``width`` px around the
  true motion boundaries (:func:`boundary_band`) and in the interior;
- :func:`motion_errors`: the rigid estimate (a ``motion<suffix>`` population's, or the
  readouts') against one body: the axis in degrees, |Omega| relative, v_T (the velocity
  at the origin ``origin0``) relative to the body's RMS point speed;
- :func:`segmentation_iou`: a ``members`` population against a body's pixels;
- :func:`bodies_errors`: for a several-bodies network (``gate_<b>``, ``members_<b>``), the
  bodies it found matched to the true bodies by their members' labels
  (:func:`netsim.analysis.bodies.match_bodies`), each with its errors.

``netsim run`` writes them to ``result.json`` (:func:`netsim.analysis.answer.answer`), and
``netsim figures --combined`` and :mod:`netsim.paper.combined` report the same numbers.
"""

from __future__ import annotations

import numpy as np

from netsim.relations.rigid import estimate_from_readouts

__all__ = ["bodies_errors", "boundary_band", "flow_errors", "has_scene_truth", "is_image_rigid",
           "motion_errors", "network_bodies", "prior_warnings", "scene_estimate", "scene_rigid",
           "segmentation_iou"]


def network_bodies(model) -> int:
    """How many bodies a combined network can find: its ``gate_1``, ``gate_2``, ... (0: a
    one-body network with ``gate``).

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> network_bodies(netsim.load("configs/combined_one_body.yaml", SMALL).model)
    0
    """
    b = 0
    while f"gate_{b + 1}" in model.populations and f"members_{b + 1}" in model.populations:
        b += 1
    return b


def boundary_band(labels: np.ndarray, width: int = 3) -> np.ndarray:
    """The ``width`` px on each side of a true motion boundary: pixels at chessboard
    distance < ``width`` from a pixel whose label differs from a 4-neighbour's.

    Examples
    --------
    >>> lab = np.zeros((1, 10), int)
    >>> lab[0, 5:] = 1
    >>> boundary_band(lab, 1).astype(int).tolist()
    [[0, 0, 0, 0, 1, 1, 0, 0, 0, 0]]
    >>> boundary_band(lab, 3).astype(int).tolist()
    [[0, 0, 1, 1, 1, 1, 1, 1, 0, 0]]
    """
    from netsim.builder.units.marks import label_boundary

    # The band the boundary_marks unit masks (combined_fill.yaml), from the true labels.
    return label_boundary(labels, max(1, int(width)))


def flow_errors(sim, *, width: int = 3, border: int = 5, population: str = "flow0",
                frame: int = 0) -> dict:
    """Mean endpoint error (px) of ``population``'s (u, v) against the scene's true flow
    of ``frame``, in the boundary band (:func:`boundary_band`) and in the interior (the
    rest), both ``border`` px away from the image edge.

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> sim = netsim.load("configs/combined_one_body.yaml", SMALL)
    >>> e = flow_errors(sim)  # step 0: flow 0, the error is the true speed
    >>> e["band"] > 0 and e["interior"] >= 0, e["n_band"] > 0
    (True, True)
    """
    seq = sim.stimulus
    labels = seq.meta["labels"][frame]
    band = boundary_band(labels, width)
    inner = np.zeros(labels.shape, bool)
    inner[border:labels.shape[0] - border, border:labels.shape[1] - border] = True
    u, v = sim[population].field("u"), sim[population].field("v")
    err = np.hypot(u - seq.flow[frame, ..., 0], v - seq.flow[frame, ..., 1])
    b, i = band & inner, ~band & inner
    return {"band": float(err[b].mean()), "interior": float(err[i].mean()),
            "n_band": int(b.sum()), "n_interior": int(i.sum())}


def _network_estimate(sim, suffix: str = ""):
    """The estimate a ``motion<suffix>`` population holds (a ``rigid_estimate`` link's
    fields: the network carried v_T to the viewer's origin itself), or None when the
    network has no such population (the readouts are then combined here)."""
    from netsim.relations.rigid import RigidEstimate
    from netsim.rigid.rotation import fold_hemisphere

    pop = sim.model.populations.get("motion" + suffix)
    if pop is None or "vT_x" not in pop.index:
        return None
    m = {f: float(pop.state[pop.index[f]].ravel()[0]) for f in pop.index}
    if m["found"] < 1:
        return RigidEstimate(None, None, None, None, None)
    w = np.array([m["omega_x"], m["omega_y"], m["omega_z"]])
    folded = fold_hemisphere(w)[0] + 0.0
    if m["found"] < 2:
        return RigidEstimate(folded, w, None, None, None)
    Om = np.array([m["Omega_x"], m["Omega_y"], m["Omega_z"]])
    return RigidEstimate(folded, w, np.array([m["mag_x"], m["mag_y"], m["mag_z"]]),
                         float(np.dot(Om, w)), np.array([m["vT_x"], m["vT_y"], m["vT_z"]]),
                         np.array([m["origin_x"], m["origin_y"], m["origin_z"]]),
                         np.array([m["vorigin_x"], m["vorigin_y"], m["vorigin_z"]]))


def scene_estimate(sim, suffix: str = ""):
    """The rigid estimate of an image network (a :class:`netsim.relations.rigid.RigidEstimate`):
    the one its ``motion<suffix>`` population holds (a ``rigid_estimate`` link's fields,
    network state), else the readouts ``omega_star<suffix>`` (and ``omega_fine_star``),
    ``T<k>_star<suffix>`` combined here about the confident records' centroid
    (``networks/combined.yaml`` declares no estimate link).

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> scene_estimate(netsim.load("configs/combined_one_body.yaml", SMALL)).omega is None
    True
    """
    held = _network_estimate(sim, suffix)
    if held is not None:
        return held
    ro = {n: r.read() for n, r in sim.model.readouts.items()}
    rec = sim.model.populations["rec0"]
    x = np.stack([rec.state[rec.index[c]].ravel() for c in "xyz"], -1)
    ok = rec.state[rec.index["confidence"]].ravel() > 0
    # the fine omega space around the coarse maximum, where the network declares one
    omega = ["omega_star" + suffix] + (["omega_fine_star" + suffix]
                                       if "omega_fine_star" + suffix in ro else [])
    return estimate_from_readouts(ro, omega, [f"T{k}_star{suffix}" for k in "xyz"], rho=x[ok])


def motion_errors(sim, body: int = 1, suffix: str = "") -> dict:
    """The readouts' rigid estimate and its errors against body ``body`` of the scene.

    ``axis_deg``: angle between the found and the true axis (sign resolved by the
    estimate); ``magnitude_rel``: | |Omega| - |Omega_true| | / |Omega_true|; ``v_T_rel``:
    |v_T - v_T_true| / (RMS speed of the body's true 3-d point velocities), v_T the
    velocity at the origin ``origin0`` = (0, 0, 0) of the records of frame pair 0 (their
    midpoint time, t = 1/2).  Missing parts of the estimate give NaN.  ``suffix``: the
    readouts of one body of a several-bodies network (``"_2"``: ``omega_star_2``,
    ``Tx_star_2``, ...).

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> sim = netsim.load("configs/combined_one_body.yaml", SMALL)
    >>> e = motion_errors(sim)  # nothing voted yet
    >>> e["found"], bool(np.isnan(e["axis_deg"]))
    ('nothing', True)
    """
    truth = sim.stimulus.meta["bodies"][body - 1]
    w = np.asarray(truth["omega"], float)
    Om = np.asarray(truth["Omega"], float)
    x_b = np.asarray(truth["x_b"], float)
    x_mid = x_b[0] + 0.5 * (x_b[1] - x_b[0])
    v_b = np.asarray(truth["v_T"], float)
    v_T_true = v_b + np.cross(Om, -x_mid)
    labels = sim.stimulus.meta["labels"][0] == body
    rec = sim.model.populations["rec0"]
    x = np.stack([rec.state[rec.index[c]][labels] for c in "xyz"], -1)
    rms = float(np.sqrt(np.mean(np.sum((v_b + np.cross(Om, x - x_mid)) ** 2, axis=1)))) \
        if len(x) else np.nan
    est = scene_estimate(sim, suffix)
    out = {"found": "nothing", "axis_deg": np.nan, "magnitude_rel": np.nan, "v_T_rel": np.nan,
           "rotation_deg_per_frame": float(np.degrees(truth["Omega_norm"])),
           "rms_point_speed": rms}
    if est.omega is None:
        return out
    cos = abs(float(np.dot(np.asarray(est.omega_folded, float), w)))
    out.update(found="axis", axis_deg=float(np.degrees(np.arccos(min(1.0, cos)))),
               omega=np.asarray(est.omega, float).tolist())
    if est.Omega is None:
        return out
    sign = np.sign(float(np.dot(est.omega, w))) or 1.0
    mag = float(est.magnitude) * sign
    out.update(found="motion", magnitude=abs(mag),
               magnitude_rel=abs(abs(mag) - truth["Omega_norm"]) / truth["Omega_norm"],
               v_T=np.asarray(est.v_T, float).tolist(),
               v_T_rel=float(np.linalg.norm(np.asarray(est.v_T) - v_T_true) / rms))
    return out


def segmentation_iou(sim, body: int = 1, frame: int = 0, population: str = "members") -> float:
    """Intersection over union of the network's segmentation (the ``members`` population:
    the records of ``rec0``, one bin per pixel in C order, that satisfy (4.6) for the
    readouts' parameters; ``members_<b>`` for body b of several) with the scene's pixels of
    ``body`` at ``frame``.

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> sim = netsim.load("configs/combined_one_body.yaml", SMALL)
    >>> segmentation_iou(sim)  # nothing is a member at step 0
    0.0
    """
    labels = sim.stimulus.meta["labels"][frame] == body
    mem = sim.model.populations[population]
    marks = (mem.state[mem.index["output"]] > 0.5).reshape(labels.shape)
    union = int((marks | labels).sum())
    return float((marks & labels).sum() / union) if union else float("nan")


def bodies_errors(sim, frame: int = 0) -> dict:
    """The bodies a several-bodies combined network found, against the scene's bodies.

    Body b is found when its gate's ``found`` field is 1 (the confidence threshold,
    ``body_gate``'s ``min_found``); its members are ``members_<b>``.  Each found body is
    matched to the true body most of its members belong to
    (:func:`netsim.analysis.bodies.match_bodies`; the static background counts as no
    body, so a body of wall records is a phantom), and gets that body's
    :func:`motion_errors` (its own readouts) and :func:`segmentation_iou` (its members).
    Returns ``n_true``, ``n_found``, ``duplicates``, ``phantoms``, ``missed``, ``count_ok``
    and ``bodies``: per found body ``body`` (b), ``truth`` (the scene's body number, 0 for
    a phantom), ``n_members``, ``iou`` and the motion errors.

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL_BODIES
    >>> sim = netsim.load("configs/combined_two_bodies.yaml",
    ...     SMALL_BODIES + ["network=../networks/combined_bodies.yaml"])
    >>> e = bodies_errors(sim)   # step 0: nothing found
    >>> e["n_true"], e["n_found"], e["missed"], e["count_ok"]
    (2, 0, 2, False)
    """
    from netsim.analysis.bodies import match_bodies

    labels = np.asarray(sim.stimulus.meta["labels"][frame])
    pops = sim.model.populations
    found, members = [], []
    for b in range(1, network_bodies(sim.model) + 1):
        gate = pops[f"gate_{b}"]
        if float(gate.state[gate.index["found"]].max()) < 0.5:
            continue
        mem = pops[f"members_{b}"]
        found.append(b)
        members.append(np.flatnonzero(mem.state[mem.index["output"]].ravel() > 0.5))
    match = match_bodies(members, labels.ravel() - 1)   # the wall (label 0) is no body
    rows = []
    for b, mem, j in zip(found, members, match["truth"]):
        row = {"body": b, "truth": j + 1, "n_members": int(mem.size)}
        if j >= 0:
            row.update(iou=segmentation_iou(sim, j + 1, frame, f"members_{b}"),
                       **motion_errors(sim, j + 1, f"_{b}"))
        rows.append(row)
    n_true = len(sim.stimulus.meta["bodies"])
    missed = n_true - len(match["matched"])
    return {"n_true": n_true, "n_found": len(found), "duplicates": match["duplicates"],
            "phantoms": match["phantoms"], "missed": missed,
            "count_ok": bool(len(found) == n_true and not match["duplicates"]
                             and not match["phantoms"] and not missed),
            "bodies": rows}


def has_scene_truth(stimulus) -> bool:
    """Whether ``stimulus`` is a rendered scene with per-body truth (labels and motions
    in its ``meta``, exact flow), as :mod:`netsim.stimuli.scenes3d` makes.

    Examples
    --------
    >>> from netsim.stimuli import make_stimulus
    >>> has_scene_truth(make_stimulus("one_body", image_size=(16, 16), focal_length=16.0))
    True
    >>> has_scene_truth(make_stimulus("square"))
    False
    """
    meta = getattr(stimulus, "meta", None) or {}
    return (getattr(stimulus, "frames", None) is not None and "labels" in meta
            and "bodies" in meta and getattr(stimulus, "flow", None) is not None)


def is_image_rigid(model) -> bool:
    """Whether ``model`` is a one-body image network: 3-d flow records ``rec0`` and the
    readouts ``omega_star``, ``Tx_star``, ``Ty_star``, ``Tz_star`` (``networks/combined.yaml``).

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> is_image_rigid(netsim.load("configs/combined_one_body.yaml", SMALL).model)
    True
    """
    return "rec0" in model.populations and all(
        n in model.readouts for n in ("omega_star", "Tx_star", "Ty_star", "Tz_star"))


def scene_rigid(sim) -> tuple[dict, str]:
    """A one-body image network's estimate in physical units
    (:func:`netsim.analysis.rigid.estimate_dict`'s keys: omega, |Omega|, x_b and v_b, the
    screw axis, ``members`` as pixel indices of frame 0 in C order) and where it came
    from: ``network:motion`` (a ``motion`` population) or ``python`` (the readouts
    combined by :func:`scene_estimate`).  The (|Omega|, v_Tk) spaces of frame pair 0 vote
    about ``origin`` (the records' centroid) or ``origin0``; x_b is that point at t = 1/2.

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL
    >>> est, source = scene_rigid(netsim.load("configs/combined_one_body.yaml", SMALL))
    >>> est["found"], source, est["n_members"]
    ('nothing', 'python', 0)
    """
    from netsim.analysis.rigid import Frame, estimate_dict

    est = scene_estimate(sim)
    pop = sim.model.populations.get("motion")
    source = "network:motion" if pop is not None and "vT_x" in pop.index else "python"
    if est.origin is not None:
        x_b, v_b = np.asarray(est.origin, float), np.asarray(est.v_origin, float)
    else:
        x_b = np.zeros(3)
        v_b = None if est.v_T is None else np.asarray(est.v_T, float)
    members = sim.model.populations.get("members")
    marks = None if members is None else members.state[members.index["output"]].ravel()
    frame = Frame(index=0, time=0.5, spaces={}, members=marks, estimate=est, v_b=v_b,
                  x_b=x_b, v_b_frames=None, magnitude_frames=None, source=source)
    return estimate_dict(frame), source


#: A moving prior that admits more than this share of the records is likely admitting a
#: static background whose flow is noise (:func:`prior_warnings`).
MAX_MOVING_SHARE = 0.5


def prior_warnings(sim, max_share: float = MAX_MOVING_SHARE) -> list[dict]:
    """A warning when the gates' prior (the ``moving`` population of
    ``networks/combined_bodies_frozen*.yaml`` and the networks that extend them: the depth
    regions whose image speed exceeds a threshold) admits more than ``max_share`` of the
    records.  A still background moves only by noise, so this is what camera noise looks
    like: Horn-Schunck gives a static wall 0.2 px/frame under 2 grey levels of noise, the
    wall's records vote for body 1, and no body is found (docs/combined.md, "Noise and
    holes in the depth").  The message names the threshold to raise and the speeds seen.

    Examples
    --------
    >>> import netsim
    >>> from netsim.paper.combined import SMALL_FINE
    >>> sim = netsim.load("configs/combined_two_bodies.yaml", SMALL_FINE + [
    ...     "network=../networks/combined_bodies_sequential.yaml"])
    >>> prior_warnings(sim)   # step 0: nothing moves yet
    []
    """
    pops = sim.model.populations
    moving = pops.get("moving")
    if moving is None or "output" not in moving.index or "regions" not in pops:
        return []
    admitted = moving.state[moving.index["output"]].ravel() > 0
    share = float(admitted.mean())
    if share <= max_share:
        return []
    speed_pop = pops.get("image_speed")   # flow0's speed, px/frame (frozen_fill and on)
    speed = None if speed_pop is None else speed_pop.state[speed_pop.index["output"]].ravel()
    regions = pops["regions"].state[pops["regions"].index["output"]].ravel()
    largest = np.bincount(regions.astype(int)).argmax()
    seen = "" if speed is None else (
        f"; the largest depth region (a background?) moves "
        f"{float(np.median(speed[regions == largest])):.3g} px/frame at the median")
    threshold = moving.params.get("threshold")
    at = "" if threshold is None else f" (threshold {threshold:g} px/frame)"
    return [{"kind": "prior", "readout": None, "population": "moving", "axis": None,
             "message": f"the moving prior admits {100 * share:.0f} % of the records"
                        f"{at}{seen}: if the background is still, its flow is noise, it "
                        f"votes for body 1 and hides the bodies; raise "
                        f"populations.moving.unit.threshold above that speed "
                        f"(docs/combined.md, 'Noise and holes in the depth')"}]
