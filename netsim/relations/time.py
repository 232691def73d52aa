"""Time to adjacency (Section 3): every flow vector's d / |v| given the focus of expansion."""

from __future__ import annotations

import numpy as np

from netsim.relations import Sources, Space, Votes, relation
from netsim.relations.lines import MIN_SPEED, ORIGIN
from netsim.spec.schema import List, Scalar


@relation("time_to_adjacency", inputs=("u", "v"), readouts=None, params={
    "origin": ORIGIN,
    "foe_scale": Scalar("float", default=1.0, exclusive_minimum=0.0,
                        doc="The FOE in pixels is origin + foe_scale * readout value: 1 for "
                            "a readout in pixels (parametrisation: foe), 2 for the paper's "
                            "(a, b)."),
    "min_speed": MIN_SPEED,
    "centre": List(Scalar("str"), default=[], max_items=1,
                   doc="Coarse-to-fine: vote for t - t* around this readout's time (the "
                       "paper's rescaling around a maximum); empty: t itself."),
})
def time_to_adjacency(src: Sources, space: Space, params: dict) -> Votes:
    """<(FOE_x, FOE_y, x, y, u, v), (t), t = d / |v|>, d the image distance to the FOE.

    A decomposed transform (Section 4): the FOE is the winning value of a readout family
    (b1*), the source values are the flow vectors.  For the approach to a fronto-parallel
    plane every vector predicts the same time, so the votes pile up in one bin.  With
    the flow as a displacement per frame, t is in frames: for a camera approaching a
    point at depth Z by T_z per frame, d / |flow| = (Z - T_z) / T_z, the number of frames
    from the second frame of the pair until contact.  No votes while the readout has no
    peak.  The first readout the link names is the FOE; with ``centre: [tta_coarse_star]``
    the votes are offsets ``t - t*`` from that readout's time, into a finer space.

    Example network: ``networks/time_to_adjacency.yaml``.

    Examples
    --------
    With the FOE read out at the origin, flow vectors at distances 5 and 10 with speeds 1
    and 2 both predict t = 5 frames:

    >>> from netsim.relations import Axis, ReadoutValue, Sources, Space
    >>> foe = ReadoutValue(("x_F", "y_F"), np.array([[0.0, 0.0]]), np.ones(1),
    ...                    np.zeros((1, 2), int))
    >>> src = Sources((np.array([0.6, 1.2]), np.array([0.8, 1.6])),  # (u, v)
    ...               (np.array([3.0, 6.0]), np.array([4.0, 8.0])),  # (x, y)
    ...               np.ones(2), np.arange(2), readouts={"foe": foe})
    >>> space = Space((Axis("t", 0.0, 10.0, 11),))
    >>> params = {"origin": [0.0, 0.0], "foe_scale": 1.0, "min_speed": 1e-9}
    >>> np.round(time_to_adjacency(src, space, params).points[0], 4).tolist()
    [[5.0], [5.0]]

    While the readout has no peak there are no votes (NaN points):

    >>> src.readouts = {"foe": ReadoutValue(("x_F", "y_F"), np.zeros((0, 2)), np.zeros(0),
    ...                                     np.zeros((0, 2), int))}
    >>> time_to_adjacency(src, space, params).points[0].tolist()
    [[nan], [nan]]
    """
    foe = src.readout(0).best
    n = src.n
    if foe is None:
        return Votes((np.full((n, 1), np.nan),))
    x0, y0 = params["origin"]
    fx = x0 + params["foe_scale"] * foe[0]
    fy = y0 + params["foe_scale"] * foe[1]
    u, v = src.values[0], src.values[1]
    speed = np.hypot(u, v)
    d = np.hypot(src.coords[0] - fx, src.coords[1] - fy)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(speed > params["min_speed"], d / speed, np.nan)
    if params.get("centre"):
        coarse = src.readouts.get(params["centre"][0])
        t = t - coarse.best[0] if coarse is not None and coarse.found else np.full(n, np.nan)
    return Votes((t[:, None],), distinct=True)
