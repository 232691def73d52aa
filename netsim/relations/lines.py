"""Line relations: the Hough line transform and the focus of expansion (Section 3).

Angle convention (tested in ``tests/relations/test_foe.py``)
--------------------------------------------------
A line is ``(r, theta)`` with ``r = (x - x0) cos(theta) + (y - y0) sin(theta)``: (cos, sin)
of theta is the line's unit *normal* and r its signed distance from the origin
``(x0, y0)`` (pixel coordinates: x = column, y = row, the top-left pixel centre is (0, 0),
as in ``skimage.transform.hough_line``).  The paper writes ``tan(theta) = u/v`` for the
line along a flow vector (u, v); for (cos, sin) to be the normal the flow must be
perpendicular to it, ``u cos(theta) + v sin(theta) = 0``, i.e. ``tan(theta) = -u/v``:
this module uses ``theta = atan2(-u, v)``, folded (with r negated) into the half-open
period of the target's theta axis, ``[lo - step/2, lo - step/2 + pi)``, so a line has one
(r, theta) only.  The paper's choice is the same line set with theta measured from the
line's direction instead of its normal.

The r axis is a population's first axis and theta its second (the layout of
``hough_line``'s accumulator); the focus-of-expansion space has x-like first and y-like
second axes.
"""

from __future__ import annotations

import numpy as np

from netsim.relations import Axis, Outer, Sources, Space, Votes, relation
from netsim.spec.schema import List, Scalar

ORIGIN = List(Scalar("float"), default=[0.0, 0.0], min_items=2, max_items=2,
              doc="[x0, y0]: pixel position of the origin of r (default: the top-left pixel "
                  "centre, as skimage.transform.hough_line).")
MIN_SPEED = Scalar("float", default=1e-9, minimum=0.0,
                   doc="Flow vectors shorter than this (px/frame) have no direction and do "
                       "not vote.")


def fold_lines(theta: np.ndarray, r: np.ndarray, axis: Axis) -> tuple[np.ndarray, np.ndarray]:
    """Map ``(r, theta)`` onto the period of ``axis``: theta + k pi with r (-1)^k.

    When the axis spans a whole period (bins x step = pi) the period starts half a bin
    below its first centre, so every line lands in exactly one bin; otherwise it is
    ``[-pi/2, pi/2)`` and lines outside the axis are dropped by the family.

    Examples
    --------
    >>> ax = Axis("theta", -np.pi / 2, np.pi / 2 - np.pi / 4, 4)
    >>> t, r = fold_lines(np.array([np.pi / 2]), np.array([3.0]), ax)
    >>> float(t[0]), float(r[0])
    (-1.5707963267948966, -3.0)
    """
    if abs(axis.bins * axis.step - np.pi) < 1e-9:
        start = axis.lo - axis.step / 2
    else:
        start = -np.pi / 2
    k = np.floor((theta - start) / np.pi)
    return theta - k * np.pi, np.where(k % 2 == 0, r, -r)


@relation("line_through_point", params={
    "origin": ORIGIN,
    "sampling": Scalar("str", default="dense", choices=("dense", "bins"),
                       doc="dense: theta sampled so that consecutive samples move r by at "
                           "most one bin (no bin skipped); bins: one sample per theta bin "
                           "centre, as skimage.transform.hough_line."),
})
def line_through_point(src: Sources, space: Space, params: dict) -> Votes:
    """Every line through a point: <(x, y), (r, theta), r = x cos(theta) + y sin(theta)>.

    The classical Hough transform the paper's constraint transforms generalise (Section 2,
    "Hough Methodology"; the r-theta line space of Section 3).  Each source (an edge pixel)
    votes along its sinusoid r(theta).  With ``sampling: bins``, ``delta: 0.5`` and
    ``rounding: half_away`` on axes laid out as ``hough_line``'s (r centres
    -D..D in steps of 1, D = ceil(hypot(H, W)); its theta samples) the accumulator is
    identical to ``skimage.transform.hough_line`` (``tests/relations/test_hough_line.py``).

    Example network: ``networks/line_hough.yaml``.

    Examples
    --------
    The point (x, y) = (1, 0) votes r = cos(theta) at every theta bin centre:

    >>> space = Space((Axis("r", -2.0, 2.0, 5), Axis("theta", -np.pi / 2, np.pi / 4, 4)))
    >>> src = Sources((), (np.array([1.0]), np.array([0.0])), np.ones(1), np.arange(1))
    >>> votes = line_through_point(src, space, {"origin": [0.0, 0.0], "sampling": "bins"})
    >>> np.round(np.asarray(votes.points[0]), 4).tolist(), votes.points[1].shape
    ([[0.0, 0.7071, 1.0, 0.7071]], (1, 4))

    ``sampling: dense`` samples theta finer for a point far from the origin, so that its
    sinusoid moves r by at most one bin per sample (here 8 samples per theta bin):

    >>> far = Sources((), (np.array([10.0]), np.array([0.0])), np.ones(1), np.arange(1))
    >>> line_through_point(far, space, {"origin": [0.0, 0.0], "sampling": "dense"}).points[1].shape
    (1, 32)
    """
    r_axis, t_axis = space.axes[0], space.axes[1]
    x0, y0 = params["origin"]
    x = src.coords[0] - x0
    y = src.coords[1] - y0
    theta = t_axis.centres
    if params["sampling"] == "dense" and src.n:
        # The largest radius of all voting sources, not of the family's chunk: the
        # sampling (so the votes) must not depend on the chunking.
        whole, _ = src.everyone()
        xa, ya = whole.coords[0] - x0, whole.coords[1] - y0
        radius = float(np.sqrt(np.max(xa * xa + ya * ya)))
        over = max(1, int(np.ceil(radius * t_axis.step / r_axis.step)))
        if over > 1:
            theta = t_axis.lo + t_axis.step * (np.arange(t_axis.bins * over) / over
                                               - (over - 1) / (2 * over))
    # r[i, k] = x_i cos(theta_k) + y_i sin(theta_k), never held as an (N, K) array by
    # the compiled kernels (the products and their sum as hough_line forms them).
    r = Outer([(x, np.cos(theta)), (y, np.sin(theta))])
    dense = theta.size != t_axis.bins
    return Votes((r, theta[None, :]), spread=(True, False), distinct=not dense,
                 finite=True)


def _line_points(nx: np.ndarray, ny: np.ndarray, c: np.ndarray, space: Space) -> list[Votes]:
    """Points of the lines ``nx X + ny Y = c`` (one per source) in a 2-d space (X, Y).

    Each line is sampled at every bin centre of the axis along which it is steeper in
    bins (so it moves at most one bin per sample along the other) and solved for the
    other coordinate; only the solved coordinate is spread by delta.  Two groups of
    votes: lines enumerated along X and lines enumerated along Y.
    """
    ax, ay = space.axes[0], space.axes[1]
    with np.errstate(invalid="ignore"):
        by_x = np.abs(nx) * ax.step <= np.abs(ny) * ay.step  # |dY/dX| <= 1 bin per bin
        by_y = ~by_x & np.isfinite(nx) & np.isfinite(ny)
    rx, ry = np.flatnonzero(by_x), np.flatnonzero(by_y)
    # Solved coordinates Y = c/ny - (nx/ny) X and X = c/nx - (ny/nx) Y.
    with np.errstate(divide="ignore", invalid="ignore"):
        return _line_votes(rx, c[rx] / ny[rx], -nx[rx] / ny[rx],
                           ry, c[ry] / nx[ry], -ny[ry] / nx[ry], space)


def _line_votes(rx: np.ndarray, a0x: np.ndarray, a1x: np.ndarray, ry: np.ndarray,
                a0y: np.ndarray, a1y: np.ndarray, space: Space) -> list[Votes]:
    """:func:`_line_points`' two groups from their terms: the rows ``rx`` sampled at
    every X bin centre with ``Y = a0x + a1x X``, the rows ``ry`` at every Y bin centre
    with ``X = a0y + a1y Y``, as lazy sums of outer products (per source, per bin
    centre); only the solved coordinate is spread by delta."""
    xs, ys = space.axes[0].centres, space.axes[1].centres
    y_solved = Outer([(a0x, np.ones(xs.size)), (a1x, xs)])
    x_solved = Outer([(a0y, np.ones(ys.size)), (a1y, ys)])
    return [Votes((xs[None, :], y_solved), spread=(False, True), distinct=True, rows=rx),
            Votes((x_solved, ys[None, :]), spread=(True, False), distinct=True, rows=ry)]


@relation("flow_line", inputs=("u", "v"), params={"origin": ORIGIN, "min_speed": MIN_SPEED})
def flow_line(src: Sources, space: Space, params: dict) -> Votes:
    """Level 1 of the focus of expansion (Section 3): a flow vector to its line.

    <(x, y, u, v), (r, theta), theta = atan2(-u, v); r = x cos(theta) + y sin(theta)>:
    the line through (x, y) along (u, v), one point of (r, theta) space per vector.  The
    paper's tan(theta) = u/v is corrected to tan(theta) = -u/v so that (cos, sin) of theta
    is the line's normal (module docstring).  Radial flow from a focus of expansion F puts
    these points on a circle through the origin with diameter OF (Figure 4b).  When the
    theta axis spans a whole period, a vote widened by delta past one end of it continues
    at the other with r negated (the same line).

    Example network: ``networks/foe.yaml``.

    Examples
    --------
    The four flow vectors of column x = 2, all pointing down, lie on the line x = 2,
    (r, theta) = (2, 0): their votes meet in one bin.

    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> spec = network_from_data({"name": "lines", "retina": [4, 4], "populations": {
    ...     "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "lines": {"kind": "parameter", "axes": [
    ...         {"name": "r", "range": [-4, 4], "bins": 9},
    ...         {"name": "theta", "range": [-np.pi / 2, np.pi / 4], "bins": 4}],
    ...         "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
    ...     "links": {"votes": {"kind": "constraint", "from": "flow", "fields": ["u", "v"],
    ...                         "to": "lines.votes", "relation": "flow_line"}}})
    >>> model = build(spec, kernels="numpy")
    >>> flow = model.populations["flow"]
    >>> flow.state[flow.index["v"], :, 2] = 1.0  # (u, v) = (0, 1) in column x = 2
    >>> H = model.links["votes"].votes()
    >>> r, theta = model.populations["lines"].axis_centres()
    >>> i, j = np.unravel_index(np.argmax(H), H.shape)
    >>> float(r[i]), float(theta[j]), float(H[i, j])
    (2.0, 0.0, 4.0)
    """
    t_axis = space.axes[1]
    x0, y0 = params["origin"]
    u, v = src.values[0], src.values[1]
    ok = np.hypot(u, v) > params["min_speed"]
    theta = np.arctan2(-u, v)
    r = (src.coords[0] - x0) * np.cos(theta) + (src.coords[1] - y0) * np.sin(theta)
    theta, r = fold_lines(theta, r, t_axis)
    r = np.where(ok, r, np.nan)
    if abs(t_axis.bins * t_axis.step - np.pi) < 1e-9:
        # A whole period: delta may widen a vote past either end of theta, where the same
        # line is (-r, theta -+ pi), so the vote is cast there too (the family drops what
        # falls outside the axes).  The copies are pi apart: distinct unless delta spans
        # half the theta bins.
        return Votes((np.stack([r, -r, -r], axis=1),
                      np.stack([theta, theta + np.pi, theta - np.pi], axis=1)),
                     distinct=True)
    return Votes((r[:, None], theta[:, None]), distinct=True)


PARAMETRISATION = Scalar(
    "str", default="foe", choices=("foe", "ab"),
    doc="foe: the axes are the focus of expansion's pixel position (x_F, y_F) = (x0 + 2a, "
        "y0 + 2b); ab: the paper's (a, b) of r/2 = a cos(theta) + b sin(theta).")


@relation("foe_from_lines", params={"origin": ORIGIN, "parametrisation": PARAMETRISATION})
def foe_from_lines(src: Sources, space: Space, params: dict) -> Votes:
    """Level 2 of the focus of expansion (Section 3): a line to every FOE on it.

    <(r, theta), (a, b), r/2 = a cos(theta) + b sin(theta)>: lines through the focus of
    expansion (2a, 2b) have the feet of their normals on the circle with diameter from the
    origin to it, so each (r, theta) unit votes along a line in (a, b) space and the
    lines meet at the FOE.  ``parametrisation: foe`` (default) uses axes in pixels,
    (x_F, y_F) = origin + (2a, 2b), i.e. (x_F - x0) cos(theta) + (y_F - y0) sin(theta) = r.
    The source is a parameter population with axes (r, theta) (the level-1 accumulator
    or its winner-take-all peaks); its ``origin`` must be level 1's.

    Example network: ``networks/foe.yaml``.

    Examples
    --------
    Two active line units, x = 2 ((r, theta) = (2, 0)) and y = 1 ((-1, -pi/2)), vote
    along their lines in (x_F, y_F) space (rows x_F, columns y_F), which cross at the
    focus of expansion (2, 1):

    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> spec = network_from_data({"name": "foe", "populations": {
    ...     "lines": {"kind": "parameter", "fields": ["output"], "axes": [
    ...         {"name": "r", "range": [-4, 4], "bins": 9},
    ...         {"name": "theta", "range": [-np.pi / 2, np.pi / 4], "bins": 4}]},
    ...     "foe": {"kind": "parameter", "axes": [
    ...         {"name": "x_F", "range": [0, 3], "bins": 4},
    ...         {"name": "y_F", "range": [0, 3], "bins": 4}],
    ...         "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
    ...     "links": {"votes": {"kind": "constraint", "from": "lines", "to": "foe.votes",
    ...                         "relation": "foe_from_lines", "weight": "output"}}})
    >>> model = build(spec, kernels="numpy")
    >>> lines = model.populations["lines"]
    >>> lines.state[0][6, 2] = lines.state[0][3, 0] = 1.0  # r bins 2, -1; theta bins 0, -pi/2
    >>> model.links["votes"].votes().astype(int).tolist()
    [[0, 1, 0, 0], [0, 1, 0, 0], [1, 2, 1, 1], [0, 1, 0, 0]]
    """
    x0, y0 = params["origin"]
    r, theta = src.coords[0], src.coords[1]
    nx, ny = np.cos(theta), np.sin(theta)
    if params["parametrisation"] == "ab":
        c = r / 2.0
    else:
        c = r + x0 * nx + y0 * ny
    return _line_points(nx, ny, c, space)


CENTRE = List(Scalar("str"), default=[], max_items=1,
              doc="Coarse-to-fine: vote into offsets (d_x, d_y) around this readout's FOE "
                  "(the paper's rescaling around a maximum); empty: absolute positions.")


@relation("foe_from_flow", inputs=("u", "v"), readouts=None,
          params={"min_speed": MIN_SPEED, "centre": CENTRE})
def foe_from_flow(src: Sources, space: Space, params: dict) -> Votes:
    """The focus of expansion in one transform: a flow vector to every FOE on its line.

    <(x, y, u, v), (x_F, y_F), (x_F - x) v - (y_F - y) u = 0>: under pure translation the
    FOE lies on the line through (x, y) along (u, v) (Section 3's two levels composed).
    Axes in pixels, x-like first.  With ``centre: [readout]`` the axes are offsets
    ``(x_F - c_x, y_F - c_y)`` around that readout's FOE ``c``: a finer space re-centred
    on a coarse winner, so an image of any size gets sub-pixel FOEs from a coarse space
    sized to it (``networks/foe.yaml``); no readout yet, no vote.

    Example network: ``networks/foe_direct.yaml``.

    Examples
    --------
    Radial flow from (x, y) = (2, 1) on a 4 x 4 retina: the lines of the 15 moving
    vectors all pass through the FOE bin (rows x_F, columns y_F).

    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> spec = network_from_data({"name": "foe", "retina": [4, 4], "populations": {
    ...     "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "foe": {"kind": "parameter", "axes": [
    ...         {"name": "x_F", "range": [0, 3], "bins": 4},
    ...         {"name": "y_F", "range": [0, 3], "bins": 4}],
    ...         "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
    ...     "links": {"votes": {"kind": "constraint", "from": "flow", "fields": ["u", "v"],
    ...                         "to": "foe.votes", "relation": "foe_from_flow"}}})
    >>> model = build(spec, kernels="numpy")
    >>> flow = model.populations["flow"]
    >>> rows, cols = np.indices((4, 4))
    >>> flow.state[flow.index["u"]], flow.state[flow.index["v"]] = cols - 2.0, rows - 1.0
    >>> model.links["votes"].votes().astype(int)
    array([[ 1,  3,  1,  3],
           [ 2,  4,  4,  1],
           [ 4, 15,  4,  3],
           [ 4,  4,  4,  1]])
    """
    u, v = src.values[0], src.values[1]
    speed = np.hypot(u, v)
    ok = speed > params["min_speed"]
    with np.errstate(divide="ignore", invalid="ignore"):
        nx = np.where(ok, -v / speed, np.nan)
        ny = np.where(ok, u / speed, np.nan)
    c = nx * src.coords[0] + ny * src.coords[1]
    if params["centre"]:
        r = src.readouts.get(params["centre"][0])
        if r is None or not r.found:
            c = np.full_like(c, np.nan)
        else:
            c = c - nx * r.best[0] - ny * r.best[1]
    return _line_points(nx, ny, c, space)
