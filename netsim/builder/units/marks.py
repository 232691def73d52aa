"""Unit functions over mark maps: where a segmentation changes.

``boundary_marks`` marks the records within a few pixels of a change of label in its
``labels`` site: the two sides of every cut the smoothing mask makes.  In the combined
network (``networks/combined_fill.yaml``) a mask reads it and disables those records'
brightness constraint, so that their flow is filled in by the smoothing from their own
side of the cut (beyond the paper, docs/combined.md "Filling in at the cut").
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from netsim.registry import unit_function
from netsim.spec.schema import Scalar


def label_boundary(labels: np.ndarray, reach: int) -> np.ndarray:
    """The pixels within ``reach`` px (chessboard) of a pixel whose neighbour along an
    axis has another label: ``reach`` 1 is the pixels on either side of every change, each
    more adds a ring (``scipy.ndimage.binary_dilation`` with a 3 x 3 square).  NaN labels
    count as equal to each other (no change).  ``reach`` 0: nothing.  Any number of
    dimensions (the band :func:`netsim.paper.combined.boundary_band` scores is this).

    Examples
    --------
    >>> lab = np.zeros((5, 7))
    >>> lab[1:4, 1:3] = 1.0
    >>> label_boundary(lab, 1).astype(int)
    array([[0, 1, 1, 0, 0, 0, 0],
           [1, 1, 1, 1, 0, 0, 0],
           [1, 1, 1, 1, 0, 0, 0],
           [1, 1, 1, 1, 0, 0, 0],
           [0, 1, 1, 0, 0, 0, 0]])
    >>> int(label_boundary(lab, 2).sum()), int(label_boundary(np.ones((5, 7)), 2).sum())
    (25, 0)
    """
    lab = np.asarray(labels)
    out = np.zeros(lab.shape, bool)
    if reach <= 0:
        return out
    nan = np.isnan(lab) if lab.dtype.kind == "f" else None
    for axis in range(lab.ndim):
        lo = [slice(None)] * lab.ndim
        hi = [slice(None)] * lab.ndim
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        lo, hi = tuple(lo), tuple(hi)
        with np.errstate(invalid="ignore"):
            d = lab[hi] != lab[lo]
        if nan is not None:
            d &= ~(nan[hi] & nan[lo])
        out[lo] |= d
        out[hi] |= d
    if reach > 1 and out.any():
        out = ndimage.binary_dilation(out, structure=np.ones((3,) * lab.ndim, bool),
                                      iterations=reach - 1)
    return out


@unit_function(
    "boundary_marks",
    fields=("output",),
    sites=("labels",),
    params={
        "reach": Scalar("int", default=2, minimum=0,
                        doc="Pixels each side of a change of label that are marked (1: the "
                            "two pixels of every 4-neighbour link between two labels)."),
    },
    stateless=True,
    pure=True,
)
def boundary_marks(ctx):
    """``output`` is 1 within ``reach`` px of a change of the ``labels`` site's value
    (:func:`label_boundary`): the records at the cuts that recursive filtering makes
    (``rule: same`` on a segment's marks, ``rule: equal`` on several bodies' labels), and
    0 where the labels are one value everywhere (nothing cut, as with the feedback off).

    Example network: ``networks/combined_fill.yaml``.

    Examples
    --------
    A segment of two records in a row of six: the records at its two ends and their
    outer neighbours are at a change.

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "b", "retina": [1, 6], "populations": {
    ...     "seg": {"kind": "retinotopic", "fields": ["output"]},
    ...     "edge": {"kind": "retinotopic", "fields": ["output"],
    ...              "unit": {"function": "boundary_marks", "reach": 1},
    ...              "sites": {"labels": {}}}},
    ...     "links": {"a": {"kind": "one_to_one", "from": "seg", "to": "edge.labels"}}}))
    >>> model.populations["seg"].state[0] = [[0.0, 0.0, 1.0, 1.0, 0.0, 0.0]]
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> sim["edge"].field("output")[0].tolist()
    [0.0, 1.0, 1.0, 1.0, 1.0, 0.0]
    """
    ctx.out[ctx.index("output")] = label_boundary(ctx.site("labels")[0],
                                                  int(ctx.params["reach"]))
