"""Feldman-Ballard unit functions: p_unit, threshold, winner_take_all."""

from __future__ import annotations

import numpy as np
import scipy.ndimage as ndi

from netsim.registry import unit_function
from netsim.spec.schema import Scalar


@unit_function(
    "p_unit",
    fields=("potential", "output"),
    params={
        "beta": Scalar("float", default=1.0, doc="Gain on the summed input."),
        "decay": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                        doc="Fraction of the potential lost each step."),
        "min": Scalar("float", default=0.0, doc="Lowest output."),
        "max": Scalar("float", default=1.0, doc="Highest output."),
    },
)
def p_unit(ctx):
    """Feldman & Ballard's P-unit: p <- (1 - decay) p + beta * sum_i w_i x_i; v = clip(p).

    The input is the sum over every site of the first field it reads.

    Example (YAML): ``unit: {function: p_unit, beta: 0.5, decay: 0.1}``

    Examples
    --------
    With beta = 0.5 and decay = 0.5 the potential is 0.5 x after one step and
    0.5 (0.5 x) + 0.5 x = 0.75 x after two; the output is it clipped to [0, 1]:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> axis = {"name": "a", "range": [0, 4], "bins": 5}
    >>> model = build(network_from_data({"name": "p", "populations": {
    ...     "x": {"kind": "value", "axis": axis, "fields": ["output"]},
    ...     "p": {"kind": "value", "axis": axis, "sites": {"input": {}},
    ...           "unit": {"function": "p_unit", "beta": 0.5, "decay": 0.5}}},
    ...     "links": {"xp": {"kind": "one_to_one", "from": "x", "to": "p.input"}}}))
    >>> model.populations["x"].state[0] = [-1.0, 0.2, 0.5, 1.0, 4.0]
    >>> sim = Simulator(model)
    >>> sim.step(2)
    >>> np.round(sim["p"].field("potential"), 4).tolist()
    [-0.75, 0.15, 0.375, 0.75, 3.0]
    >>> np.round(sim["p"].output, 4).tolist()
    [0.0, 0.15, 0.375, 0.75, 1.0]
    """
    p = ctx.params
    i_p, i_o = ctx.index("potential"), ctx.index("output")
    pot = ctx.out[i_p]
    np.multiply(ctx.prev[i_p], 1.0 - p["decay"], out=pot)
    pot += p["beta"] * ctx.total_input()
    np.clip(pot, p["min"], p["max"], out=ctx.out[i_o])
    _copy_other_fields(ctx, (i_p, i_o))


@unit_function(
    "threshold",
    fields=("potential", "output"),
    params={
        "theta": Scalar("float", default=0.5, doc="Output is high where the input >= theta."),
        "high": Scalar("float", default=1.0, doc="Output above threshold."),
        "low": Scalar("float", default=0.0, doc="Output below threshold."),
    },
    stateless=True,
    pure=True,
)
def threshold(ctx):
    """Potential = summed input; output = high where potential >= theta, else low.

    Example (YAML): ``unit: {function: threshold, theta: 0.2}``

    Examples
    --------
    The potential is the input; the output is high from theta = 0.5 up (0.5 included):

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> axis = {"name": "a", "range": [0, 4], "bins": 5}
    >>> model = build(network_from_data({"name": "t", "populations": {
    ...     "x": {"kind": "value", "axis": axis, "fields": ["output"]},
    ...     "t": {"kind": "value", "axis": axis, "sites": {"input": {}},
    ...           "unit": {"function": "threshold", "theta": 0.5, "low": -1.0}}},
    ...     "links": {"xt": {"kind": "one_to_one", "from": "x", "to": "t.input"}}}))
    >>> model.populations["x"].state[0] = [-1.0, 0.2, 0.5, 0.7, 3.0]
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> sim["t"].field("potential").tolist()
    [-1.0, 0.2, 0.5, 0.7, 3.0]
    >>> sim["t"].output.tolist()
    [-1.0, -1.0, 1.0, 1.0, 1.0]
    """
    p = ctx.params
    i_p, i_o = ctx.index("potential"), ctx.index("output")
    ctx.out[i_p] = ctx.total_input()
    ctx.out[i_o] = np.where(ctx.out[i_p] >= p["theta"], p["high"], p["low"])
    _copy_other_fields(ctx, (i_p, i_o))


@unit_function(
    "winner_take_all",
    fields=("output",),
    params={
        "radius": Scalar("int", default=1, minimum=1,
                         doc="Neighbourhood half-width in bins (a (2r+1)^d box)."),
    },
    # Competing on its input, the output is a function of the site's values (the other
    # fields are carried over): the engine need not evaluate it while they keep their
    # bits.  Competing on its own output it is not.
    pure=lambda params, sites: "input" in sites,
)
def winner_take_all(ctx):
    """Feldman-Ballard winner-take-all: a unit keeps its output only while no competitor
    in its neighbourhood is higher.

    With an ``input`` site the competition runs on the input (local maxima of the input
    appear one step later); without one the population competes on its own previous
    output.  Ties all keep their output.  Units beyond the edge are not competitors.

    Example (YAML): ``unit: {function: winner_take_all, radius: 2}`` with
    ``sites: {input: {function: sum}}``

    Examples
    --------
    Without an input site, eight units competing on their own output with radius 1: the
    local maxima (the tied 3s, 5 and 4.5) keep their values, every other unit drops to 0
    and the state stays there:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "w", "populations": {"w": {
    ...     "kind": "value", "axis": {"name": "a", "range": [0, 7], "bins": 8},
    ...     "fields": ["output"], "unit": {"function": "winner_take_all", "radius": 1}}}}))
    >>> model.populations["w"].state[0] = [1, 3, 3, 0, 5, 4, 4.5, 1]
    >>> sim = Simulator(model)
    >>> sim.step(3)
    >>> sim["w"].output.tolist()
    [0.0, 3.0, 3.0, 0.0, 5.0, 0.0, 4.5, 0.0]
    """
    i_o = ctx.index("output")
    x = ctx.site("input")[0] if "input" in ctx.pop.sites else ctx.prev[i_o]
    size = 2 * int(ctx.params["radius"]) + 1
    nbr = ndi.maximum_filter(x, size=size, mode="constant", cval=-np.inf)
    ctx.out[i_o] = np.where(x >= nbr, x, 0.0)
    _copy_other_fields(ctx, (i_o,))


def _copy_other_fields(ctx, written) -> None:
    # The contract is that a unit function writes every field of `out`; fields this
    # function does not own keep their previous values.
    for i in range(ctx.prev.shape[0]):
        if i not in written:
            ctx.out[i] = ctx.prev[i]


@unit_function("norm", fields=("output",), sites=("input",), stateless=True)
def norm(ctx):
    """Output = the Euclidean norm of the fields its ``input`` site reads, per unit, e.g.
    the speed |(u, v)| of a flow vector: the marks of a mask that silences slow vectors.

    Example (YAML)::

        speed: {kind: retinotopic, fields: [output], unit: {function: norm},
                sites: {input: {function: sum}}}
        speed_in: {kind: one_to_one, from: flow, fields: [u, v], to: speed.input}

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "n", "retina": [1, 2], "populations": {
    ...     "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "speed": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "norm"},
    ...               "sites": {"input": {"function": "sum"}}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "flow", "to": "speed.input",
    ...                      "fields": ["u", "v"]}}}))
    >>> model.populations["flow"].state[:, 0] = [[3.0, 0.0], [4.0, -2.0]]
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> sim["speed"].output.tolist()
    [[5.0, 2.0]]
    """
    x = ctx.site("input")
    ctx.out[ctx.index("output")] = np.sqrt(np.sum(np.square(x), axis=0))
