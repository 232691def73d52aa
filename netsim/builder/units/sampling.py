"""Unit functions of the combined flow-and-motion network (``networks/combined.yaml``).

- ``sample_displaced``: a retinotopic field sampled at displaced positions, bilinearly
  (:func:`scipy.ndimage.map_coordinates`): the paper's point-following
  ``v2 = v(x + v1 dt, t + dt)`` (text after (4.4)) done by units, not by Python after
  the run.
- ``point_accelerations``: a1 = (v2 - v1) / dt, a2 = (v3 - v2) / dt (4.3) from three
  velocity sites of one followed point.
- ``open_until_marked``: marks that let everything through until some unit is marked
  (a gate for masks whose marks come from an estimate that does not exist yet);
  ``body_gate``: the same for body b of several, the earlier bodies' records excluded
  and a confidence threshold (backward masking, Section 6).
"""

from __future__ import annotations

import hashlib
import threading

import numpy as np
from scipy import ndimage

from netsim.errors import NetsimError
from netsim.registry import unit_function
from netsim.spec.schema import Scalar


def sample_at(values: np.ndarray, d_col: np.ndarray, d_row: np.ndarray, order: int = 1
              ) -> tuple[np.ndarray, np.ndarray]:
    """``values`` ``(n, H, W)`` sampled at ``(row + d_row, col + d_col)`` of every pixel,
    and whether that position lies inside the image (1.0) or not (0.0).

    Outside positions take the nearest edge value (``mode='nearest'``).

    Examples
    --------
    A ramp 10 * col sampled half a pixel to the right: 10 * col + 5, except in the last
    column, whose displaced position is outside:

    >>> ramp = 10.0 * np.indices((2, 4))[1][None]
    >>> got, inside = sample_at(ramp, np.full((2, 4), 0.5), np.zeros((2, 4)))
    >>> got[0, 0].tolist(), inside[0].tolist()
    ([5.0, 15.0, 25.0, 30.0], [1.0, 1.0, 1.0, 0.0])
    """
    H, W = values.shape[-2:]
    rows, cols = np.indices((H, W), dtype=float)
    rows = rows + d_row
    cols = cols + d_col
    inside = ((rows >= 0) & (rows <= H - 1) & (cols >= 0) & (cols <= W - 1)
              & np.isfinite(rows) & np.isfinite(cols))
    rows = np.where(np.isfinite(rows), rows, 0.0)
    cols = np.where(np.isfinite(cols), cols, 0.0)
    out = np.stack([ndimage.map_coordinates(np.asarray(v, float), [rows, cols], order=order,
                                            mode="nearest") for v in values])
    return out, inside.astype(float)


@unit_function(
    "sample_displaced",
    sites=("at", "field"),
    site_fields={"at": ("u (columns)", "v (rows)")},
    params={
        "order": Scalar("int", default=1, minimum=0, maximum=5,
                        doc="Spline order of the sampling (1: bilinear)."),
        "scale": Scalar("float", default=1.0,
                        doc="The displacement is scale * (u, v) pixels (dt in frames)."),
    },
    stateless=True,
    pure=True,
)
def sample_displaced(ctx):
    """A retinotopic field read at displaced positions: the point-following of (4.3).

    The ``at`` site holds a displacement (u, v) in pixels (columns, rows) at every unit,
    e.g. the optic flow of the previous frame pair (or a sum of two such links: the
    point's position after two frames); the ``field`` site the values to sample.  The
    population's first fields take the ``field`` site's values at ``x + scale (u, v)``,
    bilinear (``order``: 1) via :func:`scipy.ndimage.map_coordinates`; a field named
    ``inside`` is 1 where that position is inside the image, else 0, and a field named
    ``confidence`` is set to 0 there.

    Example network: ``networks/combined.yaml`` (``v2 = v(x + v1 dt, t + dt)``).

    Examples
    --------
    The field 10 * col + row read where a flow of (0.5, 1) px carries each pixel:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "s", "retina": [3, 4], "populations": {
    ...     "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "val": {"kind": "retinotopic", "fields": ["a"]},
    ...     "moved": {"kind": "retinotopic", "fields": ["a", "inside"],
    ...               "unit": {"function": "sample_displaced"},
    ...               "sites": {"at": {}, "field": {}}}},
    ...     "links": {
    ...         "d": {"kind": "one_to_one", "from": "flow", "fields": ["u", "v"],
    ...               "to": "moved.at"},
    ...         "f": {"kind": "one_to_one", "from": "val", "fields": ["a"],
    ...               "to": "moved.field"}}}))
    >>> r, c = np.indices((3, 4))
    >>> model.populations["val"].state[0] = 10.0 * c + r
    >>> model.populations["flow"].state[:] = [[[0.5]], [[1.0]]]
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> sim["moved"].field("a")[0].tolist(), sim["moved"].field("inside")[2].tolist()
    ([6.0, 16.0, 26.0, 31.0], [0.0, 0.0, 0.0, 0.0])
    """
    at = ctx.site("at")
    values = ctx.site("field")
    fields = ctx.pop.fields
    n = len(fields) - (1 if "inside" in fields else 0)
    if values.shape[0] < n or at.shape[0] < 2:
        raise NetsimError(f"sample_displaced: population '{ctx.pop.name}' has {n} fields to "
                          f"fill but its field site reads {values.shape[0]} (and 'at' needs "
                          f"two: u, v; found {at.shape[0]})",
                          key=f"populations.{ctx.pop.name}.sites")
    s = float(ctx.params["scale"])
    got, inside = sample_at(values[:n], s * at[0], s * at[1], int(ctx.params["order"]))
    if "confidence" in fields:  # a position outside the image has no record
        got[[f for f in fields if f != "inside"].index("confidence")] *= inside
    k = 0
    for i, name in enumerate(fields):
        if name == "inside":
            ctx.out[i] = inside
        else:
            ctx.out[i] = got[k]
            k += 1


POINT_ACCEL_FIELDS = ("a1x", "a1y", "a1z", "a2x", "a2y", "a2z", "valid")


@unit_function(
    "point_accelerations",
    fields=POINT_ACCEL_FIELDS,
    sites=("v1", "v2", "v3"),
    site_fields={s: ("vx", "vy", "vz", "confidence") for s in ("v1", "v2", "v3")},
    params={
        "dt": Scalar("float", default=1.0, exclusive_minimum=0.0, doc="Frame interval."),
        "min_confidence": Scalar("float", default=0.999,
                                 doc="valid = 1 only where every velocity site's fourth "
                                     "field (a confidence, or inside) is at least this."),
        "min_speed": Scalar("float", default=0.0, minimum=0.0,
                            doc="valid = 0 where |v1| is below this (length per frame): a "
                                "static background has no rotation to find, and its "
                                "accelerations are the flow's noise."),
    },
    stateless=True,
    pure=True,
)
def point_accelerations(ctx):
    """a1 = (v2 - v1) / dt, a2 = (v3 - v2) / dt of one point followed through three frames
    (4.3); the sites hold its velocity at x, at x + v1 dt and at x + v1 dt + v2 dt.

    Each site reads (vx, vy, vz, c), c a confidence (flow3d's) or ``inside``
    (sample_displaced's): ``valid`` is 1 where all three c are at least
    ``min_confidence`` (and the accelerations finite), else 0, and the accelerations are
    0 there; ``min_speed`` also leaves out points slower than it.

    Example network: ``networks/combined.yaml``.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> pops = {f"p{k}": {"kind": "retinotopic", "fields": ["vx", "vy", "vz", "c"]}
    ...         for k in (1, 2, 3)}
    >>> pops["acc"] = {"kind": "retinotopic", "fields": list(POINT_ACCEL_FIELDS),
    ...                "unit": {"function": "point_accelerations", "dt": 0.5},
    ...                "sites": {"v1": {}, "v2": {}, "v3": {}}}
    >>> links = {f"l{k}": {"kind": "one_to_one", "from": f"p{k}", "to": f"acc.v{k}",
    ...                    "fields": ["vx", "vy", "vz", "c"]}
    ...          for k in (1, 2, 3)}
    >>> model = build(network_from_data({"name": "a", "retina": [1, 2],
    ...                                  "populations": pops, "links": links}))
    >>> for k, vx in ((1, 0.0), (2, 1.0), (3, 3.0)):
    ...     model.populations[f"p{k}"].state[0] = vx
    ...     model.populations[f"p{k}"].state[3] = [1.0, 0.0]  # the second unit: no confidence
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> [sim["acc"].field(f)[0].tolist() for f in ("a1x", "a2x", "valid")]
    [[2.0, 0.0], [4.0, 0.0], [1.0, 0.0]]
    """
    dt = float(ctx.params["dt"])
    v = [ctx.site(s) for s in ("v1", "v2", "v3")]
    ok = np.ones(ctx.pop.shape, bool)
    for s in v:
        ok &= s[3] >= ctx.params["min_confidence"]
    a1 = (v[1][:3] - v[0][:3]) / dt
    a2 = (v[2][:3] - v[1][:3]) / dt
    ok &= np.all(np.isfinite(a1), axis=0) & np.all(np.isfinite(a2), axis=0)
    if ctx.params["min_speed"] > 0:
        ok &= np.sqrt(np.sum(v[0][:3] ** 2, axis=0)) >= ctx.params["min_speed"]
    for k, c in enumerate("xyz"):
        ctx.out[ctx.index(f"a1{c}")] = np.where(ok, a1[k], 0.0)
        ctx.out[ctx.index(f"a2{c}")] = np.where(ok, a2[k], 0.0)
    ctx.out[ctx.index("valid")] = ok
    for i, name in enumerate(ctx.pop.fields):
        if name not in POINT_ACCEL_FIELDS:
            ctx.out[i] = ctx.prev[i]


@unit_function(
    "open_until_marked",
    fields=("output",),
    sites=("marks", "prior"),
    params={
        "threshold": Scalar("float", default=0.5, doc="A unit is marked at >= threshold."),
        "prior_threshold": Scalar("float", default=0.0,
                                  doc="While nothing is marked, a unit is open where its "
                                      "prior site is >= this (no prior site: everywhere)."),
        "min_marks": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                            doc="The marks count only when at least this fraction of the "
                                "units the prior admits is marked (0: any mark)."),
        "enabled": Scalar("bool", default=True,
                          doc="false: the output is 1 everywhere (the gate held open; the "
                              "feedback switch of networks/combined.yaml)."),
    },
    stateless=True,
    pure=True,
)
def open_until_marked(ctx):
    """A gate for masks fed by an estimate: while no unit of the ``marks`` site is
    marked, output 1 where the optional ``prior`` site is at least ``prior_threshold``
    (everywhere without a prior), then 1 exactly at the marked units (once they are at
    least ``min_marks`` of the units the prior admits).

    A mask that lets only the records consistent with the found motion vote would
    silence every record before the first estimate exists; behind this gate the records
    the prior admits (e.g. those that move: a ``norm`` of their velocity) vote until
    then.  A field named ``marks`` holds the marks themselves (1 everywhere when not
    enabled): what a stencil mask with ``rule: same`` reads to cut links between marked
    and unmarked units, or none; a field named ``closed`` holds ``1 - output``, which is 0
    in the initial state of the population, so a per-source mask reading it with
    ``invert: true`` lets every source vote until the gate has run.  ``enabled: false``
    holds the gate open everywhere (a feedback switch).

    Examples
    --------
    Marks [0, 0, 0], then [0, 1, 0] (one input frame per step), a prior [1, 1, 0]:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "g", "retina": [1, 3], "populations": {
    ...     "m": {"kind": "retinotopic", "fields": ["output", "prior"]},
    ...     "g": {"kind": "retinotopic", "fields": ["output"],
    ...           "unit": {"function": "open_until_marked", "prior_threshold": 0.5},
    ...           "sites": {"marks": {}, "prior": {}}}},
    ...     "links": {"l": {"kind": "one_to_one", "from": "m", "to": "g.marks"},
    ...               "p": {"kind": "one_to_one", "from": "m", "fields": ["prior"],
    ...                     "to": "g.prior"}}}))
    >>> frames = np.array([[[[0.0, 0.0, 0.0]], [[1.0, 1.0, 0.0]]],
    ...                    [[[0.0, 1.0, 0.0]], [[1.0, 1.0, 0.0]]]])
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "m", ("output", "prior"),
    ...                                             every=1, stacked=True))
    >>> sim.step()
    >>> sim["g"].output.tolist()
    [[1.0, 1.0, 0.0]]
    >>> sim.step()
    >>> sim["g"].output.tolist()
    [[0.0, 1.0, 0.0]]
    """
    _gate(ctx, exclude=False)


def _gate(ctx, exclude: bool) -> None:
    """open_until_marked's and body_gate's update (body_gate: the ``exclude`` site and the
    ``min_found`` confidence threshold)."""
    p = ctx.params
    marks = ctx.site("marks")[0] >= p["threshold"]
    out = ctx.out[ctx.index("output")]
    prior = None
    if "prior" in ctx.pop.sites and ctx.pop.sites["prior"].links:
        prior = ctx.site("prior")[0] >= p["prior_threshold"]
    found = bool(marks.any())
    if exclude:
        if ctx.pop.sites["exclude"].links:  # not claimed by an earlier body
            free = ctx.site("exclude")[0] < p["threshold"]
            marks = marks & free
            prior = free if prior is None else prior & free
        found = bool(marks.any()) and marks.sum() >= p["min_found"] * marks.size
        if not found:
            marks = np.zeros_like(marks)
    admitted = prior.sum() if prior is not None else marks.size
    # body_gate's hold: closed on the marks in the previous step (found, and its output
    # was its marks) stays closed while found.
    # (With a ``held`` field the gate says so itself: freeze keeps an output that is no
    # longer the marks.)
    freeze = bool(p.get("freeze", False))
    if freeze and not p.get("hold", False):
        raise NetsimError(f"population {ctx.pop.name!r}: body_gate's freeze acts while the "
                          "gate holds its body: set hold: true with it")
    if freeze and "held" not in ctx.pop.index:
        raise NetsimError(f"population {ctx.pop.name!r}: body_gate's freeze needs a field "
                          "'held' (fields: [output, marks, closed, found, held])")
    def was_closed() -> bool:
        if "held" in ctx.pop.index:
            return float(ctx.prev[ctx.index("held")].max(initial=0.0)) >= 0.5
        return bool(np.array_equal(ctx.prev[ctx.index("output")],
                                   ctx.prev[ctx.index("marks")]))

    held = bool(p.get("hold", False)) and found and \
        float(ctx.prev[ctx.index("found")].max(initial=0.0)) >= 0.5 and was_closed()
    closed = bool(p["enabled"]) and found and (held or marks.sum() >= p["min_marks"] * admitted)
    if not p["enabled"]:
        out[...] = 1.0
    elif closed and held and freeze:  # the voters it closed on, less newly claimed ones
        still_free = ctx.site("exclude")[0] < p["threshold"] \
            if exclude and ctx.pop.sites["exclude"].links else True
        out[...] = (ctx.prev[ctx.index("output")] >= 0.5) & still_free
    elif closed:
        out[...] = marks
    elif prior is not None:
        out[...] = prior
    else:
        out[...] = 1.0
    if "marks" in ctx.pop.index:  # the marks themselves, for a smoothing cut
        ctx.out[ctx.index("marks")] = marks if p["enabled"] else 1.0
    if "closed" in ctx.pop.index:  # 1 - output: 0 in the initial state, so a mask that
        ctx.out[ctx.index("closed")] = 1.0 - out  # reads it inverted starts all enabled
    if "held" in ctx.pop.index:
        ctx.out[ctx.index("held")] = float(closed)
    own = ("output", "marks", "closed", "held") + (("found",) if exclude else ())
    if exclude and "found" in ctx.pop.index:
        ctx.out[ctx.index("found")] = float(found and p["enabled"])
    for i, name in enumerate(ctx.pop.fields):
        if name not in own:
            ctx.out[i] = ctx.prev[i]


_GATE_PARAMS = {
    "threshold": Scalar("float", default=0.5, doc="A unit is marked at >= threshold."),
    "prior_threshold": Scalar("float", default=0.0,
                              doc="While the body is not found, a unit is open where its "
                                  "prior site is >= this (and it is not excluded)."),
    "min_marks": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                        doc="The marks replace the prior only when they are at least this "
                            "fraction of the units the prior admits (0: any mark)."),
    "min_found": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                        doc="The body's confidence threshold: it is found (its marks count, "
                            "its marks field holds them) only when at least this fraction "
                            "of all the population's units is marked; else the marks field "
                            "is 0 and the output the prior."),
    "enabled": Scalar("bool", default=True,
                      doc="false: the output and the marks are 1 everywhere, found 0 (the "
                          "feedback switch)."),
}


@unit_function(
    "body_gate",
    fields=("output", "marks", "closed", "found"),
    sites=("marks", "prior", "exclude"),
    params={**_GATE_PARAMS,
            "hold": Scalar("bool", default=False,
                           doc="true: once the output is the marks (the body holds its own "
                               "votes), it stays the marks while the body is found, "
                               "whatever fraction of the prior's units they are (a "
                               "hysteresis: the prior's count moves with the other bodies' "
                               "claims)."),
            "freeze": Scalar("bool", default=False,
                             doc="With hold: while held, the output stays the voters it "
                                 "closed on (less records claimed since), not the current "
                                 "marks, so the body's spaces and the centroid its "
                                 "estimate is about stop moving with its members.  Needs "
                                 "a held field (1 while closed on its marks)."),
            },
    stateless=True,
    # With hold the next state depends on the state (whether the gate was closed).
    pure=lambda params: not params.get("hold", False),
)
def body_gate(ctx):
    """open_until_marked for body b of several (backward masking, Section 6): the units
    of the ``exclude`` site (>= ``threshold``: the records claimed by the bodies found
    before b) are neither marked nor admitted by the prior, so body b's votes, segment
    and claim come from the residue; ``min_found`` is the documented confidence threshold
    that says whether body b exists (fewer marks than that fraction of all units: not
    found, the marks field 0, nothing cut or claimed, the prior's unclaimed moving records
    keep voting).  ``found`` is 1 everywhere when the body is found, else 0.  Fields:
    ``output`` (who votes: the marks once they are ``min_marks`` of the prior's units,
    else the prior), ``marks``, ``closed`` = 1 - output, ``found``, and optionally
    ``held`` (1 while closed on its marks; needed by ``freeze``, which keeps the voters it
    closed on, less records claimed since, while ``hold`` holds the body: a record claimed
    for one step does not come back).

    Example network: ``networks/combined_bodies_regions.yaml``.

    Examples
    --------
    Marks [1, 1, 0, 0] with the first unit excluded, a prior everywhere: one mark of four
    units is found at min_found 0.25, not at 0.5.

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> def gate(min_found):
    ...     model = build(network_from_data({"name": "g", "retina": [1, 4], "populations": {
    ...         "m": {"kind": "retinotopic", "fields": ["mark", "prior", "ex"]},
    ...         "g": {"kind": "retinotopic", "fields": ["output", "marks", "closed", "found"],
    ...               "unit": {"function": "body_gate", "min_found": min_found},
    ...               "sites": {"marks": {}, "prior": {}, "exclude": {}}}},
    ...         "links": {s: {"kind": "one_to_one", "from": "m", "fields": [f],
    ...                       "to": f"g.{s}"}
    ...                   for s, f in (("marks", "mark"), ("prior", "prior"),
    ...                                ("exclude", "ex"))}}))
    ...     m = model.populations["m"]
    ...     m.state[0], m.state[1], m.state[2] = [1, 1, 0, 0], [1, 1, 1, 1], [1, 0, 0, 0]
    ...     sim = Simulator(model)
    ...     sim.step()
    ...     return [sim["g"].field(f)[0].tolist() for f in ("output", "marks", "found")]
    >>> gate(0.25)
    [[0.0, 1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]]
    >>> gate(0.5)   # not found: the unclaimed prior votes, nothing is marked
    [[0.0, 1.0, 1.0, 1.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
    """
    _gate(ctx, exclude=True)


#: The 8 neighbours (row, column) a mark grows to.
_NEIGHBOURS = ((-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1))


def grow_within_surfaces(marks: np.ndarray, depth: np.ndarray, reach: int,
                         tolerance: float) -> np.ndarray:
    """``marks`` grown ``reach`` times to the 8 neighbours across which the depth changes
    by at most ``tolerance`` (a geodesic dilation that stops at depth discontinuities:
    the occluding boundaries, the depth being given).

    Examples
    --------
    >>> z = np.array([[4.0, 4.0, 4.1, 8.0, 8.0]])
    >>> m = np.array([[1, 0, 0, 0, 0]], bool)
    >>> grow_within_surfaces(m, z, 1, 0.2).astype(int).tolist()
    [[1, 1, 0, 0, 0]]
    >>> grow_within_surfaces(m, z, 5, 0.2).astype(int).tolist()   # not across 4.1 -> 8
    [[1, 1, 1, 0, 0]]
    """
    cur = np.asarray(marks, bool).copy()
    depth = np.asarray(depth, float)
    h, w = cur.shape
    pad_z = np.pad(depth, 1, mode="edge")
    links = []
    for dy, dx in _NEIGHBOURS:
        zn = pad_z[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
        links.append(np.abs(zn - depth) <= tolerance)
    for _ in range(int(reach)):
        pad = np.pad(cur, 1)
        new = cur.copy()
        for (dy, dx), ok in zip(_NEIGHBOURS, links):
            new |= pad[1 + dy:1 + dy + h, 1 + dx:1 + dx + w] & ok
        if np.array_equal(new, cur):
            break
        cur = new
    return cur


@unit_function(
    "grow_marks",
    fields=("output",),
    sites=("marks", "depth"),
    params={
        "threshold": Scalar("float", default=0.5, doc="A unit is marked at >= threshold."),
        "reach": Scalar("int", default=3, minimum=0,
                        doc="Steps of growth (px, chessboard) per update: how far inside "
                            "the true boundary the marks may stop and still be grown to it."),
        "tolerance": Scalar("float", default=0.1, minimum=0.0,
                            doc="A mark grows across a link whose two ends' depths differ "
                                "by at most this (length units)."),
        "min_seed": Scalar("int", default=0, minimum=0,
                           doc="Marks grow only from connected patches (8-neighbour) of at "
                               "least this many marked units: a few records that satisfy "
                               "(4.6) by chance on another body's surface stay marked but do "
                               "not claim that surface.  0: every mark grows."),
        "min_share": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                            doc="Marks grow only within depth regions (depth_region_labels "
                                "at tolerance) of which at least this share of the units "
                                "are marked: a few records that satisfy (4.6) by chance on "
                                "another body's surface are a small share of it, however "
                                "they clump.  0: every region."),
    },
    stateless=True,
    pure=True,
)
def grow_marks(ctx):
    """Marks grown up to ``reach`` px over continuous depth (:func:`grow_within_surfaces`):
    the records that satisfy (4.6) stop a few pixels inside an occluding boundary (the
    flow and v_z there are corrupted by the edge), so a cut between them and the rest
    lies inside the body; grown over the given depth (Section 4 assumes it), the marks
    reach the depth discontinuity and the cut lies on the occluding boundary.  Holes of
    unmarked records within a marked surface are filled.  ``output`` is 1 at the grown
    marks.  Beyond the paper (recursive filtering's Figure 5 cuts at the membership's
    edge).

    Example network: ``networks/combined_warped.yaml``.

    Examples
    --------
    One row of five records: the first is marked; the depth is 4 on a surface of three
    records and 8 beyond an occluding edge, so two steps of growth stop at the edge.

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> def grown(**unit):
    ...     model = build(network_from_data({"name": "g", "retina": [1, 5], "populations": {
    ...         "m": {"kind": "retinotopic", "fields": ["mark", "z"]},
    ...         "seg": {"kind": "retinotopic", "fields": ["output"],
    ...                 "unit": {"function": "grow_marks", "reach": 2, **unit},
    ...                 "sites": {"marks": {}, "depth": {}}}},
    ...         "links": {
    ...             "a": {"kind": "one_to_one", "from": "m", "fields": ["mark"],
    ...                   "to": "seg.marks"},
    ...             "b": {"kind": "one_to_one", "from": "m", "fields": ["z"],
    ...                   "to": "seg.depth"}}}))
    ...     model.populations["m"].state[0] = [[1.0, 0.0, 0.0, 0.0, 0.0]]
    ...     model.populations["m"].state[1] = [[4.0, 4.0, 4.05, 8.0, 8.0]]
    ...     sim = Simulator(model)
    ...     sim.step()
    ...     return sim["seg"].field("output")[0].tolist()
    >>> grown()
    [1.0, 1.0, 1.0, 0.0, 0.0]

    With ``min_seed: 2`` the lone mark stays marked but does not grow:

    >>> grown(min_seed=2)
    [1.0, 0.0, 0.0, 0.0, 0.0]

    With ``min_share: 0.5`` it does not grow either: it is one of the surface's three
    records, a share of 1/3.

    >>> grown(min_share=0.5)
    [1.0, 0.0, 0.0, 0.0, 0.0]
    >>> grown(min_share=0.3)
    [1.0, 1.0, 1.0, 0.0, 0.0]
    """
    p = ctx.params
    marks = ctx.site("marks")[0] >= p["threshold"]
    depth = ctx.site("depth")[0]
    seeds = marks
    if int(p["min_seed"]) > 1:
        patches, _ = ndimage.label(marks, structure=np.ones((3, 3), bool))
        big = np.bincount(patches.ravel()) >= int(p["min_seed"])
        big[0] = False   # label 0: the unmarked units
        seeds = big[patches]
    if float(p["min_share"]) > 0.0:
        regions = _regions_of(depth, float(p["tolerance"]))
        marked = np.bincount(regions.ravel(), weights=marks.ravel())
        share = marked / np.maximum(np.bincount(regions.ravel()), 1)
        seeds = seeds & (share[regions] >= float(p["min_share"]))
    ctx.out[ctx.index("output")] = grow_within_surfaces(seeds, depth, int(p["reach"]),
                                                        float(p["tolerance"])) | marks


_REGIONS_CACHE: dict[tuple, np.ndarray] = {}
_REGIONS_LOCK = threading.Lock()  # the engine evaluates populations on several threads


def _regions_of(depth: np.ndarray, tolerance: float) -> np.ndarray:
    """:func:`depth_region_labels` as integers, remembered for the last few depth images:
    the depth is given and the same on every step, and the labelling is the costly part
    of ``grow_marks``' ``min_share`` (3.7 ms at 128 x 128, per body, per step)."""
    depth = np.ascontiguousarray(depth, float)
    key = (depth.shape, tolerance, hashlib.blake2b(depth.tobytes(), digest_size=16).digest())
    with _REGIONS_LOCK:
        labels = _REGIONS_CACHE.get(key)
        if labels is None:
            if len(_REGIONS_CACHE) >= 8:
                _REGIONS_CACHE.pop(next(iter(_REGIONS_CACHE)))
            labels = depth_region_labels(depth, tolerance).astype(np.intp)
            _REGIONS_CACHE[key] = labels
    return labels


def depth_region_labels(depth: np.ndarray, tolerance: float) -> np.ndarray:
    """Labels 1, 2, .. of the depth image's connected regions.

    Two 4-neighbours are joined where their depths differ by at most ``tolerance``; a
    larger difference is a discontinuity (an occluding boundary; the depth is given, as
    Section 4 assumes).  The regions are the connected components of that pixel graph
    (``scipy.sparse.csgraph.connected_components``), numbered in order of their first
    pixel (C order).  Every pixel gets a label, so both sides of a discontinuity keep
    their own up to the jump (a band of boundary pixels, labelled afterwards, would cut
    off thin parts and corners).  Beyond the paper.

    Examples
    --------
    A near square (depth 2) in front of a far wall (depth 8), and a face whose depth
    steps by 0.05 per pixel (continuous): two regions.

    >>> z = np.full((6, 6), 8.0)
    >>> z[1:4, 1:4] = 2.0 + 0.05 * np.arange(3)
    >>> print(depth_region_labels(z, 0.1).astype(int))
    [[1 1 1 1 1 1]
     [1 2 2 2 1 1]
     [1 2 2 2 1 1]
     [1 2 2 2 1 1]
     [1 1 1 1 1 1]
     [1 1 1 1 1 1]]
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    depth = np.asarray(depth, float)
    index = np.arange(depth.size).reshape(depth.shape)
    join_x = np.abs(np.diff(depth, axis=1)) <= tolerance
    join_y = np.abs(np.diff(depth, axis=0)) <= tolerance
    a = np.concatenate((index[:, :-1][join_x], index[:-1, :][join_y]))
    b = np.concatenate((index[:, 1:][join_x], index[1:, :][join_y]))
    graph = coo_matrix((np.ones(a.size), (a, b)), shape=(depth.size, depth.size))
    _, labels = connected_components(graph, directed=False)
    return labels.reshape(depth.shape).astype(float) + 1.0


@unit_function(
    "depth_regions",
    fields=("output",),
    sites=("depth",),
    params={
        "tolerance": Scalar("float", default=0.1, minimum=0.0,
                            doc="A 4-neighbour depth difference above this (length units) "
                                "is a discontinuity: an occluding boundary."),
    },
    stateless=True,
    pure=True,
)
def depth_regions(ctx):
    """``output``: the label (1, 2, ..) of each pixel's depth-continuous region
    (:func:`depth_region_labels`), so that records can be paired within one surface
    (``rotation_axis_from_velocity_differences``'s ``same_region``): two records of one
    region belong to one body, since the bodies are separated by occluding boundaries.
    Beyond the paper; the depth is given (Section 4).

    Example network: ``networks/combined_bodies_regions.yaml``.

    Examples
    --------
    One row: a surface at depth 4, an occluding edge, a surface at depth 8.

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "r", "retina": [1, 5], "populations": {
    ...     "z": {"kind": "retinotopic", "fields": ["z0"]},
    ...     "reg": {"kind": "retinotopic", "fields": ["output"],
    ...             "unit": {"function": "depth_regions", "tolerance": 0.1},
    ...             "sites": {"depth": {}}}},
    ...     "links": {"d": {"kind": "one_to_one", "from": "z", "to": "reg.depth"}}}))
    >>> model.populations["z"].state[0] = [[4.0, 4.05, 4.1, 8.0, 8.0]]
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> sim["reg"].field("output")[0].tolist()
    [1.0, 1.0, 1.0, 2.0, 2.0]
    """
    depth = ctx.site("depth")[0]
    ctx.out[ctx.index("output")] = depth_region_labels(depth, float(ctx.params["tolerance"]))
