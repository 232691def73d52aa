"""Numeric extremes in every numeric slot: a one-line NetsimError or a working network,
never a traceback (issue 13, Deliver 6).

Two levels: every int/float Scalar the schema knows (config, network, every registered unit
function's and link kind's parameters) checked alone; and every numeric value of the shipped
configs' resolved files (defaults included) set through ``--set``, then validated and built
as ``netsim validate`` does.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from netsim.errors import NetsimError
from netsim.experiment import simulator_for
from netsim.rundir import resolved_config
from netsim.spec.config import CONFIG, load_config
from netsim.spec.network import NETWORK
from netsim.spec.schema import FLOAT_MAX, FLOAT_TINY, INT_MAX, List, Map, Obj, Scalar, Tagged, check
from netsim.spec.yamlio import format_path

EXTREMES = [0, -0.0, 0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-310, 1e-30, 1e308,
            -1e308, 1.7976931348623157e308, math.nan, math.inf, -math.inf, 10**400, -10**400,
            10**30, 2**63, -(2**63), 2**53 + 1, 10**12, 1e12, 1e13, -1, 1, 2, 0.5, 3.0, 1e-12]
NUMBERS = st.one_of(st.sampled_from(EXTREMES), st.floats(allow_nan=True, allow_infinity=True),
                    st.integers(min_value=-(10**500), max_value=10**500),
                    st.integers(min_value=-3, max_value=300))


def numeric_slots(node, path=()):
    """(path, Scalar) for every int/float slot below ``node``, all variants included."""
    if isinstance(node, Scalar):
        if node.type in ("int", "float", "int_quantity"):  # bins: a number or an expression
            yield path, node
    elif isinstance(node, List):
        yield from numeric_slots(node.item, path + (0,))
    elif isinstance(node, Map):
        yield from numeric_slots(node.value, path + ("NAME",))
    elif isinstance(node, Obj):
        for k, sub in node.fields.items():
            yield from numeric_slots(sub, path + (k,))
    elif isinstance(node, Tagged):
        for k, sub in node.common.items():
            yield from numeric_slots(sub, path + (k,))
        for tag, fields in node.variants().items():
            for k, sub in fields.items():
                yield from numeric_slots(sub, path + (f"<{tag}>", k))


SCHEMA_SLOTS = list(numeric_slots(CONFIG, ("config",))) + list(numeric_slots(NETWORK,
                                                                             ("network",)))


def test_the_schema_has_many_numeric_slots():
    names = {format_path(p) for p, _ in SCHEMA_SLOTS}
    assert len(names) >= 40
    assert "network.populations.NAME.<parameter>.axes.0.bins" in names
    assert "config.limits.max_bytes" in names


def _expect(value, node: Scalar):
    """What the one check must do with ``value``: the number, or None (refused)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if node.type in ("int", "int_quantity"):
        if isinstance(value, float) and not value.is_integer():
            return None
        limit = node.magnitude or INT_MAX
        if abs(value) > limit:
            return None
        value = int(value)
    else:
        f = float(value) if abs(value) < 10**308 else math.inf
        limit = node.magnitude or FLOAT_MAX
        if not abs(f) <= limit or (f != 0 and abs(f) < FLOAT_TINY):
            return None
        value = f
    for bound, ok in ((node.minimum, lambda v, b: v >= b),
                      (node.exclusive_minimum, lambda v, b: v > b),
                      (node.maximum, lambda v, b: v <= b)):
        if bound is not None and not ok(value, bound):
            return None
    return value


@settings(max_examples=300, deadline=None, suppress_health_check=list(HealthCheck))
@given(slot=st.sampled_from(SCHEMA_SLOTS), value=NUMBERS)
def test_every_schema_slot_checks_every_number(slot, value):
    path, node = slot
    want = _expect(value, node)
    try:
        got = check(value, node, path)
    except NetsimError as exc:
        assert want is None, (path, value, exc)
        assert "\n" not in exc.one_line() and len(exc.one_line()) < 400
        return
    assert want is not None, (path, value, got)
    assert got == want and type(got) is type(want)


# ------------------------------------------------------------ end to end, through --set

BASES = {
    "hs_sinusoid1": ["stimulus.shape=[16, 18]"],
    "hs_camera_translate": ["stimulus.size=32", "stimulus.n_frames=3"],
    "foe_plane": ["stimulus.size=32"],
    "tta_plane": ["stimulus.size=32"],
    "experiment1": ["stimulus.n_points=40", "populations.members.axis.bins=40",
                    "populations.members.axis.range=[0, 39]"],
}


def _leaves(x, path=()):
    if isinstance(x, dict):
        for k, v in x.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _leaves(v, path + (i,))
    elif isinstance(x, (int, float)) and not isinstance(x, bool):
        yield path


def _slots():
    from netsim import shipped

    out = []
    for name, sets in BASES.items():
        cfg = shipped.resolve(name, ("configs",))
        resolved = resolved_config(load_config(cfg, sets))
        for path in _leaves(resolved):
            if path[0] == "network":
                path = path[1:]  # --set names network keys without the prefix
                if path[0] not in ("populations", "links", "retina", "dtype"):
                    continue
            elif path[0] in ("overrides", "seed") or path[:2] == ("run", "steps"):
                continue  # overrides are checked where they land; steps: how long
            out.append((name, str(cfg), tuple(sets), format_path(path)))
    return out


E2E = _slots()


def _yaml(value) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)
    return str(value)


def _validate(cfg, sets, key, value) -> None:
    try:
        exp = load_config(cfg, [*sets, f"{key}={_yaml(value)}"])
        simulator_for(exp)
    except NetsimError as exc:
        assert "\n" not in exc.one_line()


def test_the_shipped_configs_have_many_numeric_values():
    assert len(E2E) >= 60
    keys = {k for _, _, _, k in E2E}
    assert "links.line_votes.delta" in keys and "limits.max_bytes" in keys


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(slot=st.sampled_from(E2E), value=st.sampled_from(EXTREMES))
def test_extremes_through_set_never_trace_back(slot, value):
    _, cfg, sets, key = slot
    _validate(cfg, sets, key, value)


@pytest.mark.slow
@settings(max_examples=2000, deadline=None, suppress_health_check=list(HealthCheck))
@given(slot=st.sampled_from(E2E), value=NUMBERS)
def test_extremes_through_set_never_trace_back_2000(slot, value):
    _, cfg, sets, key = slot
    _validate(cfg, sets, key, value)
