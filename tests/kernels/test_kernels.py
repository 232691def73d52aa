"""The compiled kernels give the numpy reference's numbers, bit for bit.

:mod:`netsim.kernels` promises that the choice of kernels never changes what a step
computes.  Here the constraint family's two paths (``kernels="numpy"``: quantise and
``numpy.bincount``; ``kernels="numba"``: the kernels :mod:`netsim.kernels.scatter`
generates per :class:`~netsim.kernels.scatter.Layout`) are compared on

* random votes drawn by hypothesis (every layout a relation can return: full arrays,
  rows, columns, scalars, lazy ``Outer`` sums; ties, points outside the axes, NaN and
  infinities, spread flags, weights, repeated bins, groups of sources, chunks);
* every shipped network with a constraint link, run from the shipped configs;
* ``skimage.transform.hough_line``;

and the choice itself (``netsim.kernels.resolve``, ``run.kernels`` on the command line)
is checked.  Comparisons are of the bytes (so -0.0 and +0.0 differ), never to a
tolerance.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
import pytest
from conftest import ROOT, line_network
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from netsim.builder.builder import build
from netsim.errors import NetsimError
from netsim.relations import Axis, Outer, Votes, relation
from netsim.spec.network import network_from_data

needs_numba = pytest.mark.skipif(
    not __import__("netsim.kernels", fromlist=["numba_available"]).numba_available(),
    reason="numba is not installed (pip install 'netsim[fast]')")


def assert_bits_equal(a: np.ndarray, b: np.ndarray, what: str = "") -> None:
    """Same shape, dtype and bytes (NaN payloads and the sign of zero included)."""
    a, b = np.asarray(a), np.asarray(b)
    np.testing.assert_array_equal(a, b, err_msg=what)
    assert a.shape == b.shape and a.dtype == b.dtype, what
    assert a.tobytes() == b.tobytes(), f"{what}: equal values, different bits (-0.0?)"


# ------------------------------------------------------------ random votes (hypothesis)
#
# A scenario is everything the test relation returns, drawn for all N source units of a
# (1, N) retina: per-source arrays have N rows and the relation takes the rows of the
# sources it is called with (src.index), so chunks and groups see consistent data.


def anchor(ax: Axis) -> tuple[int, float]:
    """The centre nearest 0: points are laid out in bins around it."""
    i0 = int(np.argmin(np.abs(ax.centres)))
    return i0, float(ax.centres[i0])


def axis(lo: float, hi: float, bins: int) -> Axis:
    return Axis("a", float(lo), float(hi), int(bins))


@dataclass
class Arr:
    """A per-axis array: ``kind`` full (N, K), row (1, K), col (N, 1), scalar (1, 1),
    vec (K,) or zero-d (); ``data`` holds N rows where the kind has a source dimension."""

    kind: str
    data: np.ndarray

    def take(self, idx: np.ndarray) -> np.ndarray:
        return self.data[idx] if self.kind in ("full", "col") else self.data


@dataclass
class OuterSpec:
    terms: list  # [(a (N,), b (K,))]

    def take(self, idx: np.ndarray) -> Outer:
        return Outer([(a[idx], b) for a, b in self.terms])


@dataclass
class Group:
    points: list  # Arr | OuterSpec per axis
    spread: tuple | None  # per axis: bool or Arr of bools
    weight: Arr | None
    distinct: bool
    finite: bool
    by_rows: bool  # rows = the sources labelled with this group

    def votes(self, idx: np.ndarray, rows) -> Votes:
        spread = None if self.spread is None else tuple(
            s if isinstance(s, bool) else s.take(idx) for s in self.spread)
        return Votes(tuple(p.take(idx) for p in self.points), spread,
                     None if self.weight is None else self.weight.take(idx),
                     self.distinct, self.finite, rows)


@dataclass
class Scenario:
    axes: list
    n: int
    w: np.ndarray  # the source field 'w' (N,)
    labels: np.ndarray  # group of each source, for groups with by_rows
    groups: list
    as_list: bool
    link: dict
    dtype: str

    def network(self) -> dict:
        return {"name": "kernels_random", "dtype": self.dtype, "retina": [1, self.n],
                "populations": {
                    "src": {"kind": "retinotopic", "fields": ["value", "w"]},
                    "space": {"kind": "parameter", "axes": [
                        {"name": f"a{d}", "range": [a.lo, a.hi], "bins": a.bins}
                        for d, a in enumerate(self.axes)],
                        "unit": {"function": "accumulator", "normalise": False},
                        "sites": {"votes": {"function": "sum"}}}},
                "links": {"votes": {"kind": "constraint", "from": "src", "to": "space.votes",
                                    "relation": "_test_kernels_random", **self.link}}}


_CURRENT: dict = {}


@relation("_test_kernels_random", inputs=("value",))
def _random_relation(src, space, params):
    """Returns the votes of the current scenario for the sources ``src``."""
    sc: Scenario = _CURRENT["scenario"]
    out = []
    for g_id, g in enumerate(sc.groups):
        if g.by_rows:
            rows = np.flatnonzero(sc.labels[src.index] == g_id)
            out.append(g.votes(src.index[rows], rows))
        else:
            out.append(g.votes(src.index, None))
    return out if sc.as_list else out[0]


BIG = (1e20, -1e20, 1e300, -1e300)  # beyond int64 once quantised
NONFINITE = (np.nan, np.inf, -np.inf)
OFFSETS = (0.0, 0.5, -0.5, 0.25, -0.75, 0.49999999999999994, 1e-9)  # in bins; ties at +-0.5


@st.composite
def axis_specs(draw) -> Axis:
    kind = draw(st.sampled_from(["unit", "dyadic", "odd", "symmetric", "ulp", "single"]))
    if kind == "unit":  # step exactly 1, anchor at 0 when the range holds 0
        lo = draw(st.integers(-6, 0))
        bins = draw(st.integers(2, 12))
        return axis(float(lo), float(lo + bins - 1), bins)
    if kind == "dyadic":  # exact arithmetic: ties stay ties; anchor often not 0
        step = draw(st.sampled_from([0.5, 0.25, 2.0, 4.0]))
        lo = draw(st.integers(-8, 8)) * 0.25
        bins = draw(st.integers(2, 10))
        return axis(lo, lo + step * (bins - 1), bins)
    if kind == "odd":  # inexact steps and anchors
        step = draw(st.sampled_from([0.3, 0.7, 1.1, 0.1]))
        lo = draw(st.sampled_from([-2.05, 0.13, 1.5, -0.35, -1.0]))
        bins = draw(st.integers(2, 10))
        return axis(lo, lo + step * (bins - 1), bins)
    if kind == "symmetric":
        x = draw(st.sampled_from([1.0, 3.0, np.pi / 2, 10.0]))
        return axis(-x, x, draw(st.integers(2, 11)))
    if kind == "ulp":  # a step of one ulp of 1.0: the last bit of every point decides its bin
        bins = draw(st.integers(3, 12))
        return axis(1.0, 1.0 + (bins - 1) * 2.0 ** -52, bins)
    lo = draw(st.sampled_from([-1.0, 0.0, 0.3, 2.0]))
    return axis(lo, lo + draw(st.sampled_from([1.0, 0.5])), 1)


def axis_values(ax: Axis) -> list[float]:
    """Points around, on and between the axis's centres, and outside it."""
    i0, c0 = anchor(ax)
    return [c0 + ((j - i0) + off) * ax.step
            for j in range(-3, ax.bins + 3) for off in OFFSETS]


def _elements(draw, pool, shape):
    n = int(np.prod(shape))
    return np.array(draw(st.lists(st.sampled_from(pool), min_size=n, max_size=n)),
                    np.float64).reshape(shape)


ARR_SHAPES = {"full": lambda n, k: (n, k), "row": lambda n, k: (1, k),
              "col": lambda n, k: (n, 1), "scalar": lambda n, k: (1, 1),
              "vec": lambda n, k: (k,), "zero": lambda n, k: ()}


@st.composite
def point_specs(draw, ax: Axis, n: int, k: int, finite: bool, wild: bool):
    kind = draw(st.sampled_from(["full", "row", "col", "scalar", "vec", "zero", "outer"]))
    pool = axis_values(ax)
    if wild:
        pool = pool + list(BIG) + ([] if finite else list(NONFINITE) * 3)
    if kind != "outer":
        return Arr(kind, _elements(draw, pool, ARR_SHAPES[kind](n, k)))
    n_terms = draw(st.integers(1, 3))
    i0, c0 = anchor(ax)
    coef = [0.0, 1.0, -1.0, 0.5, 0.3, 1.0 + 2.0 ** -52, 1.0 - 2.0 ** -53, np.pi / 7]
    small = [0.0, 0.5 * ax.step, -0.25 * ax.step, ax.step / 3, 1e-17, -3e-17, 0.1, 0.7]
    if not finite:
        coef, small = coef + [np.nan, np.inf], small + [np.inf, -np.inf, np.nan]
    terms = [(_elements(draw, pool if not wild else axis_values(ax), (n,)),
              _elements(draw, [1.0, 1.0, 0.5, 2.0, -1.0, 1.0 + 2.0 ** -52], (k,)))]
    for _ in range(n_terms - 1):
        if draw(st.booleans()):
            a = _elements(draw, small, (n,))
        else:
            a = np.array(draw(st.lists(st.floats(-2, 2, allow_subnormal=False), min_size=n,
                                       max_size=n)), np.float64)
        terms.append((a, _elements(draw, coef, (k,))))
    return OuterSpec(terms)


@st.composite
def bool_specs(draw, n: int, k: int):
    kind = draw(st.sampled_from(["bool", "full", "row", "col", "scalar", "vec"]))
    if kind == "bool":
        return draw(st.booleans())
    shape = ARR_SHAPES[kind](n, k)
    size = int(np.prod(shape))
    return Arr(kind, np.array(draw(st.lists(st.booleans(), min_size=size, max_size=size)),
                              bool).reshape(shape))


WEIGHTS = [0.1, -0.7, 1.0 / 3.0, 2.5, 0.0, -0.0, 1.0, 1e-3, 3.0, -1.25]


@st.composite
def groups(draw, axes: list, n: int) -> Group:
    ndim = len(axes)
    distinct = draw(st.booleans())
    enum = draw(st.integers(0, ndim - 1)) if distinct else None
    if distinct:
        k = draw(st.integers(1, axes[enum].bins))
    else:
        k = draw(st.integers(1, 5))
    finite = draw(st.booleans())
    wild = draw(st.booleans())
    points = [draw(point_specs(ax, n, k, finite, wild)) for ax in axes]
    if distinct:
        # Axis ``enum`` enumerated bin by bin (distinct centres per source, not spread):
        # no two points of a source can share a bin, whatever the other axes do.
        centres = axes[enum].centres
        if draw(st.booleans()):
            sel = draw(st.permutations(range(axes[enum].bins)))[:k]
            points[enum] = Arr("row", centres[np.array(sel)][None, :])
        else:
            rows = [draw(st.permutations(range(axes[enum].bins)))[:k] for _ in range(n)]
            points[enum] = Arr("full", centres[np.array(rows)])
    # K as the points have it (columns and scalars alone have one sample per source)
    k = np.broadcast_shapes((n, 1), *(p.data.shape if isinstance(p, Arr) else (n, k)
                                      for p in points))[1]
    spread = tuple(draw(bool_specs(n, k)) for _ in axes) if draw(st.booleans()) else None
    if distinct:
        spread = list(spread or [True] * ndim)
        spread[enum] = False
        spread = tuple(spread)
    elif k > 1 and draw(st.booleans()):
        # Deliberately repeated points: sample k1 copies sample k0 on every axis (its
        # spread flags too; its weight need not, so which one counts is visible).
        k0, k1 = draw(st.permutations(range(k)))[:2]
        for p in points:
            if isinstance(p, OuterSpec):
                for _, b in p.terms:
                    b[k1] = b[k0]
            elif p.kind in ("full", "row", "vec"):
                p.data[..., k1] = p.data[..., k0]
        for s in spread or ():
            if isinstance(s, Arr) and s.kind in ("full", "row", "vec"):
                s.data[..., k1] = s.data[..., k0]
    weight = None
    if draw(st.booleans()):
        kind = draw(st.sampled_from(["full", "row", "col", "scalar", "vec", "zero"]))
        dtype = draw(st.sampled_from([np.float64, np.float32]))
        weight = Arr(kind, _elements(draw, WEIGHTS, ARR_SHAPES[kind](n, k)).astype(dtype))
    if finite:  # claimed only when true
        for p in points:
            arr = np.asarray(p.take(np.arange(n))) if isinstance(p, OuterSpec) else p.data
            finite = finite and bool(np.isfinite(arr).all())
    return Group(points, spread, weight, distinct, finite, draw(st.booleans()))


@st.composite
def scenarios(draw) -> Scenario:
    ndim = draw(st.integers(1, 3))
    axes = [draw(axis_specs()) for _ in range(ndim)]
    n = draw(st.integers(1, 8))
    n_groups = draw(st.integers(1, 3))
    gs = [draw(groups(axes, n)) for _ in range(n_groups)]
    labels = np.array(draw(st.lists(st.integers(0, n_groups - 1), min_size=n, max_size=n)))
    as_list = n_groups > 1 or draw(st.booleans())
    if not as_list:
        gs[0].by_rows = False
    w = np.array(draw(st.lists(st.sampled_from([1.0, 0.5, -1.5, 0.0, 0.1, 2.0, 1.0 / 3.0]),
                               min_size=n, max_size=n)))
    link = {"delta": draw(st.sampled_from([0.3, 0.5, 0.75, 1.0, 1.5, 2.2])),
            "rounding": draw(st.sampled_from(["half_away", "half_even"])),
            "weight": draw(st.sampled_from(["w", 1.0, 0.75, -2.0])),
            "min_weight": draw(st.sampled_from([0.0, 0.0, 0.2]))}
    if draw(st.booleans()):
        link["chunk"] = draw(st.integers(1, 30))
    return Scenario(axes, n, w, labels, gs, as_list, link,
                    draw(st.sampled_from(["float64", "float32"])))


def votes_of(sc: Scenario, kernels: str) -> tuple[np.ndarray, int]:
    _CURRENT["scenario"] = sc
    model = build(network_from_data(sc.network()), kernels=kernels)
    model.populations["src"].state[1] = sc.w.reshape(1, sc.n)
    fam = model.links["votes"]
    _CURRENT["family"] = fam
    with np.errstate(invalid="ignore", over="ignore"):  # casts of +-inf / 1e300 bins
        h = fam.votes()
    return h, fam.last_votes


def check_scenario(sc: Scenario) -> None:
    ref, n_ref = votes_of(sc, "numpy")
    fast, n_fast = votes_of(sc, "numba")
    assert_bits_equal(ref, fast, "votes")
    assert n_ref == n_fast, "last_votes"
    # A second call takes votes found lazy ones of weight 1 on the first in one chunk
    # (constraint._compiled_votes), the others chunked again: the same numbers.
    fam = _CURRENT["family"]
    with np.errstate(invalid="ignore", over="ignore"):
        again = fam.votes()
    assert_bits_equal(ref, again, "votes, second call")
    assert fam.last_votes == n_ref, "last_votes, second call"


HEALTH = [HealthCheck.too_slow, HealthCheck.data_too_large]


# Every new Layout costs about a second of numba compilation the first time (kept in the
# kernel cache afterwards): the default run draws a fixed set of scenarios, the slow one
# explores.
@needs_numba
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=HEALTH)
@given(scenarios())
def test_random_votes_are_bit_identical(sc):
    check_scenario(sc)


@pytest.mark.slow
@needs_numba
@settings(max_examples=600, deadline=None, suppress_health_check=HEALTH)
@given(scenarios())
def test_random_votes_are_bit_identical_explore(sc):
    check_scenario(sc)


@needs_numba
@pytest.mark.parametrize("chunk", [90, 1000])  # about 10 sources a chunk, or all
def test_votes_lazy_once_and_weighted_the_next_call_are_chunked_again(chunk):
    """A family whose votes were lazy ones of weight 1 takes the next call's in one
    chunk; when that call's are weighted (a weight field no longer all 1), it starts
    again with the reference's chunks: the numpy numbers on every call, in any order of
    the two."""
    rng = np.random.default_rng(5)
    n, k = 40, 9
    ax = [axis(-3.0, 3.0, 13), axis(-1.0, 1.0, 9)]
    b = np.linspace(-1.0, 1.0, k)
    group = Group(points=[OuterSpec([(rng.normal(size=n), np.ones(k)),
                                     (rng.normal(size=n), b)]),
                          Arr("row", b[None, :])],
                  spread=None, weight=None, distinct=True, finite=True, by_rows=False)
    # Weights whose sums round: a chunking other than the reference's changes bits.
    weights = [np.ones(n), rng.uniform(0.1, 3.0, n), np.ones(n)]

    def family(kernels):
        sc = Scenario(axes=ax, n=n, w=weights[0], labels=np.zeros(n, int), groups=[group],
                      as_list=False, link={"weight": "w", "chunk": chunk}, dtype="float64")
        _CURRENT["scenario"] = sc
        model = build(network_from_data(sc.network()), kernels=kernels)
        return model.populations["src"], model.links["votes"]

    (ref_src, ref), (fast_src, fast) = family("numpy"), family("numba")
    for w in weights:
        ref_src.state[1] = w.reshape(1, n)
        fast_src.state[1] = w.reshape(1, n)
        assert_bits_equal(ref.votes(), fast.votes(), "votes")
        assert ref.last_votes == fast.last_votes
        if chunk >= n * k:  # one chunk: lazy exactly when every weight is 1
            assert fast._lazy_votes == bool(np.all(w == 1.0))


@needs_numba
def test_float32_vote_weights_of_a_float32_network():
    """Minimal case found by the property test: a float32 network (so a weight field is
    float32) and a relation whose ``Votes.weight`` is float32.  The reference once
    multiplied the two in float32 (numpy keeps the dtype) and the kernel in float64; both
    now multiply in float64, where the votes are summed."""
    sc = Scenario(axes=[axis(0.0, 1.0, 2)], n=1, w=np.array([-1.5]), labels=np.zeros(1, int),
                  groups=[Group(points=[Arr("row", np.array([[0.0]]))], spread=None,
                                weight=Arr("zero", np.array(0.1, np.float32)), distinct=True,
                                finite=True, by_rows=False)],
                  as_list=False, link={"weight": "w"}, dtype="float32")
    check_scenario(sc)


@pytest.mark.parametrize("delta", [0.5, 1.5])
@pytest.mark.parametrize("finite", [True, False])
def test_sources_with_no_points(delta, finite):
    """A relation may return K = 0 points per source (an empty consistent set): no votes,
    on either path."""
    sc = Scenario(axes=[axis(0.0, 1.0, 2)], n=2, w=np.ones(2), labels=np.zeros(2, int),
                  groups=[Group(points=[Arr("row", np.zeros((1, 0)))], spread=None,
                                weight=None, distinct=False, finite=finite, by_rows=False)],
                  as_list=False, link={"delta": delta}, dtype="float64")
    ref, n_ref = votes_of(sc, "numpy")
    assert_bits_equal(ref, np.zeros(2), "votes")
    assert n_ref == 0
    if __import__("netsim.kernels", fromlist=["x"]).numba_available():
        check_scenario(sc)


# ------------------------------------------------------------------------ Outer (numpy)


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=64)


@st.composite
def outer_terms(draw):
    n, k, t = draw(st.integers(1, 6)), draw(st.integers(1, 6)), draw(st.integers(1, 3))
    vals = st.one_of(st.floats(-1e3, 1e3), finite_or_not)
    return [(np.array(draw(st.lists(vals, min_size=n, max_size=n)), np.float64),
             np.array(draw(st.lists(vals, min_size=k, max_size=k)), np.float64))
            for _ in range(t)]


@settings(max_examples=200, deadline=None)
@given(outer_terms())
def test_outer_is_the_sum_of_its_outer_products_left_to_right(terms):
    with np.errstate(invalid="ignore", over="ignore"):
        got = np.asarray(Outer(terms))
        expected = np.multiply.outer(*terms[0])
        for a, b in terms[1:]:
            expected = expected + np.multiply.outer(a, b)
        as32, expected32 = np.asarray(Outer(terms), np.float32), expected.astype(np.float32)
    assert Outer(terms).shape == expected.shape == (terms[0][0].size, terms[0][1].size)
    # NaN payloads follow the operand order of each product (b * a or a * b), which the
    # family never sees (NaN points are dropped): NaNs where expected, bits elsewhere.
    for x, y in ((got, expected), (as32, expected32)):
        np.testing.assert_array_equal(x, y)
        assert x.dtype == y.dtype
        keep = ~np.isnan(y)
        assert_bits_equal(x[keep], y[keep], "Outer")


def test_outer_rejects_inconsistent_terms():
    with pytest.raises(ValueError):
        Outer([])
    with pytest.raises(ValueError):
        Outer([(np.ones((2, 2)), np.ones(3))])
    with pytest.raises(ValueError):
        Outer([(np.ones(2), np.ones(3)), (np.ones(3), np.ones(3))])


# --------------------------------------------------- shipped networks, shipped configs

from netsim.paper.combined import SMALL as COMBINED_SMALL  # noqa: E402
from netsim.paper.combined import SMALL_BODIES as COMBINED_SMALL_BODIES  # noqa: E402
from netsim.paper.combined import SMALL_FINE as COMBINED_SMALL_FINE  # noqa: E402

CONFIGS = {  # id: (config, overrides); every networks/*.yaml with a constraint link
    "foe_plane": ("configs/foe_plane.yaml", []),
    "foe_points": ("configs/foe_points.yaml", []),
    "foe_motorcycle": ("configs/foe_motorcycle.yaml", []),
    "foe_direct": ("configs/foe_plane.yaml",
                   ["network=../networks/foe_direct.yaml", "figures=[]"]),
    "tta_plane": ("configs/tta_plane.yaml", []),
    "experiment1": ("configs/experiment1.yaml", []),
    "experiment2": ("configs/experiment2.yaml", []),
    "great_circle": ("configs/experiment2.yaml",
                     ["network=../networks/rigid_motion_great_circle.yaml"]),
    "velocity_pairs": ("configs/experiment2.yaml",
                       ["network=../networks/rigid_motion_velocity_pairs.yaml"]),
    # The noise declared once (measurement.velocity_noise): band votes on the axis, spin
    # and members, and the masking across frames; a small stimulus, three frames.
    "velocity_pairs_noise": ("configs/experiment2.yaml", [
        "network=../networks/rigid_motion_velocity_pairs.yaml", "stimulus.n_points=60",
        "stimulus.n_frames=3", "run.steps=21", "stimulus.velocity_noise=0.01",
        "measurement.velocity_noise=0.01"]),
    # Horn-Schunck flow then the two Hough levels: 12 of the 205 steps (the slow case
    # below runs them all).
    "foe_motorcycle_hs_short": ("configs/foe_motorcycle_hs.yaml", ["run.steps=12"]),
    # Several bodies: frames of 12 steps, the third frame's first two bodies voting.
    "bodies": ("configs/bodies_three.yaml",
               ["stimulus.n_bodies=2", "input.every=12", "run.steps=36"]),
    # The combined network on a 32 x 32 scene: flow, 3-d flow, point-following, votes,
    # members and the masks they drive, 12 steps.
    "combined": ("configs/combined_one_body.yaml", [*COMBINED_SMALL, "run.steps=12"]),
    "combined_velocity_pairs": ("configs/combined_one_body.yaml", [
        *COMBINED_SMALL, "run.steps=12", "network=../networks/combined_velocity_pairs.yaml"]),
    "combined_warped": ("configs/combined_one_body.yaml", [
        *COMBINED_SMALL, "run.steps=20", "network=../networks/combined_warped.yaml"]),
    # Four bodies' spaces, gates, backward masks and the label cut on two_bodies.
    "combined_bodies": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_BODIES, "run.steps=20", "network=../networks/combined_bodies.yaml"]),
    # The same with pairs within one depth region and the regions' axis test.
    "combined_bodies_regions": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_BODIES, "run.steps=20",
        "network=../networks/combined_bodies_regions.yaml"]),
    # Per-body fine omega, centroid and fine T spaces, the estimate links, the
    # consistency members; and the same with the eroded gate on the fine axis votes.
    "combined_bodies_fine": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20", "network=../networks/combined_bodies_fine.yaml"]),
    "combined_bodies_core": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20", "network=../networks/combined_bodies_core.yaml"]),
    # The core network with pairs within one depth region and the moving regions' prior.
    "combined_bodies_moving": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_moving.yaml"]),
    # ... with the equal-area axis chart, members that hold, gates frozen on the surface.
    "combined_bodies_frozen": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_frozen.yaml"]),
    "combined_bodies_frozen_fill": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_frozen_fill.yaml"]),
    # ... with the per-record axis test masking the (|Omega|, v_Tk) votes.
    "combined_bodies_axis": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_axis.yaml"]),
    # ... with each gate open only while the body before it is found: bodies 2-4 wait
    # for body 1, which this small scene does not find in 20 steps, so their T and fine
    # families cast no vote (SILENT); every population is still compared.
    "combined_bodies_sequential": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_sequential.yaml"]),
    # ... with depth continuity along the flow and the axis pairs over each region.
    "combined_bodies_continuous": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_continuous.yaml"]),
    "combined_bodies_continuous_seeded": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_continuous_seeded.yaml"]),
    # ... with the members grown only over the depth regions they are a share of.
    "combined_bodies_shared": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_shared.yaml"]),
    # ... with the sense of rotation that fits the records.
    "combined_bodies_signed": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_signed.yaml"]),
    # ... with the bodies found at 1.2 % of the records.
    "combined_bodies_small": ("configs/combined_two_bodies.yaml", [
        *COMBINED_SMALL_FINE, "run.steps=20",
        "network=../networks/combined_bodies_small.yaml"]),
}
#: Families a case's run leaves without a vote by design (a regular expression).
SILENT = {"combined_bodies_sequential": r"(T[xyz]|T[xyz]_fine|omega_fine)_votes_[234]",
          "combined_bodies_continuous": r"(T[xyz]|T[xyz]_fine|omega_fine)_votes_[234]",
          "combined_bodies_continuous_seeded": r"(T[xyz]|T[xyz]_fine|omega_fine)_votes_[234]",
          "combined_bodies_shared": r"(T[xyz]|T[xyz]_fine|omega_fine)_votes_[234]",
          "combined_bodies_signed": r"(T[xyz]|T[xyz]_fine|omega_fine)_votes_[234]",
          "combined_bodies_small": r"(T[xyz]|T[xyz]_fine|omega_fine)_votes_[234]"}


def run_both(config: str, overrides: list[str], silent: str | None = None) -> None:
    """Step the config under both kernels in lockstep: after every step every
    population's state is the same bits and every constraint family cast as many votes
    (each at least one, except those whose names match ``silent``)."""
    from netsim.builder.links.constraint import ConstraintLinks
    from netsim.experiment import load

    sims = {k: load(ROOT / config, [*overrides, f"run.kernels={k}"]) for k in
            ("numpy", "numba")}
    families = {k: {n: f for n, f in s.model.links.items() if isinstance(f, ConstraintLinks)}
                for k, s in sims.items()}
    assert families["numpy"], "the network has no constraint link"
    assert {f.kernels for f in families["numba"].values()} == {"numba"}
    assert {f.kernels for f in families["numpy"].values()} == {"numpy"}
    voted = dict.fromkeys(families["numpy"], 0)
    for step in range(sims["numpy"].experiment.config["run"]["steps"]):
        for s in sims.values():
            s.step(1)
        for name, pop in sims["numpy"].model.populations.items():
            assert_bits_equal(pop.state, sims["numba"].model.populations[name].state,
                              f"step {step + 1}, population {name}")
        for name, fam in families["numpy"].items():
            assert fam.last_votes == families["numba"][name].last_votes, name
            voted[name] += fam.last_votes
    quiet = {n for n in voted if silent is not None and re.fullmatch(silent, n)}
    assert all(v for n, v in voted.items() if n not in quiet), \
        f"families that never voted: {voted}"


@needs_numba
@pytest.mark.parametrize("case", list(CONFIGS))
def test_shipped_configs_are_bit_identical(case):
    run_both(*CONFIGS[case], silent=SILENT.get(case))


@pytest.mark.slow
@needs_numba
def test_foe_motorcycle_hs_full_run_is_bit_identical():
    run_both("configs/foe_motorcycle_hs.yaml", [])


def test_every_shipped_constraint_network_is_covered():
    from netsim.spec.config import load_config

    shipped = {p.stem for p in (ROOT / "networks").glob("*.yaml")
               if "kind: constraint" in p.read_text()}
    covered = {load_config(ROOT / c, ov).network.name for c, ov in CONFIGS.values()}
    # line_hough.yaml has no config: test_shipped_line_hough_network_under_numba.
    assert shipped - covered == {"line_hough"}


# ------------------------------------------------------- skimage.transform.hough_line


def hough_images():
    from skimage import data, feature

    rng = np.random.default_rng(7)
    lines = np.zeros((60, 90), bool)
    lines[20, :] = lines[:, 40] = True
    for i in range(55):
        lines[i, i] = True
    lines |= rng.random(lines.shape) > 0.97
    camera = feature.canny(data.camera()[::4, ::4].astype(float), sigma=2)
    return {"lines": lines, "camera_canny": camera}


@needs_numba
@pytest.mark.parametrize("name", ["lines", "camera_canny"])
@pytest.mark.parametrize("theta", ["default", "custom"])
def test_hough_line_under_numba(name, theta):
    from skimage.transform import hough_line

    image = hough_images()[name]
    angles = (np.linspace(-np.pi / 2, np.pi / 2, 180, endpoint=False) if theta == "default"
              else np.linspace(-np.pi / 4, np.pi / 3, 45))
    model = build(line_network(image.shape, angles), kernels="numba")
    fam = model.links["votes"]
    assert fam.kernels == "numba"
    model.populations["edges"].state[0] = image
    expected, _, _ = hough_line(image, angles)
    H = fam.votes()
    assert_bits_equal(H, expected.astype(np.float64), "H")
    assert fam.last_votes == image.sum() * angles.size


@needs_numba
def test_shipped_line_hough_network_under_numba():
    from skimage import data, feature
    from skimage.transform import hough_line

    from netsim.spec.config import load_network

    image = feature.canny(data.camera()[::4, ::4].astype(float), sigma=2)
    H = {}
    for kernels in ("numpy", "numba"):
        model = build(load_network(ROOT / "networks/line_hough.yaml"), kernels=kernels)
        model.populations["edges"].state[0] = image
        H[kernels] = model.links["edge_votes"].votes()
    assert_bits_equal(H["numba"], hough_line(image)[0].astype(np.float64), "H")
    assert_bits_equal(H["numba"], H["numpy"], "H")


# ------------------------------------------------------------------ choosing kernels


def test_unknown_kernels_are_an_error():
    from netsim.kernels import resolve

    with pytest.raises(NetsimError, match="unknown kernels 'bogus'.*auto, numpy, numba"):
        resolve("bogus")


def test_numba_missing(monkeypatch):
    import netsim.kernels as kernels

    monkeypatch.setattr(kernels, "numba_available", lambda: False)
    monkeypatch.delenv("NETSIM_KERNELS", raising=False)
    with pytest.raises(NetsimError, match=r"pip install 'netsim\[fast\]'"):
        kernels.resolve("numba")
    assert kernels.resolve("auto") == "numpy"
    assert kernels.resolve("numpy") == "numpy"
    # and a network built with the default (auto) runs the reference path
    model = build(line_network((5, 6), np.linspace(0, 1, 4)))
    assert model.links["votes"].kernels == "numpy"
    monkeypatch.setenv("NETSIM_KERNELS", "numba")
    with pytest.raises(NetsimError, match=r"pip install 'netsim\[fast\]'"):
        kernels.resolve("auto")


def test_auto_and_the_environment(monkeypatch):
    import netsim.kernels as kernels

    monkeypatch.setattr(kernels, "numba_available", lambda: True)
    monkeypatch.delenv("NETSIM_KERNELS", raising=False)
    assert kernels.resolve("auto") == "numba"
    monkeypatch.setenv("NETSIM_KERNELS", "numpy")
    assert kernels.resolve("auto") == "numpy"
    assert kernels.resolve("numba") == "numba"  # an explicit choice wins over the variable
    assert build(line_network((5, 6), np.linspace(0, 1, 4))).links["votes"].kernels == "numpy"
    monkeypatch.setenv("NETSIM_KERNELS", "auto")
    assert kernels.resolve("auto") == "numba"
    monkeypatch.setenv("NETSIM_KERNELS", "")
    assert kernels.resolve("auto") == "numba"
    monkeypatch.setenv("NETSIM_KERNELS", "fortran")
    with pytest.raises(NetsimError, match="unknown kernels 'fortran'") as exc:
        kernels.resolve("auto")
    assert exc.value.key == "NETSIM_KERNELS"


SMALL_CONFIG = "configs/foe_points.yaml"


def _one_line_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("netsim: error:"), err
    return lines[0]


def test_cli_rejects_unknown_kernels(cli, tmp_path):
    rc, out, err = cli("run", ROOT / SMALL_CONFIG, "--set", "run.kernels=bogus",
                       "--out", tmp_path / "run", "--no-progress")
    assert rc == 2
    line = _one_line_error(err)
    assert "kernels" in line and "bogus" in line
    assert not (tmp_path / "run" / "result.json").exists()


def test_cli_numba_missing(cli, tmp_path, monkeypatch):
    import netsim.kernels as kernels

    monkeypatch.setattr(kernels, "numba_available", lambda: False)
    rc, out, err = cli("run", ROOT / SMALL_CONFIG, "--set", "run.kernels=numba",
                       "--out", tmp_path / "run", "--no-progress")
    assert rc == 2
    assert "pip install 'netsim[fast]'" in _one_line_error(err)


def test_cli_unknown_kernels_exit_code_in_a_subprocess(tmp_path):
    from conftest import run_subprocess

    proc = run_subprocess("run", ROOT / SMALL_CONFIG, "--set", "run.kernels=bogus",
                          "--out", tmp_path / "run", "--no-progress")
    assert proc.returncode == 2, proc.stderr
    assert "bogus" in _one_line_error(proc.stderr)
