"""Consistency units: per record, does it fit the motion a decomposition found?

Recursive filtering's test (Section 4, Figure 12) and backward masking's (Section 6) as
unit functions, one unit per record, fed the winning parameters by a ``rigid_estimate``
link (:data:`netsim.builder.links.estimate.ESTIMATE_FIELDS`) and the records by a
``one_to_one`` link, so that membership is network state that masks read:

``consistency``
    (4.6): ``|v - v_b - Omega x (x - x_b)| <= tolerance * scale`` for the found
    ``(x_b, v_b, Omega)`` (:func:`netsim.rigid.filtering.consistent`).  Its ``claimed``
    field adds the records an ``exclude`` site marks (claimed by earlier bodies), the
    marks the next body's votes are masked by; ``found`` says whether the body is there
    (``min_members`` records or more, and ``min_fraction`` of all records, the documented
    threshold that ends the search for bodies); with ``keep``, last step's members stay
    while they nearly fit (a hysteresis).
``axis_consistency``
    backward masking within a body: a record "cannot have the parameter omega" when one of
    its accelerations is not perpendicular to omega (4.3), ``|a . omega| > tolerance |a|``;
    the others may vote in the (|Omega|, v_Tk) spaces of that omega.

Example network: ``networks/rigid_bodies.yaml``.
"""

from __future__ import annotations

import numpy as np

from netsim.builder.links.estimate import ESTIMATE_FIELDS
from netsim.registry import unit_function
from netsim.rigid.filtering import velocity_spread
from netsim.spec.schema import Scalar

_F = {f: i for i, f in enumerate(ESTIMATE_FIELDS)}


def _motion(ctx) -> np.ndarray:
    """The estimate at the ``motion`` site, ``(17,)`` (the same at every unit)."""
    m = ctx.site("motion")
    return m.reshape(m.shape[0], -1)[:, 0] if m[0].size else np.zeros(m.shape[0])


#: The sites of the axis tests from velocity records (region_axis_consistency,
#: pair_axis_consistency): the records with their region, and the estimate.
_VELOCITY_SITES = {"records": ("vx", "vy", "vz", "confidence", "region"),
                   "motion": ESTIMATE_FIELDS}


def _excluded(ctx) -> np.ndarray:
    if "exclude" not in ctx.pop.sites:
        return np.zeros(ctx.pop.shape, bool)
    return ctx.site("exclude")[0] >= 0.5


@unit_function(
    "consistency",
    fields=("potential", "output", "claimed", "found"),
    sites=("records", "motion"),
    site_fields={"records": ("x", "y", "z", "vx", "vy", "vz"), "motion": ESTIMATE_FIELDS},
    params={
        "tolerance": Scalar("float", default=0.02, exclusive_minimum=0.0,
                            doc="Relative tolerance of (4.6): a record is a member when "
                                "|v - v_pred| <= tolerance * scale."),
        "scale": Scalar("str", default="spread", choices=("spread", "rms_speed"),
                        doc="spread: the RMS spread of the predicted velocities over the "
                            "records not excluded (needs no labels); rms_speed: their RMS "
                            "predicted speed."),
        "min_members": Scalar("int", default=1, minimum=1,
                              doc="A body is found when at least this many records (not "
                                  "excluded) are members; with fewer none is marked "
                                  "(found = 0): the threshold that ends the search."),
        "min_fraction": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                               doc="The same threshold as a fraction of all the "
                                   "population's units (the larger of the two counts; "
                                   "as body_gate's min_found, it scales with the image)."),
        "keep": Scalar("float", default=None, nullable=True, exclusive_minimum=0.0,
                       doc="Hysteresis: a record that was a member at the previous step "
                           "stays one while |v - v_pred| <= keep * scale (keep >= "
                           "tolerance), so one step's poorer estimate does not empty a "
                           "body whose members it still nearly fits.  None (default): "
                           "every step's test alone."),
    },
    stateless=True,
    # With keep the next state depends on the state (who was a member).
    pure=lambda params: params.get("keep") is None,
)
def consistency(ctx):
    """Recursive filtering's test (4.6) per record for the motion at the ``motion`` site.

    Sites: ``records`` (x, y, z, vx, vy, vz of each record, a ``one_to_one`` link),
    ``motion`` (a ``rigid_estimate`` link: the winning parameters), optionally
    ``exclude`` (one field; >= 0.5 marks a record claimed already: never a member, and not
    in the scale).  Fields: ``potential`` the residual in units of the tolerance
    (``|v - v_pred| / (tolerance * scale)``, <= 1 for a member, <= keep / tolerance for
    one kept by ``keep``; 0 while there is no motion), ``output`` 1 for a member,
    ``claimed`` 1 for a member or an excluded record, ``found`` (every unit) 1 when
    ``min_members`` (and ``min_fraction`` of all records) or more records are members,
    else 0 and no record is.

    Example (YAML), from ``networks/rigid_bodies.yaml``::

        consistent_<b>:
          kind: retinotopic
          fields: [potential, output, claimed, found]
          unit: {function: consistency, tolerance: 0.02, min_members: 20}
          sites: {records: {}, motion: {}, exclude: {}}

    Examples
    --------
    Three records, two of them turning with Omega = (0, 0, 0.1) about the origin; the
    third does not fit (4.6) and is not a member:

    >>> from netsim.builder.builder import build
    >>> from netsim.builder.context import UnitContext
    >>> from netsim.spec.network import network_from_data
    >>> F = ["x", "y", "z", "vx", "vy", "vz"]
    >>> model = build(network_from_data({"name": "c", "retina": [1, 3], "populations": {
    ...     "records": {"kind": "retinotopic", "fields": F},
    ...     "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS)},
    ...     "c": {"kind": "retinotopic", "fields": ["potential", "output", "claimed", "found"],
    ...           "unit": {"function": "consistency"}, "sites": {"records": {}, "motion": {}}}},
    ...     "links": {"r": {"kind": "one_to_one", "from": "records", "to": "c.records",
    ...                     "fields": F},
    ...               "m": {"kind": "one_to_one", "from": "motion", "to": "c.motion",
    ...                     "fields": list(ESTIMATE_FIELDS)}}}))
    >>> rec, mot = model.populations["records"], model.populations["motion"]
    >>> rec.state[:3, 0] = [[1.0, 0.0, 2.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]   # x, y, z
    >>> rec.state[3:, 0] = [[0.0, -0.1, 0.3], [0.1, 0.0, 0.0], [0.0, 0.0, 0.0]]  # v
    >>> mot.state[[0, 3, 6], 0] = [[2.0] * 3, [1.0] * 3, [0.1] * 3]  # found, omega, Omega
    >>> c = model.populations["c"]
    >>> consistency(UnitContext(c, np.random.default_rng(0), 0, set()))
    >>> c.next[c.index["output"]].tolist(), c.next[c.index["found"]].tolist()
    ([[1.0, 1.0, 0.0]], [[1.0, 1.0, 1.0]])
    """
    p = ctx.params
    out = ctx.out
    i_p, i_o, i_c, i_f = (ctx.index(f) for f in ("potential", "output", "claimed", "found"))
    excluded = _excluded(ctx)
    m = _motion(ctx)
    out[i_p] = 0.0
    out[i_o] = 0.0
    out[i_f] = 0.0
    if m[_F["found"]] >= 2:
        r = ctx.site("records")
        x = np.moveaxis(r[0:3], 0, -1)
        v = np.moveaxis(r[3:6], 0, -1)
        W = m[[_F["Omega_x"], _F["Omega_y"], _F["Omega_z"]]]
        xb = m[[_F["xb_x"], _F["xb_y"], _F["xb_z"]]]
        vb = m[[_F["vb_x"], _F["vb_y"], _F["vb_z"]]]
        predicted = vb + np.cross(W, x - xb)
        free = ~excluded & np.all(np.isfinite(predicted), axis=-1) \
            & np.all(np.isfinite(v), axis=-1)
        if p["scale"] == "rms_speed":
            pf = predicted[free]
            scale = float(np.sqrt(np.mean(np.sum(pf * pf, axis=-1)))) if pf.size else 0.0
        else:
            scale = velocity_spread(predicted[free])
        bound = p["tolerance"] * scale
        residual = np.linalg.norm(np.where(free[..., None], v - predicted, 0.0), axis=-1)
        member = free & (residual <= bound)
        if p.get("keep") is not None:  # last step's members stay while they nearly fit
            was = ctx.prev[i_o] >= 0.5
            member |= free & was & (residual <= max(p["keep"], p["tolerance"]) * scale)
        if bound > 0:
            out[i_p] = np.where(free, residual / bound, 0.0)
        need = max(p["min_members"], p.get("min_fraction", 0.0) * member.size)
        if np.count_nonzero(member) >= need:
            out[i_o] = member
            out[i_f] = 1.0
    out[i_c] = np.maximum(out[i_o], excluded)


@unit_function(
    "axis_consistency",
    fields=("potential", "output"),
    sites=("accel", "motion"),
    site_fields={"accel": ("a1x", "a1y", "a1z", "a2x", "a2y", "a2z", "valid"),
                 "motion": ESTIMATE_FIELDS},
    params={
        "tolerance": Scalar("float", default=0.02, exclusive_minimum=0.0, maximum=1.0,
                            doc="A record can have the axis omega when |a . omega| <= "
                                "tolerance |a| for both its accelerations (the sine of the "
                                "angle they may stray from the plane perpendicular to "
                                "omega)."),
    },
    stateless=True,
    pure=True,
)
def axis_consistency(ctx):
    """Backward masking (Section 6): the records that can have the found axis omega.

    "All v(x) which cannot have the parameter omega have their confidences set to zero":
    the accelerations of a rigid body are perpendicular to its axis (4.3), so a record can
    have omega when ``|a1 . omega| <= tolerance |a1|`` and ``|a2 . omega| <= tolerance
    |a2|``.  Sites: ``accel`` (a1, a2 and ``valid`` of the ``accelerations`` unit),
    ``motion`` (a ``rigid_estimate`` link; the axis is enough), optionally ``exclude``
    (records claimed already: 0).  ``output`` 1 for a record that can have omega (a record
    without valid accelerations cannot be told apart: 1), 0 for every record while no axis
    is found; ``potential`` the larger ``|a . omega| / |a|``.  A mask from it onto the
    (|Omega|, v_Tk) votes leaves the conditioned set voting.

    Examples
    --------
    The axis z: a record whose accelerations lie in the x-y plane can have it, one with an
    acceleration along z cannot:

    >>> from netsim.builder.builder import build
    >>> from netsim.builder.context import UnitContext
    >>> from netsim.spec.network import network_from_data
    >>> A = ["a1x", "a1y", "a1z", "a2x", "a2y", "a2z", "valid"]
    >>> model = build(network_from_data({"name": "a", "retina": [1, 2], "populations": {
    ...     "accel": {"kind": "retinotopic", "fields": A},
    ...     "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS)},
    ...     "ok": {"kind": "retinotopic", "fields": ["potential", "output"],
    ...            "unit": {"function": "axis_consistency"},
    ...            "sites": {"accel": {}, "motion": {}}}},
    ...     "links": {"a": {"kind": "one_to_one", "from": "accel", "to": "ok.accel", "fields": A},
    ...               "m": {"kind": "one_to_one", "from": "motion", "to": "ok.motion",
    ...                     "fields": list(ESTIMATE_FIELDS)}}}))
    >>> acc, mot = model.populations["accel"], model.populations["motion"]
    >>> acc.state[:, 0] = [[1, 0], [0, 0], [0, 1], [0, 1], [1, 0], [0, 0], [1, 1]]
    >>> mot.state[[0, 3], 0] = [[1.0, 1.0], [1.0, 1.0]]   # found the axis (0, 0, 1)
    >>> ok = model.populations["ok"]
    >>> axis_consistency(UnitContext(ok, np.random.default_rng(0), 0, set()))
    >>> ok.next[ok.index["output"]].tolist()
    [[1.0, 0.0]]
    """
    out = ctx.out
    i_p, i_o = ctx.index("potential"), ctx.index("output")
    m = _motion(ctx)
    out[i_p] = 0.0
    out[i_o] = 0.0
    if m[_F["found"]] < 1:
        return
    w = m[[_F["omega_x"], _F["omega_y"], _F["omega_z"]]]
    a = ctx.site("accel")
    worst = np.zeros(ctx.pop.shape)
    for j in (0, 3):
        vec = np.moveaxis(a[j:j + 3], 0, -1)
        norm = np.linalg.norm(vec, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            c = np.where(norm > 0, np.abs(vec @ w) / norm, 0.0)
        worst = np.maximum(worst, np.nan_to_num(c, nan=1.0))
    valid = a[6] > 0
    worst = np.where(valid, worst, 0.0)
    out[i_p] = worst
    out[i_o] = (worst <= ctx.params["tolerance"]) & ~_excluded(ctx)


@unit_function(
    "region_axis_consistency",
    fields=("potential", "output"),
    sites=("records", "motion"),
    site_fields=_VELOCITY_SITES,
    params={
        "tolerance": Scalar("float", default=0.2, exclusive_minimum=0.0, maximum=1.0,
                            doc="A region can have the axis omega when the median over "
                                "its records of |(v - v_med) . omega| / |v - v_med| is at "
                                "most this (v_med the region's median velocity)."),
    },
    stateless=True,
    pure=True,
)
def region_axis_consistency(ctx):
    """Backward masking (Section 6) for velocity records: the regions that can have the
    found axis omega.

    Within one rigid body (2.5) gives ``v_i - v_mean = Omega x (x_i - x_mean)``, which is
    perpendicular to omega; so a depth-continuous region (``depth_regions``: one body, the
    bodies being separated by occluding boundaries) can have omega when its records'
    velocity differences to their region's median velocity (per component) lie near the
    plane perpendicular to omega: the median over the region's confident records of
    ``|(v - v_med) . omega| / |v - v_med|`` at most ``tolerance`` (medians: the records
    at the occluding boundary carry the edge's flow; an RMS is ruled by them).  Measured
    on three_bodies (gravel, step 80, docs/combined.md): 0.08-0.14 in each body's own
    region with its true axis, 0.26-0.79 in the other regions.
    Sites: ``records`` (vx, vy, vz, confidence, region), ``motion`` (a ``rigid_estimate``
    link; the axis is enough), optionally ``exclude`` (records claimed already: 0).
    ``output`` 1 for the confident records of such a region, 0 for every record while no
    axis is found; ``potential`` the region's ratio.  A mask from it onto the (|Omega|,
    v_Tk) votes leaves the records of the bodies that can turn about omega voting, as
    ``axis_consistency`` does with accelerations.  Beyond the paper's wording (its test
    is per record with accelerations).

    Example network: ``networks/combined_bodies_regions.yaml``.

    Examples
    --------
    Two regions of one row each: region 1 turns about z (its velocity differences lie in
    the x-y plane), region 2 about x; the axis found is z.

    >>> from netsim.builder.context import UnitContext
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> R = ["vx", "vy", "vz", "confidence", "region"]
    >>> model = build(network_from_data({"name": "r", "retina": [2, 3], "populations": {
    ...     "rec": {"kind": "retinotopic", "fields": R},
    ...     "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS)},
    ...     "ok": {"kind": "retinotopic", "fields": ["potential", "output"],
    ...            "unit": {"function": "region_axis_consistency"},
    ...            "sites": {"records": {}, "motion": {}}}},
    ...     "links": {"a": {"kind": "one_to_one", "from": "rec", "to": "ok.records", "fields": R},
    ...               "m": {"kind": "one_to_one", "from": "motion", "to": "ok.motion",
    ...                     "fields": list(ESTIMATE_FIELDS)}}}))
    >>> rec, mot = model.populations["rec"], model.populations["motion"]
    >>> rec.state[0] = [[1, 0, -1], [0, 2, 1]]       # vx
    >>> rec.state[1] = [[0, 1, 0], [0, 0, 0]]        # vy
    >>> rec.state[2] = [[0, 0, 0], [1, -2, 1]]       # vz
    >>> rec.state[3] = 1.0
    >>> rec.state[4] = [[1, 1, 1], [2, 2, 2]]
    >>> mot.state[list(ESTIMATE_FIELDS).index("found")] = 1.0
    >>> mot.state[list(ESTIMATE_FIELDS).index("omega_z")] = 1.0
    >>> ok = model.populations["ok"]
    >>> region_axis_consistency(UnitContext(ok, np.random.default_rng(0), 0, set()))
    >>> ok.next[ok.index["output"]].tolist()
    [[1.0, 1.0, 1.0], [0.0, 0.0, 0.0]]
    """
    out = ctx.out
    i_p, i_o = ctx.index("potential"), ctx.index("output")
    m = _motion(ctx)
    out[i_p] = 0.0
    out[i_o] = 0.0
    if m[_F["found"]] < 1:
        return
    w = m[[_F["omega_x"], _F["omega_y"], _F["omega_z"]]]
    w = w / (np.linalg.norm(w) or 1.0)
    r = ctx.site("records")
    from scipy import ndimage

    ok = (r[3] > 0).ravel()
    # confident records by region (1, 2, ..); 0: not read
    label = np.where(ok, np.rint(r[4]).astype(np.int64).ravel() + 1 - int(np.rint(r[4]).min()),
                     0)
    index = np.unique(label[label > 0])
    if index.size == 0:
        return
    v = np.stack([c.ravel() for c in r[0:3]], -1)
    med = np.zeros((int(label.max()) + 1, 3))
    for k in range(3):
        med[index, k] = ndimage.median(v[:, k], labels=label, index=index)
    d = v - med[label]
    norm = np.linalg.norm(d, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.where(norm > 0, np.abs(d @ w) / norm, 1.0)
    ratio = np.ones(med.shape[0])
    ratio[index] = ndimage.median(c, labels=label, index=index)
    region_ratio = np.where(label > 0, ratio[label], 1.0)
    out[i_p] = region_ratio.reshape(ctx.pop.shape)
    out[i_o] = (region_ratio <= ctx.params["tolerance"]).reshape(ctx.pop.shape) \
        & ~_excluded(ctx)


@unit_function(
    "pair_axis_consistency",
    fields=("potential", "output"),
    sites=("records", "motion"),
    site_fields=_VELOCITY_SITES,
    params={
        "tolerance": Scalar("float", default=0.2, exclusive_minimum=0.0, maximum=1.0,
                            doc="A record can have the axis omega when the median over "
                                "its pairs of |(v_i - v_j) . omega| / |v_i - v_j| is at "
                                "most this (the sine of the angle its velocity "
                                "differences may stray from the plane perpendicular to "
                                "omega)."),
        "pairs": Scalar("int", default=8, exclusive_minimum=0,
                        doc="Partners per record (seeded offsets within radius px, "
                            "rotation_axis_from_velocity_differences' pairing)."),
        "radius": Scalar("float", default=24.0, exclusive_minimum=0.0,
                         doc="Partners within this many pixels of the record."),
        "seed": Scalar("int", default=0, minimum=0,
                       doc="Seed of the partners' offsets."),
        "enabled": Scalar("bool", default=True,
                          doc="false: the feedback switch is off, 1 for every record "
                              "(every record may vote; netsim.paper.combined.feedback_off)."),
    },
    stateless=True,
    pure=True,
)
def pair_axis_consistency(ctx):
    """Backward masking (Section 6) per record from velocity pairs: the records that can
    have the found axis omega.

    Within one rigid body (2.5) gives ``v_i - v_j = Omega x (x_i - x_j)``, perpendicular
    to omega, so a record can have omega when its velocity differences to its partners
    lie near the plane perpendicular to it: the median over its pairs of
    ``|(v_i - v_j) . omega| / |v_i - v_j|`` is at most ``tolerance``.  The partners are
    ``pairs`` seeded offsets within ``radius`` px (the pixels' offsets of
    ``rotation_axis_from_velocity_differences`` with ``radius``), a pair only where the
    partner is confident and of the record's own depth region (``region``: no pair across
    an occluding boundary) and the difference is not zero.  The per-record test of the
    paper ("all v(x) which cannot have the parameter omega have their confidences set to
    zero"; ``axis_consistency`` does it with accelerations), with velocity differences
    in place of accelerations; unlike ``region_axis_consistency`` it needs no region to
    be one body: bodies that touch at continuous depth share a region but not an axis.
    Sites: ``records`` (vx, vy, vz, confidence, region), ``motion`` (a ``rigid_estimate``
    link; the axis is enough), optionally ``exclude`` (records claimed already: 0).
    ``output`` 1 for a confident record that can have omega (one without a pair, in a
    region of a few pixels or at the image's edge, shows nothing: 0), 0 for every record
    while no axis is found (or its axis is zero or not finite), 1 for every record with
    ``enabled: false`` (the feedback switch off); ``potential`` the median ratio (1
    without a pair).  A mask from it onto the (|Omega|, v_Tk) votes leaves the records
    that can turn about omega voting.  Measured on a random three-body scene
    (docs/combined.md, "The magnitude stage from the records that can have the axis"):
    with the box's true axis 74 % of its records pass at 0.2, 5-30 % of the other
    bodies' and the wall's.

    Example network: ``networks/combined_bodies_axis.yaml``.

    Examples
    --------
    One row turning about z (its velocity differences in the x-y plane), the other with
    velocity differences along z; the axis found is z:

    >>> from netsim.builder.context import UnitContext
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> R = ["vx", "vy", "vz", "confidence", "region"]
    >>> model = build(network_from_data({"name": "p", "retina": [2, 4], "populations": {
    ...     "rec": {"kind": "retinotopic", "fields": R},
    ...     "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS)},
    ...     "ok": {"kind": "retinotopic", "fields": ["potential", "output"],
    ...            "unit": {"function": "pair_axis_consistency", "radius": 3.0,
    ...                     "pairs": 16},
    ...            "sites": {"records": {}, "motion": {}}}},
    ...     "links": {"a": {"kind": "one_to_one", "from": "rec", "to": "ok.records", "fields": R},
    ...               "m": {"kind": "one_to_one", "from": "motion", "to": "ok.motion",
    ...                     "fields": list(ESTIMATE_FIELDS)}}}))
    >>> rec, mot = model.populations["rec"], model.populations["motion"]
    >>> rec.state[0] = [[1, 0, -1, 0], [0, 0, 0, 0]]     # vx
    >>> rec.state[1] = [[0, 1, 0, -1], [0, 0, 0, 0]]     # vy
    >>> rec.state[2] = [[0, 0, 0, 0], [1, 2, 3, 4]]      # vz
    >>> rec.state[3] = 1.0
    >>> rec.state[4] = [[1, 1, 1, 1], [2, 2, 2, 2]]
    >>> mot.state[list(ESTIMATE_FIELDS).index("found")] = 1.0
    >>> mot.state[list(ESTIMATE_FIELDS).index("omega_z")] = 1.0
    >>> ok = model.populations["ok"]
    >>> pair_axis_consistency(UnitContext(ok, np.random.default_rng(0), 0, set()))
    >>> ok.next[ok.index["output"]].tolist()
    [[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0]]
    """
    from netsim.relations.rigid import _near_partners

    out = ctx.out
    i_p, i_o = ctx.index("potential"), ctx.index("output")
    m = _motion(ctx)
    out[i_p] = 0.0
    out[i_o] = 0.0 if ctx.params["enabled"] else 1.0
    w = m[[_F["omega_x"], _F["omega_y"], _F["omega_z"]]]
    size = float(np.linalg.norm(w))
    if not ctx.params["enabled"] or m[_F["found"]] < 1 or not np.isfinite(size) or size == 0:
        return  # off: every record may vote; no axis (or none usable): none may
    w = w / size
    r = ctx.site("records")
    shape = ctx.pop.shape
    p = ctx.params
    key = ("pair_axis_partners", shape, int(p["seed"]), int(p["pairs"]), float(p["radius"]))
    partners = ctx.pop.cache.get(key)
    if partners is None:  # the pixels' offsets are fixed: draw them once
        rows, cols = np.indices(shape)
        partners = np.stack(_near_partners(int(p["seed"]), (cols.ravel(), rows.ravel()),
                                           int(p["pairs"]), float(p["radius"])), -1)
        ctx.pop.cache[key] = partners
    v = np.stack([c.ravel() for c in r[0:3]], -1)
    confident = r[3].ravel() > 0
    region = np.rint(r[4]).ravel()
    j = np.maximum(partners, 0)
    d = v[j] - v[:, None, :]
    norm = np.linalg.norm(d, axis=-1)
    pair = ((partners >= 0) & confident[j] & (region[j] == region[:, None])
            & (norm > 0) & np.isfinite(norm))
    with np.errstate(divide="ignore", invalid="ignore"):
        c = np.where(pair, np.abs(d @ w) / np.where(pair, norm, 1.0), np.nan)
    has = pair.any(axis=1)
    ratio = np.ones(len(v))
    ratio[has] = np.nanmedian(c[has], axis=1)
    out[i_p] = ratio.reshape(shape)
    out[i_o] = (confident & has & (ratio <= p["tolerance"])).reshape(shape) \
        & ~_excluded(ctx)


@unit_function(
    "region_moving",
    fields=("potential", "output", "still"),
    sites=("speed", "region"),
    params={
        "threshold": Scalar("float", default=0.03, minimum=0.0,
                            doc="A record moves when its speed is at least this (length "
                                "per frame)."),
        "fraction": Scalar("float", default=0.25, minimum=0.0, maximum=1.0,
                           doc="A depth region moves when at least this fraction of its "
                               "records do."),
    },
    stateless=True,
    pure=True,
)
def region_moving(ctx):
    """The records of the depth regions that move as a whole: a prior for who votes.

    A rigid body's depth-continuous surface (``depth_regions``) moves everywhere, so most
    of its records are above the speed ``threshold``; the static background moves only in
    a fringe along the bodies' occluding edges, where Horn-Schunck's smoothing carries a
    body's flow onto it.  ``potential``: the fraction of each record's region that moves;
    ``output``: the record's speed where that fraction is at least ``fraction``, else 0,
    so that a gate's ``prior_threshold`` below ``threshold`` admits a moving region's slow
    records too (a slowly turning body's records near its axis) and none of a still
    region's fringe; ``still``: 1 for the records of the other regions (an ``exclude``
    for the members: the fringe, which mimics a body's flow along its edge, is no body's).
    With a moving camera every region moves: each is a body.  Beyond
    the paper; the depth is given (Section 4).

    Example network: ``networks/combined_bodies_moving.yaml``.

    Examples
    --------
    Region 1 (three records) moves in two of them, region 2 in one of three:

    >>> from netsim.builder.context import UnitContext
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "m", "retina": [2, 3], "populations": {
    ...     "rec": {"kind": "retinotopic", "fields": ["speed", "region"]},
    ...     "mv": {"kind": "retinotopic", "fields": ["potential", "output", "still"],
    ...            "unit": {"function": "region_moving", "threshold": 0.03,
    ...                     "fraction": 0.5},
    ...            "sites": {"speed": {}, "region": {}}}},
    ...     "links": {"s": {"kind": "one_to_one", "from": "rec", "fields": ["speed"],
    ...                     "to": "mv.speed"},
    ...               "r": {"kind": "one_to_one", "from": "rec", "fields": ["region"],
    ...                     "to": "mv.region"}}}))
    >>> rec = model.populations["rec"]
    >>> rec.state[0] = [[0.05, 0.01, 0.04], [0.0, 0.2, 0.0]]
    >>> rec.state[1] = [[1, 1, 1], [2, 2, 2]]
    >>> mv = model.populations["mv"]
    >>> region_moving(UnitContext(mv, np.random.default_rng(0), 0, set()))
    >>> mv.next[mv.index["output"]].tolist()
    [[0.05, 0.01, 0.04], [0.0, 0.0, 0.0]]
    >>> np.round(mv.next[mv.index["potential"]], 3).tolist()
    [[0.667, 0.667, 0.667], [0.333, 0.333, 0.333]]
    >>> mv.next[mv.index["still"]].tolist()
    [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]
    """
    speed = ctx.site("speed")[0]
    region = np.rint(ctx.site("region")[0]).astype(np.int64)
    s, lab = speed.ravel(), region.ravel()
    lab = lab - min(int(lab.min()), 0) if lab.size else lab  # labels from 0 up
    moving = np.isfinite(s) & (s >= ctx.params["threshold"])
    counts = np.bincount(lab)
    frac = np.bincount(lab, weights=moving) / np.maximum(counts, 1)
    share = frac[lab]
    out = ctx.out
    out[ctx.index("potential")] = share.reshape(speed.shape)
    moves = share >= ctx.params["fraction"]
    out[ctx.index("output")] = np.where(moves, np.where(np.isfinite(s), s, 0.0), 0.0
                                        ).reshape(speed.shape)
    out[ctx.index("still")] = (~moves).reshape(speed.shape)
