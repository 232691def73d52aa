"""The ``accumulator`` unit function: H(b) integrates votes, C(b) = H(b) / sum H (Section 2)."""

from __future__ import annotations

import numpy as np

from netsim.builder.units.basic import _copy_other_fields
from netsim.registry import unit_function
from netsim.spec.schema import Scalar


@unit_function(
    "accumulator",
    fields=("potential", "output"),
    params={
        "mode": Scalar("str", default="integrate", choices=("integrate", "replace"),
                       doc="integrate: H <- (1 - decay) H + votes each time new votes "
                           "arrive (evidence adds up over steps and input frames); replace: "
                           "H <- votes (H is the current evidence only; use it when the "
                           "source relaxes or runs every step, e.g. Horn-Schunck flow or a "
                           "winner-take-all population)."),
        "decay": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                        doc="Fraction of H lost each time new votes arrive (integrate)."),
        "normalise": Scalar("bool", default=True,
                            doc="Output C(b) = H(b) / sum_b H(b) (the paper's confidence); "
                                "false: output H(b)."),
    },
    # Skippable: while no population feeding its sites ran in the previous step there are
    # no new votes, and the accumulator's next state equals its current one.  This is how
    # a static source is counted once, not once per step.
    stateless=True,
    # In mode replace H <- votes: a function of the sites alone, so equal votes need not
    # be scattered again (integrate adds them once per new arrival and is not pure).
    pure=lambda params: params.get("mode", "integrate") == "replace",
)
def accumulator(ctx):
    """Hough accumulator: potential H(b), output the confidence C(b) = H(b) / sum_b H(b).

    The paper's H(b), "the number of times the value b occurs in the union of all sets
    B_k", and its normalisation C(b) (Section 2, "Hough Methodology").  The votes are the
    sum over every site of its first field (``constraint`` link families scatter-add
    there).  New votes: the engine runs this unit function only in steps after a
    population feeding one of its sites ran (a new input frame, or a source with a unit
    function), so evidence that does not change is counted once; with ``mode:
    integrate`` votes from successive frames add up, with ``decay`` weighting older
    frames by (1 - decay)^k.  When sum H = 0 the output is 0.

    Example (YAML), from ``networks/foe.yaml``::

        lines:
          kind: parameter
          axes: [{name: r, range: [-182, 182], bins: 729, units: px},
                 {name: theta, range: [-1.5707963267948966, 1.5664330768877802], bins: 360,
                  units: rad}]
          unit: {function: accumulator, mode: integrate}
          sites: {votes: {function: sum}}

    Examples
    --------
    Two input frames of votes, one per step: H adds them up, C = H / sum H sums to 1, and
    the last frame, once it stops changing, is not counted again:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import InputSchedule, Simulator
    >>> from netsim.spec.network import network_from_data
    >>> axis = {"name": "b", "range": [0, 2], "bins": 3}
    >>> model = build(network_from_data({"name": "h", "populations": {
    ...     "x": {"kind": "value", "axis": axis, "fields": ["output"]},
    ...     "acc": {"kind": "value", "axis": axis, "unit": {"function": "accumulator"},
    ...             "sites": {"votes": {"function": "sum"}}}},
    ...     "links": {"xv": {"kind": "one_to_one", "from": "x", "to": "acc.votes"}}}))
    >>> frames = np.array([[1.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    >>> sim = Simulator(model, inputs=InputSchedule(frames, "x", ("output",), every=1))
    >>> sim.step(5)
    >>> sim["acc"].field("potential").tolist(), sim["acc"].output.tolist()
    ([1.0, 0.0, 3.0], [0.25, 0.0, 0.75])
    """
    _copy_other_fields(ctx, (ctx.index("potential"), ctx.index("output")))
    accumulate(ctx)


def accumulate(ctx) -> None:
    """One accumulator update into ``ctx.out``: H <- votes (``replace``) or
    (1 - decay) H + votes (``integrate``), then C(b) = H(b) / sum H (``normalise``).

    Shared by ``accumulator`` and the clocked ``frame_accumulator``.

    Examples
    --------
    One update by hand with ``decay: 0.5``: H = 0.5 * [4, 0, 0] + [0, 1, 1] = [2, 1, 1],
    then C = H / 4:

    >>> from netsim.builder.builder import build
    >>> from netsim.builder.context import UnitContext
    >>> from netsim.spec.network import network_from_data
    >>> axis = {"name": "b", "range": [0, 2], "bins": 3}
    >>> model = build(network_from_data({"name": "h", "populations": {
    ...     "x": {"kind": "value", "axis": axis, "fields": ["output"]},
    ...     "acc": {"kind": "value", "axis": axis, "sites": {"votes": {"function": "sum"}},
    ...             "unit": {"function": "accumulator", "decay": 0.5}}},
    ...     "links": {"xv": {"kind": "one_to_one", "from": "x", "to": "acc.votes"}}}))
    >>> model.populations["x"].state[0] = [0.0, 1.0, 1.0]
    >>> acc = model.populations["acc"]
    >>> acc.state[acc.index["potential"]] = [4.0, 0.0, 0.0]
    >>> accumulate(UnitContext(acc, np.random.default_rng(0), 0, set()))
    >>> acc.next[acc.index["potential"]].tolist(), acc.next[acc.index["output"]].tolist()
    ([2.0, 1.0, 1.0], [0.5, 0.25, 0.25])
    """
    p = ctx.params
    i_h, i_c = ctx.index("potential"), ctx.index("output")
    h = ctx.out[i_h]
    votes = ctx.total_input()
    if p["mode"] == "replace":
        h[...] = votes
    else:
        np.multiply(ctx.prev[i_h], 1.0 - p["decay"], out=h)
        h += votes
    total = float(h.sum()) if p["normalise"] else 0.0
    if not p["normalise"]:
        ctx.out[i_c] = h
    elif total != 0.0:
        np.divide(h, total, out=ctx.out[i_c])
    else:
        ctx.out[i_c] = 0.0
