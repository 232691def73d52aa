"""Several rigid bodies: what the network holds per body, and its errors against the truth.

A several-bodies network (``networks/rigid_bodies.yaml``) keeps each body's answer as
network state: ``motion_<b>`` (one unit holding the ``rigid_estimate`` fields: found,
omega, Omega, v_T, x_b(t), v_b, t) and ``consistent_<b>`` (per record: ``output`` 1 for
the body's members, ``found`` 1 when the body is there).  :func:`read_bodies` reads them
(nothing is computed here but units: the screw axis from x_b, v_b and Omega, and degrees);
:func:`body_errors` compares them with a stimulus's per-body truth
(``meta["bodies"]`` of :func:`netsim.stimuli.bodies.rigid_bodies`) and labels.
"""

from __future__ import annotations

import numpy as np

from netsim.rigid.motion import change_origin, screw_axis
from netsim.rigid.rotation import directed_axis_angle

__all__ = ["body_errors", "body_populations", "is_bodies", "match_bodies", "max_bodies",
           "read_bodies"]


def body_populations(model, b: int):
    """``(found, members)``: the populations that say whether body ``b`` is found (their
    ``found`` field) and which records are its members (``output``), or None.

    A track network (``networks/rigid_bodies.yaml``) keeps both in ``consistent_<b>``; an
    image network (``networks/combined_bodies*.yaml``) has its confidence threshold in
    ``gate_<b>`` and its recursive filtering in ``members_<b>``.  Either way the estimate
    is ``motion_<b>``.

    Examples
    --------
    >>> import netsim
    >>> [p.name for p in body_populations(netsim.load("configs/bodies_three.yaml").model, 1)]
    ['consistent_1', 'consistent_1']
    """
    pops = model.populations
    if f"motion_{b}" not in pops:
        return None
    if f"consistent_{b}" in pops:
        return pops[f"consistent_{b}"], pops[f"consistent_{b}"]
    if f"gate_{b}" in pops and f"members_{b}" in pops \
            and "found" in pops[f"gate_{b}"].index and "vT_x" in pops[f"motion_{b}"].index:
        return pops[f"gate_{b}"], pops[f"members_{b}"]
    return None


def max_bodies(model) -> int:
    """How many bodies the network can find: its ``consistent_1``, ``consistent_2``, ...
    (``gate_<b>`` and ``members_<b>`` in an image network), each with ``motion_<b>``.

    Examples
    --------
    >>> import netsim
    >>> max_bodies(netsim.load("configs/bodies_three.yaml").model)
    4
    >>> max_bodies(netsim.load("configs/experiment1.yaml").model)
    0
    """
    b = 0
    while body_populations(model, b + 1) is not None:
        b += 1
    return b


def is_bodies(model) -> bool:
    """Whether ``model`` is a several-bodies network (``motion_1`` and ``consistent_1``, or
    ``gate_1`` and ``members_1``).

    Examples
    --------
    >>> import netsim
    >>> is_bodies(netsim.load("configs/bodies_three.yaml").model)
    True
    """
    return max_bodies(model) > 0


def _field(pop, name: str) -> np.ndarray:
    return pop.state[pop.index[name]].reshape(-1)


def read_bodies(model) -> dict:
    """The bodies the network found, in physical units (plain numbers and lists).

    Returns ``{"n_bodies": n, "max_bodies": B, "bodies": [...], "residue": r}`` (``r``
    records claimed by no body); each found body (its
    ``consistent_<b>.found`` is 1) has ``body`` (b), ``omega`` (unit axis),
    ``omega_angles_deg`` (azimuth, elevation), ``magnitude`` (|Omega|, rad per frame),
    ``rotation_deg_per_frame``, ``Omega``, ``v_T`` (the velocity of the body point at the
    viewer's origin), ``x_b`` and ``v_b`` (the origin advanced by (4.2) and the translation
    there), ``screw_point``, ``screw_translation``, ``members`` (record indices) and
    ``n_members``, ``time`` (the frame's).

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/bodies_three.yaml",  # one body: settled in 12 steps
    ...                   ["stimulus.n_bodies=1", "input.every=12"])
    >>> sim.step(36)
    >>> r = read_bodies(sim.model)
    >>> r["n_bodies"], r["max_bodies"], r["bodies"][0]["n_members"], r["residue"]
    (1, 4, 150, 0)
    """
    pops = model.populations
    out = []
    n = 0
    for b in range(1, max_bodies(model) + 1):
        found_pop, cons = body_populations(model, b)
        motion = pops[f"motion_{b}"]
        n = int(np.prod(cons.shape))
        # found is one value for the body (the same in every unit of a gate)
        if not _field(found_pop, "found").size or _field(found_pop, "found").max() < 0.5:
            continue
        m = {f: float(_field(motion, f)[0]) for f in motion.fields}
        if m["found"] < 2:
            continue
        w, W, x_b, v_b, v_T = (np.array([m[f"{p}_{c}"] for c in "xyz"])
                               for p in ("omega", "Omega", "xb", "vb", "vT"))
        screw = screw_axis(x_b, v_b, W)
        members = np.flatnonzero(_field(cons, "output") > 0.5)
        mag = float(np.linalg.norm(W))
        out.append({
            "body": b, "omega": w.tolist(),
            "omega_angles_deg": [float(np.degrees(np.arctan2(w[1], w[0]))),
                                 float(np.degrees(np.arcsin(np.clip(w[2], -1.0, 1.0))))],
            "magnitude": mag, "rotation_deg_per_frame": float(np.degrees(mag)),
            "Omega": W.tolist(), "v_T": v_T.tolist(), "x_b": x_b.tolist(),
            "v_b": v_b.tolist(), "screw_point": screw.point.tolist(),
            "screw_translation": float(screw.translation), "time": m["t"],
            "n_members": int(members.size), "members": members.tolist()})
    claimed = sum(b["n_members"] for b in out)  # disjoint: a claimed record is excluded
    return {"n_bodies": len(out), "max_bodies": max_bodies(model), "bodies": out,
            "residue": n - claimed}


def match_bodies(members: list, labels: np.ndarray) -> dict:
    """Match found bodies to true bodies: each found body (its ``members``, flat indices
    into ``labels``) to the true label most of its members carry (labels >= 0 are bodies,
    < 0 noise or background; -1: a phantom).

    Returns ``truth`` (one label per found body), ``duplicates`` (found bodies matched to a
    true body matched before), ``phantoms`` (matched to no body) and ``matched`` (the set
    of true labels some found body matched).

    Examples
    --------
    >>> lab = np.array([0, 0, 0, 1, 1, -1, -1])
    >>> m = match_bodies([[0, 1, 3], [3, 4, 2], [0, 2], [5, 6]], lab)
    >>> m["truth"], m["duplicates"], m["phantoms"], sorted(m["matched"])
    ([0, 1, 0, -1], 1, 1, [0, 1])
    """
    labels = np.asarray(labels).reshape(-1)
    seen: set[int] = set()
    truth, duplicates, phantoms = [], 0, 0
    for mem in members:
        mem_labels = labels[np.asarray(mem, int)]
        body_labels = mem_labels[mem_labels >= 0]
        j = int(np.bincount(body_labels).argmax()) if body_labels.size else -1
        truth.append(j)
        if j < 0:
            phantoms += 1
            continue
        if j in seen:
            duplicates += 1
        seen.add(j)
    return {"truth": truth, "duplicates": duplicates, "phantoms": phantoms, "matched": seen}


def body_errors(found: dict, stimulus) -> dict:
    """Each found body against the true body most of its members belong to.

    Per found body: ``truth`` (the label it was matched to; -1: noise or nothing),
    ``omega_deg`` (sign included), ``magnitude_rel``, ``v_T_rel`` (v_b against the true
    velocity at the estimated x_b, over the true body's RMS point speed),
    ``screw_distance``, ``precision``, ``recall`` and ``iou`` of the members against the
    labels.  Overall: ``n_true``, ``n_found``, ``duplicates`` (found bodies matched to a
    true body matched before), ``phantoms`` (matched to no body), ``missed`` (true bodies
    no found body matched) and ``count_ok``.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/bodies_three.yaml",  # one body: settled in 12 steps
    ...                   ["stimulus.n_bodies=1", "input.every=12"])
    >>> sim.step(36)
    >>> e = body_errors(read_bodies(sim.model), sim.stimulus)
    >>> e["count_ok"], e["bodies"][0]["iou"], e["bodies"][0]["omega_deg"] < 0.1
    (True, 1.0, True)
    """
    truth = stimulus.meta["bodies"]
    labels = np.asarray(stimulus.labels)
    dt = float(stimulus.meta.get("dt", 1.0))
    match = match_bodies([b["members"] for b in found["bodies"]], labels)
    seen, duplicates, phantoms = match["matched"], match["duplicates"], match["phantoms"]
    rows = []
    for body, j in zip(found["bodies"], match["truth"]):
        members = np.asarray(body["members"], int)
        row: dict = {"body": body["body"], "truth": j}
        if j < 0:
            rows.append(row)
            continue
        t = truth[j]
        k = min(int(round(body["time"] / dt)), len(t["Omega"]) - 1)
        W = np.asarray(t["Omega"][k], float)
        t_xb, t_vb = np.asarray(t["x_b"][k], float), np.asarray(t["v_b"][k], float)
        Wf, x_b, v_b = (np.asarray(body[n], float) for n in ("Omega", "x_b", "v_b"))
        true_screw, screw = screw_axis(t_xb, t_vb, W), screw_axis(x_b, v_b, Wf)
        d = true_screw.direction / np.linalg.norm(true_screw.direction)
        off = screw.point - true_screw.point
        is_j = labels == j
        mask = np.zeros(labels.shape, bool)
        mask[members] = True
        hits = int(np.count_nonzero(mask & is_j))
        row.update(
            omega_deg=float(directed_axis_angle(np.asarray(body["omega"]), W)),
            magnitude_rel=float(body["magnitude"] / np.linalg.norm(W) - 1.0),
            v_T_rel=float(np.linalg.norm(v_b - change_origin(t_xb, t_vb, W, x_b))
                          / float(t["rms_speed"])),
            screw_distance=float(np.linalg.norm(off - (off @ d) * d)),
            precision=hits / max(int(mask.sum()), 1),
            recall=hits / max(int(is_j.sum()), 1),
            iou=hits / max(int(np.count_nonzero(mask | is_j)), 1))
        rows.append(row)
    n_true = len(truth)
    missed = n_true - len(seen)
    return {"n_true": n_true, "n_found": found["n_bodies"], "duplicates": duplicates,
            "phantoms": phantoms, "missed": missed,
            "count_ok": bool(found["n_bodies"] == n_true and not duplicates and not phantoms
                             and not missed),
            "bodies": rows}


def format_bodies(found: dict, errors: dict | None) -> list[str]:
    """The lines ``netsim run`` prints for a several-bodies network.

    Examples
    --------
    >>> print("\\n".join(format_bodies({"n_bodies": 0, "max_bodies": 4, "bodies": []}, None)))
    bodies: 0 found (at most 4)
    """
    lines = [f"bodies: {found['n_bodies']} found (at most {found['max_bodies']})"
             + (f", {found['residue']} records of no body" if found.get("residue") else "")]
    rows = {r["body"]: r for r in (errors or {}).get("bodies", [])}
    for body in found["bodies"]:
        w, xb, vb, p = body["omega"], body["x_b"], body["v_b"], body["screw_point"]
        lines.append(f"  body {body['body']}: omega = ({w[0]:.4f}, {w[1]:.4f}, {w[2]:.4f}), "
                     f"|Omega| = {body['magnitude']:.6g} rad/frame "
                     f"({body['rotation_deg_per_frame']:.4g} deg/frame), "
                     f"{body['n_members']} members")
        lines.append(f"    x_b = ({xb[0]:.4g}, {xb[1]:.4g}, {xb[2]:.4g}), v_b = ({vb[0]:.4g}, "
                     f"{vb[1]:.4g}, {vb[2]:.4g}) per frame; screw axis through ({p[0]:.4g}, "
                     f"{p[1]:.4g}, {p[2]:.4g}), sliding {body['screw_translation']:.4g}")
        r = rows.get(body["body"])
        if r is not None and "omega_deg" in r:
            lines.append(f"    against true body {r['truth']}: omega {r['omega_deg']:.3g} deg, "
                         f"|Omega| {100 * r['magnitude_rel']:+.3f} %, v_T "
                         f"{100 * r['v_T_rel']:.3f} % of the RMS speed; members precision "
                         f"{r['precision']:.3f}, recall {r['recall']:.3f}, IoU {r['iou']:.3f}")
        elif r is not None and "axis_deg" in r:   # an image network on a rendered scene
            lines.append(f"    against true body {r['truth']}: axis {_num(r['axis_deg'])} deg, "
                         f"|Omega| {_pct(r['magnitude_rel'])}, v_T {_pct(r['v_T_rel'])} of "
                         f"the RMS speed; members IoU {_num(r.get('iou'))}")
        elif r is not None:
            lines.append("    against the truth: no true body (a phantom)")
    if errors:
        lines.append(f"  against the truth: {errors['n_true']} bodies; "
                     f"{errors['duplicates']} duplicate, {errors['phantoms']} phantom, "
                     f"{errors['missed']} missed")
    return lines


def _num(x) -> str:
    return f"{x:.3g}" if isinstance(x, (int, float)) and np.isfinite(x) else "n/a"


def _pct(x) -> str:
    return f"{100 * x:.3f} %" if isinstance(x, (int, float)) and np.isfinite(x) else "n/a"
