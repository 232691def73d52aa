"""Unit functions of the rigid-body networks (Section 4): accelerations, 3-d flow, clocks.

- ``accelerations``: each record keeps the last three velocity frames of its point and
  produces ``a1 = (v2 - v1) / dt``, ``a2 = (v3 - v2) / dt`` (text after (4.4)) when its
  input advances.
- ``frame_accumulator``: a Hough accumulator (H, C = H / sum H) that integrates its votes
  once per input frame, at a fixed step of the frame (a clock): the stage of a pipeline
  whose relation also reads readouts that settle during the frame.
- ``frame_delay``: a ``delay`` on the same clock, taking its input once per frame.
- ``flow3d``: 3-d flow records (x, y, z, vx, vy, vz, confidence) from a depth and an optic
  flow population by (2.2) and (4.1) (:func:`netsim.rigid.flow3d.flow3d_records`).
"""

from __future__ import annotations

import numpy as np

from netsim.builder.units.accumulator import accumulate
from netsim.registry import unit_function
from netsim.spec.schema import Scalar

HISTORY = ("v0x", "v0y", "v0z", "v1x", "v1y", "v1z", "v2x", "v2y", "v2z", "t0", "t1", "t2")
ACCEL = ("a1x", "a1y", "a1z", "a2x", "a2y", "a2z")


@unit_function(
    "accelerations",
    fields=HISTORY + ACCEL + ("frames", "valid"),
    sites=("input",),
    site_fields={"input": ("vx", "vy", "vz", "t")},
    params={},
    # Skippable: without a new frame at its input nothing changes (the history only moves
    # when the input does), and the votes downstream are counted once per frame.
    stateless=True,
)
def accelerations(ctx):
    """Two accelerations of each tracked point from its last three velocities (4.3).

    The ``input`` site reads ``(vx, vy, vz, t)`` of the records (a ``one_to_one`` link).
    When ``t`` differs from the newest stored time the history shifts (v0 <- v1 <- v2 <-
    input) and, once three frames are held, ``a1 = (v1 - v0) / (t1 - t0)``,
    ``a2 = (v2 - v1) / (t2 - t1)`` and ``valid = 1`` (0 before).  The paper's
    ``v2 = v(x + v1 dt, t + dt)`` follows the point with the optic flow; tracks already
    follow their points.

    Example network: ``networks/rigid_motion.yaml``.

    Examples
    --------
    One record whose v_x runs 0, 1, 3, 6 at t = 0, 0.5, 1, 1.5 (one frame per step):
    from the third frame on, a1 and a2 are the finite differences (1 - 0) / 0.5 = 2,
    (3 - 1) / 0.5 = 4, then 4 and (6 - 3) / 0.5 = 6:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "a", "retina": [1, 1], "populations": {
    ...     "rec": {"kind": "retinotopic", "fields": ["vx", "vy", "vz", "t"]},
    ...     "acc": {"kind": "retinotopic", "fields": [*HISTORY, *ACCEL, "frames", "valid"],
    ...             "unit": {"function": "accelerations"}, "sites": {"input": {}}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "rec", "to": "acc.input",
    ...                      "fields": ["vx", "vy", "vz", "t"]}}}))
    >>> frames = np.zeros((4, 4, 1, 1))  # (frame, field, row, column)
    >>> frames[:, 0, 0, 0], frames[:, 3, 0, 0] = [0, 1, 3, 6], [0, 0.5, 1, 1.5]
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "rec", ("vx", "vy", "vz", "t"),
    ...                                             every=1, stacked=True))
    >>> for _ in range(4):
    ...     sim.step()
    ...     print([float(sim["acc"].field(f)[0, 0]) for f in ("a1x", "a2x", "valid")])
    [0.0, 0.0, 0.0]
    [0.0, 0.0, 0.0]
    [2.0, 4.0, 1.0]
    [4.0, 6.0, 1.0]
    """
    i = ctx.pop.index
    prev, out = ctx.prev, ctx.out
    x = ctx.site("input")
    t_new = x[3]
    frames = prev[i["frames"]]
    new = (frames == 0) | (t_new != prev[i["t2"]])
    if not new.any():
        out[...] = prev
        return
    # Every field is written below.  Where every record got a new frame (tracks, one
    # frame a step), np.where(new, a, b) is a itself: a plain copy of the same values.
    every = bool(new.all())

    def pick(a, b):
        return a if every else np.where(new, a, b)

    for lag in ("0", "1"):  # shift the history where a new frame arrived
        nxt = str(int(lag) + 1)
        for c in ("x", "y", "z"):
            out[i[f"v{lag}{c}"]] = pick(prev[i[f"v{nxt}{c}"]], prev[i[f"v{lag}{c}"]])
        out[i[f"t{lag}"]] = pick(prev[i[f"t{nxt}"]], prev[i[f"t{lag}"]])
    for k, c in enumerate(("x", "y", "z")):
        out[i[f"v2{c}"]] = pick(x[k], prev[i[f"v2{c}"]])
    out[i["t2"]] = pick(t_new, prev[i["t2"]])
    out[i["frames"]] = frames + new
    full = out[i["frames"]] >= 3
    dt1 = out[i["t1"]] - out[i["t0"]]
    dt2 = out[i["t2"]] - out[i["t1"]]
    ok = full & (dt1 > 0) & (dt2 > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        for c in ("x", "y", "z"):
            a1 = (out[i[f"v1{c}"]] - out[i[f"v0{c}"]]) / dt1
            a2 = (out[i[f"v2{c}"]] - out[i[f"v1{c}"]]) / dt2
            out[i[f"a1{c}"]] = np.where(ok, a1, 0.0)
            out[i[f"a2{c}"]] = np.where(ok, a2, 0.0)
    out[i["valid"]] = ok.astype(out.dtype)


def _off_phase(params, step: int) -> bool:
    """The frame clock's hold: every step but the frame's ``phase`` (``held`` of
    :func:`netsim.registry.unit_function`: the engine skips these evaluations)."""
    return step % int(params["every"]) != int(params["phase"])


def _clock(what: str) -> dict:
    """The frame clock's parameters (frame_accumulator, frame_delay): ``every`` and
    ``phase``, the step of each frame at which ``what``."""
    return {
        "every": Scalar("int", exclusive_minimum=0,
                        doc="Steps per input frame: must equal the config's input.every."),
        "phase": Scalar("int", default=0, minimum=0,
                        doc="Step of each frame (0 .. every-1, counted from the step after "
                            f"the frame arrived) at which {what}."),
    }


@unit_function(
    "frame_accumulator",
    fields=("potential", "output"),
    held=_off_phase,
    params={
        **_clock("the votes are taken"),
        "mode": Scalar("str", default="integrate", choices=("integrate", "replace"),
                       doc="integrate: H <- (1 - decay) H + votes; replace: H <- votes."),
        "decay": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                        doc="Fraction of H lost at each frame (integrate)."),
        "normalise": Scalar("bool", default=True,
                        doc="Output C(b) = H(b) / sum H (the paper's confidence); false: H."),
    },
)
def frame_accumulator(ctx):
    """Hough accumulator on a clock: H(b) takes its votes once per input frame.

    At the step ``phase`` of every frame (``ctx.step % every == phase``) the votes of all
    sites are added to H (``integrate``, with ``decay``) or replace it; at every other
    step H and C are held.  This is how a stage whose relation reads readouts of earlier
    stages (the rescaled omega space, Figure 7b; the nine-frame (|Omega|, v_Tk) spaces,
    Figure 8b) counts each frame once, after those readouts have settled.  The output is
    C(b) = H(b) / sum H (Section 2).

    Example network: ``networks/rigid_motion.yaml``.

    Examples
    --------
    Votes [1, 0, 3] that never change, ``every: 2``, ``phase: 1``: H takes them at steps
    1 and 3 (counted from 0) only, while C stays H / sum H:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> axis = {"name": "b", "range": [0, 2], "bins": 3}
    >>> model = build(network_from_data({"name": "h", "populations": {
    ...     "x": {"kind": "value", "axis": axis, "fields": ["output"]},
    ...     "acc": {"kind": "value", "axis": axis, "sites": {"votes": {"function": "sum"}},
    ...             "unit": {"function": "frame_accumulator", "every": 2, "phase": 1}}},
    ...     "links": {"xv": {"kind": "one_to_one", "from": "x", "to": "acc.votes"}}}))
    >>> model.populations["x"].state[0] = [1.0, 0.0, 3.0]
    >>> sim = Simulator(model)
    >>> for _ in range(5):
    ...     sim.step()
    ...     print(sim["acc"].field("potential").tolist(), sim["acc"].output.tolist())
    [0.0, 0.0, 0.0] [0.0, 0.0, 0.0]
    [1.0, 0.0, 3.0] [0.25, 0.0, 0.75]
    [1.0, 0.0, 3.0] [0.25, 0.0, 0.75]
    [2.0, 0.0, 6.0] [0.25, 0.0, 0.75]
    [2.0, 0.0, 6.0] [0.25, 0.0, 0.75]
    """
    p = ctx.params
    ctx.out[...] = ctx.prev
    if ctx.step % int(p["every"]) != int(p["phase"]):
        return
    accumulate(ctx)


@unit_function(
    "frame_delay",
    sites=("input",),
    held=_off_phase,
    params={
        **_clock("the input is taken"),
    },
)
def frame_delay(ctx):
    """A ``delay`` on a clock: the fields read at the ``input`` site, taken once per input
    frame at the step ``phase`` (``ctx.step % every == phase``) and held at every other step.

    The one-unit ``motion`` populations of ``networks/rigid_motion.yaml`` hold the
    ``rigid_estimate`` of the readouts this way: their link reads every stage's readout,
    which settle one after another during the frame (phases 1 to 5), so a plain ``delay``
    re-evaluated the estimate (a pass over every record, :func:`slope_weights` and the
    centroid) at each of them; clocked at the frame's last step it takes the settled
    readouts once, the value the plain delay ends the frame with.

    Examples
    --------
    A new input every step, ``every: 3``, ``phase: 2``: the input is taken at steps 2 and 5
    (counted from 0), one step late as a ``delay``, and held in between:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "d", "retina": [1, 1], "populations": {
    ...     "x": {"kind": "retinotopic", "fields": ["a"]},
    ...     "late": {"kind": "retinotopic", "fields": ["a"], "sites": {"input": {}},
    ...              "unit": {"function": "frame_delay", "every": 3, "phase": 2}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "x", "to": "late.input"}}}))
    >>> frames = np.arange(1.0, 8.0).reshape(7, 1, 1)
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "x", ("a",), every=1))
    >>> held = []
    >>> for _ in range(6):
    ...     sim.step()
    ...     held.append(float(sim["late"].field("a")[0, 0]))
    >>> held
    [0.0, 0.0, 3.0, 3.0, 3.0, 6.0]
    """
    p = ctx.params
    if ctx.step % int(p["every"]) != int(p["phase"]):
        ctx.out[...] = ctx.prev
        return
    x = ctx.site("input")
    n = min(x.shape[0], ctx.out.shape[0])
    ctx.out[:n] = x[:n]
    ctx.out[n:] = ctx.prev[n:]


FLOW3D_FIELDS = ("x", "y", "z", "vx", "vy", "vz", "confidence")


@unit_function(
    "flow3d",
    fields=FLOW3D_FIELDS,
    sites=("depth", "flow"),
    site_fields={"depth": ("depth at t", "depth at t + dt"), "flow": ("u", "v")},
    params={
        "focal_length": Scalar("quantity", exclusive_minimum=0.0,
                               doc="f in pixels; may be the stimulus quantity "
                                   "focal_length (the scene's own), so the network "
                                   "fits a stimulus of any focal length."),
        "dt": Scalar("float", default=1.0, exclusive_minimum=0.0, doc="Frame interval."),
        "convention": Scalar("str", default="paper", choices=("paper", "pinhole"),
                             doc="paper: (2.1) x' = x f / (f - z); pinhole: x' = f X / Z."),
        "pixel_size": Scalar("float", default=None, nullable=True,
                             doc="World length of a pixel (paper convention); default "
                                 "1 / focal_length."),
        "evaluate_at": Scalar("str", default="midpoint", choices=("midpoint", "start"),
                              doc="Where (2.2) is evaluated (netsim.rigid.flow3d)."),
        "continuity": Scalar("float", default=None, nullable=True, minimum=0.0,
                             doc="Depth-continuity tolerance along the flow (depth "
                                 "units): records whose flow end point is not on the "
                                 "surface they started from (the next depth spans more "
                                 "than this over the sample's footprint, or differs "
                                 "from the start's by more) get confidence 0 "
                                 "(netsim.rigid.flow3d.vz_along_flow).  null (default): "
                                 "off."),
    },
    stateless=True,
    pure=True,
)
def flow3d(ctx):
    """3-d flow records from depth and optic flow, (2.1), (2.2) and (4.1).

    The ``depth`` site reads two fields, the depth z of this frame and the next (a
    ``one_to_one`` link from the depth population), the ``flow`` site the optic flow
    (u, v) between them; ``vz`` is taken along the flow with interpolated depth (4.1),
    then ``vx, vy`` from (2.2).  Records where the next depth cannot be sampled get
    confidence 0.  Wraps :func:`netsim.rigid.flow3d.flow3d_records`.  A population with
    a ``region`` field and a ``region`` site (optional) carries the label read there with
    its records (the depth-continuous regions of ``depth_regions``, for
    ``rotation_axis_from_velocity_differences``'s ``same_region``); other extra fields
    keep their values.

    Examples
    --------
    As in :func:`~netsim.rigid.flow3d.flow3d_records`: a fronto-parallel plane at z = -1
    (f = 64 px) whose image moves 8 px per frame slides at v_x = 0.25 focal lengths per
    frame; the records whose flow leaves the 16-column image get confidence 0:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "f", "retina": [3, 16], "populations": {
    ...     "depth": {"kind": "retinotopic", "fields": ["z0", "z1"]},
    ...     "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "rec": {"kind": "retinotopic", "fields": list(FLOW3D_FIELDS),
    ...             "unit": {"function": "flow3d", "focal_length": 64.0},
    ...             "sites": {"depth": {}, "flow": {}}}},
    ...     "links": {
    ...         "d": {"kind": "one_to_one", "from": "depth", "fields": ["z0", "z1"],
    ...               "to": "rec.depth"},
    ...         "f": {"kind": "one_to_one", "from": "flow", "fields": ["u", "v"],
    ...               "to": "rec.flow"}}}))
    >>> model.populations["depth"].state[:] = -1.0   # z0 = z1 = -1
    >>> model.populations["flow"].state[0] = 8.0     # u = 8 px, v = 0
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> [float(sim["rec"].field(f)[1, 4]) for f in ("vx", "vy", "vz", "confidence")]
    [0.25, 0.0, 0.0, 1.0]
    >>> sim["rec"].field("confidence")[1].tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    from netsim.rigid.flow3d import flow3d_records

    p = ctx.params
    depth = ctx.site("depth")
    flow = ctx.site("flow")
    rec = flow3d_records(depth[0], depth[1], np.moveaxis(flow[:2], 0, -1), p["focal_length"],
                         dt=p["dt"], convention=p["convention"],
                         evaluate_at=p["evaluate_at"], pixel_size=p["pixel_size"],
                         continuity=p["continuity"])
    for name in FLOW3D_FIELDS:
        ctx.out[ctx.index(name)] = getattr(rec, name)
    for i, name in enumerate(ctx.pop.fields):
        if name not in FLOW3D_FIELDS:
            ctx.out[i] = ctx.prev[i]
    if "region" in ctx.pop.fields and "region" in ctx.pop.sites:
        ctx.out[ctx.index("region")] = ctx.site("region")[0]


@unit_function("delay", sites=("input",), stateless=True, pure=True)
def delay(ctx):
    """A pipeline stage: the fields read at the ``input`` site, one step later.

    The population's fields take the site's fields in order (a ``one_to_one`` link with
    as many ``fields``).  Used to align two inputs of a later stage so that it runs once
    per frame: ``networks/rigid_motion.yaml`` delays the accelerations by the step the
    coarse omega space needs, so the rescaled space sees both change together.

    Examples
    --------
    A new input frame every step: the delay population holds the previous one.

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "d", "retina": [1, 2], "populations": {
    ...     "x": {"kind": "retinotopic", "fields": ["a"]},
    ...     "late": {"kind": "retinotopic", "fields": ["a"], "unit": {"function": "delay"},
    ...              "sites": {"input": {}}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "x", "to": "late.input"}}}))
    >>> frames = np.array([[[1.0, 2.0]], [[3.0, 4.0]], [[5.0, 6.0]]])
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "x", ("a",), every=1))
    >>> sim.step()
    >>> sim["x"].field("a").tolist(), sim["late"].field("a").tolist()
    ([[3.0, 4.0]], [[1.0, 2.0]])
    """
    x = ctx.site("input")
    n = min(x.shape[0], ctx.out.shape[0])
    ctx.out[:n] = x[:n]
    ctx.out[n:] = ctx.prev[n:]


@unit_function("member_gate", sites=("input", "members"), stateless=True, pure=True,
               params={"gate": Scalar("quantity", default=1.0, minimum=0.0,
                                      doc="Masking on when > 0 (the last field is the "
                                          "membership), off when 0 (1 for every record: "
                                          "no masking).  May be an expression over "
                                          "stimulus quantities: the velocity-pairs "
                                          "network gives velocity_noise, so the masking "
                                          "follows the declared measurement noise.")})
def member_gate(ctx):
    """Backward masking across frames (Section 6): a pipeline stage, as ``delay``, whose
    last field is a vote weight, the record's membership of the body found before.

    The fields but the last take the ``input`` site's fields in order, one step later;
    the last takes the ``members`` site's first field (``members`` of the rigid networks,
    1 for the records recursive filtering kept at the end of the previous frame, 0 for
    the others) where some record is a member, and 1 for every record while none is (no
    body found yet: every record votes).  A link that takes it as its ``weight`` lets only
    the body found so far vote: the records that cannot have the found motion (noise
    vectors, other bodies) lose their votes, as the paper sets their confidence to zero
    before the next transform.  With ``gate: 0`` the last field is 1 for every record
    (no masking: the link votes as with ``weight: 1``).  Used by
    ``networks/rigid_motion_velocity_pairs.yaml`` (the rescaled omega space, ``gate:
    velocity_noise``: masking while measurement noise is declared): with noisy
    velocities the pairs of a body point and a noise vector lay a background that leans
    toward the body's axis and shifts the rescaled maximum by about a degree
    (docs/rigid-body.md).

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "g", "retina": [1, 3], "populations": {
    ...     "x": {"kind": "retinotopic", "fields": ["a", "m"]},
    ...     "gate": {"kind": "retinotopic", "fields": ["a", "weight"],
    ...              "unit": {"function": "member_gate"},
    ...              "sites": {"input": {}, "members": {}}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "x", "fields": ["a"],
    ...                      "to": "gate.input"},
    ...               "m": {"kind": "one_to_one", "from": "x", "fields": ["m"],
    ...                     "to": "gate.members"}}}))
    >>> frames = np.array([[[[1.0, 2.0, 3.0]], [[0.0, 0.0, 0.0]]],
    ...                    [[[4.0, 5.0, 6.0]], [[1.0, 0.0, 1.0]]]])
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "x", ("a", "m"), every=1,
    ...                                             stacked=True))
    >>> sim.step()
    >>> sim["gate"].field("weight").tolist()   # no member yet: everyone votes
    [[1.0, 1.0, 1.0]]
    >>> sim.step()
    >>> sim["gate"].field("a").tolist(), sim["gate"].field("weight").tolist()
    ([[4.0, 5.0, 6.0]], [[1.0, 0.0, 1.0]])
    """
    x = ctx.site("input")
    n = min(x.shape[0], ctx.out.shape[0] - 1)
    ctx.out[:n] = x[:n]
    ctx.out[n:-1] = ctx.prev[n:-1]
    m = ctx.site("members")[0]
    member = np.isfinite(m) & (m > 0)
    on = float(ctx.params["gate"]) > 0
    ctx.out[-1] = np.where(member, 1.0, 0.0) if on and member.any() else 1.0


@unit_function("axis_latch", fields=("potential", "output"), sites=("input",), stateless=True,
               params={"max_angle": Scalar("float", default=0.15, exclusive_minimum=0.0,
                                           doc="Radians: the held space is replaced when "
                                               "the input's maximum is further than this "
                                               "from the held maximum (another peak, not a "
                                               "hop to a neighbouring bin).")})
def axis_latch(ctx):
    """Hold an (omega_y, omega_z) space's evidence while its maximum stays put: H <- the
    ``input`` site's first field when H is all zero or when the input's maximum axis is
    more than ``max_angle`` from the held one (either sign); else H is kept.  The output
    is C = H / sum H (as ``accumulator``'s).

    A coarse space whose maximum is the centre of a rescaled space that integrates over
    frames must not move: votes taken around one centre and read around another put the
    fine maximum a coarse bin off.  With noisy velocities the coarse maximum of a broad
    body peak hops between neighbouring bins from frame to frame (0.9-1.3 deg of error in
    docs/rigid-body.md); behind a latch the rescaled space keeps one centre, the first
    frame's maximum (it spans +-11 deg around it), and moves only to another peak (a body
    found in a later frame where the first frame's maximum was a crossing of noise).
    Used by ``networks/rigid_motion_velocity_pairs.yaml`` (``omega_first``).

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> axes = [{"name": "omega_y", "range": [-1, 1], "bins": 5},
    ...         {"name": "omega_z", "range": [-1, 1], "bins": 5}]
    >>> model = build(network_from_data({"name": "l", "populations": {
    ...     "x": {"kind": "parameter", "axes": axes, "fields": ["output"]},
    ...     "first": {"kind": "parameter", "axes": axes, "sites": {"input": {}},
    ...               "unit": {"function": "axis_latch", "max_angle": 0.6}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "x", "to": "first.input"}}}))
    >>> frames = np.zeros((4, 5, 5))
    >>> frames[1:, 2, 2] = [1.0, 2.0, 2.0]          # a peak at the axis (1, 0, 0) ...
    >>> frames[2, 2, 3] = 3.0                       # ... moves by 30 deg: held
    >>> frames[3, 0, 2] = 9.0                       # another peak, 90 deg away: taken
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "x", ("output",), every=1))
    >>> for _ in range(5):
    ...     sim.step()
    ...     print(np.argwhere(sim["first"].field("potential") > 0).tolist())
    []
    [[2, 2]]
    [[2, 2]]
    [[0, 2], [2, 2]]
    [[0, 2], [2, 2]]
    """
    i_h, i_c = ctx.index("potential"), ctx.index("output")
    held = ctx.prev[i_h]
    new = np.nan_to_num(ctx.site("input")[0])
    h = held
    if not np.any(held != 0):
        h = new
    elif np.any(new != 0):
        ys, zs = ctx.pop.axis_centres()

        def axis(H):
            i, j = np.unravel_index(np.argmax(H), H.shape)
            w = np.array([np.sqrt(max(0.0, 1.0 - ys[i] ** 2 - zs[j] ** 2)), ys[i], zs[j]])
            return w / np.linalg.norm(w)

        if abs(float(axis(held) @ axis(new))) < np.cos(float(ctx.params["max_angle"])):
            h = new
    ctx.out[i_h] = h
    total = float(h.sum())
    ctx.out[i_c] = h / total if total != 0.0 else 0.0
