"""Constraint families reading the same rows of one population share their sources.

``ConstraintLinks.sources()`` hands the families of one population and set of rows read
one set of voting sources (one ``Sources.everyone()`` object, so the relations' caches
keyed on it serve them all) while those rows hold the same bits.  Here: they are shared,
read-only, and never stale: any change of a bit of a row read (a value, -0.0 for 0.0, a
NaN, a weight) gives the sources a fresh selection would, and a masked family keeps its
own.
"""

from __future__ import annotations

import numpy as np
import pytest

from netsim.builder.builder import build
from netsim.spec.network import network_from_data

N = 12


def _model():
    space = {"kind": "parameter", "axes": [{"name": "r", "range": [-20, 20], "bins": 41},
                                           {"name": "theta", "range": [0, 3], "bins": 4}],
             "unit": {"function": "accumulator", "normalise": False},
             "sites": {"votes": {"function": "sum"}}}
    link = {"kind": "constraint", "from": "edges", "relation": "line_through_point",
            "weight": "edge"}
    return build(network_from_data({"name": "shared", "retina": [1, N], "populations": {
        "edges": {"kind": "retinotopic", "fields": ["edge", "other"]},
        "a": space, "b": space, "c": space},
        "links": {"va": {**link, "to": "a.votes"}, "vb": {**link, "to": "b.votes"},
                  "vc": {**link, "to": "c.votes", "weight": "other"}}}))


def _fresh(fam):
    src = fam._take_sources(fam.source.state, fam.masked)
    return src.values, src.index, src.weight, src.coords


def _same(src, fresh):
    values, index, weight, coords = fresh
    assert [v.tobytes() for v in src.values] == [v.tobytes() for v in values]
    assert src.index.tobytes() == index.tobytes()
    assert src.weight.tobytes() == weight.tobytes()
    assert [c.tobytes() for c in src.coords] == [c.tobytes() for c in coords]


def test_families_reading_the_same_rows_share_one_set_of_sources():
    model = _model()
    edges = model.populations["edges"]
    edges.state[0] = np.arange(N) % 3 == 0
    edges.state[1] = 1.0
    va, vb, vc = (model.links[k] for k in ("va", "vb", "vc"))
    a, b, c = va.sources(), vb.sources(), vc.sources()
    assert a.everyone()[0] is b.everyone()[0]  # one object: relation caches serve both
    assert a.index is b.index and a.n == N // 3
    assert c.everyone()[0] is not a.everyone()[0] and c.n == N  # another weight row
    with pytest.raises(ValueError):
        a.index[0] = 5  # shared: read-only
    assert a.readouts is not b.readouts  # each family's own readouts


@pytest.mark.parametrize("change", ["value", "negative_zero", "nan", "weight"])
def test_a_changed_bit_gives_fresh_sources(change):
    model = _model()
    edges = model.populations["edges"]
    edges.state[0] = 1.0
    edges.state[0, 0, 3] = 0.0
    va, vb = model.links["va"], model.links["vb"]
    before = va.sources()
    if change == "value":
        edges.state[0, 0, 5] = 0.0
    elif change == "negative_zero":  # equal values, other bits: a fresh selection
        edges.state[0, 0, 3] = -0.0
    elif change == "nan":
        edges.state[0, 0, 7] = np.nan
    else:
        edges.state[0, 0, 2] = 2.0
    after = vb.sources()
    _same(after, _fresh(vb))
    if change != "negative_zero":
        assert after.index.tobytes() != before.index.tobytes() or \
            after.weight.tobytes() != before.weight.tobytes()
    assert after.everyone()[0] is not before.everyone()[0]
    # the votes equal those of a family that never shared
    assert model.links["va"].votes().tobytes() == vb.votes().tobytes()


def test_a_masked_family_keeps_its_own_sources():
    model = _model()
    edges = model.populations["edges"]
    edges.state[0] = 1.0
    va, vb = model.links["va"], model.links["vb"]
    shared = vb.sources()
    enabled = np.ones((1, N), bool)
    enabled[0, :4] = False
    va.set_enabled(enabled)
    masked = va.sources()
    assert masked.n == N - 4 and masked.everyone()[0] is not shared.everyone()[0]
    _same(masked, _fresh(va))
    enabled[0, 4] = False  # a mask bit changes: fresh again
    va.set_enabled(enabled)
    assert va.sources().n == N - 5
    assert vb.sources().n == N and vb.sources().everyone()[0] is shared.everyone()[0]


@pytest.mark.parametrize("change", ["weight", "negated_weight", "same"])
def test_when_every_unit_votes_the_sources_own_copies_are_compared(change):
    """Every unit voting: the cache compares the state with the sources' own copies of
    the rows (no second copy), and still sees every changed bit; unchanged rows keep the
    shared sources."""
    model = _model()
    edges = model.populations["edges"]
    edges.state[0] = 1.0
    va, vb = model.links["va"], model.links["vb"]
    before = va.sources()
    assert before.n == N
    if change == "weight":
        edges.state[0, 0, 2] = 2.0
    elif change == "negated_weight":  # 1.0 -> -1.0: still voting, other bits
        edges.state[0, 0, 4] = -1.0
    after = vb.sources()
    _same(after, _fresh(vb))
    if change == "same":
        assert after.everyone()[0] is before.everyone()[0]
    else:
        assert after.everyone()[0] is not before.everyone()[0]
        assert after.weight.tobytes() != before.weight.tobytes()
    assert model.links["va"].votes().tobytes() == vb.votes().tobytes()
