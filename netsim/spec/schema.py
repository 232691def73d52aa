"""A small declarative schema: the one description of every key netsim reads.

The validator (:func:`check`) and the JSON Schema exporter both walk these objects, so
the loader and an editor's schema can never disagree about what a key is.

A schema node is one of :class:`Scalar`, :class:`List`, :class:`Map`, :class:`Obj` or
:class:`Tagged` (an object whose allowed keys depend on a tag such as ``kind`` or
``function``, looked up in a registry at validation time so user-registered unit
functions and link kinds are validated too).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from netsim.errors import NetsimError, closest
from netsim.spec.yamlio import KeyPath, LineMap, format_path

REQUIRED = object()  # sentinel: the key has no default
#: Every number slot's bounds unless its Scalar says otherwise (``magnitude``): a float's
#: magnitude is 0 or within [FLOAT_TINY, FLOAT_MAX], an int's at most INT_MAX.  Far beyond
#: any image, bin count or rate netsim models, and small enough that squares and products of
#: a few such values stay finite in float32 (1e12**3 = 1e36 < 3.4e38).
FLOAT_MAX = 1e12
FLOAT_TINY = 1e-30
INT_MAX = 2**53
_FRACTION = re.compile(r"^\s*([-+]?[0-9]+(?:\.[0-9]*)?)\s*/\s*([0-9]+(?:\.[0-9]*)?)\s*$")


class Node:
    doc: str = ""


@dataclass(frozen=True)
class Scalar(Node):
    """A leaf value.

    ``type`` is one of ``"int"``, ``"float"`` (an int, a float, or a fraction string such
    as ``"1/6"``), ``"quantity"`` (a float, or an expression over stimulus quantities such
    as ``"2 * width"``, resolved at build time: :mod:`netsim.spec.quantities`),
    ``"int_quantity"`` (the same with a whole number, e.g. ``bins: n_records``), ``"str"``,
    ``"bool"``, ``"any"``.  ``choices`` is a tuple or a callable
    returning the allowed names (a registry).
    """

    type: str
    doc: str = ""
    default: Any = REQUIRED
    choices: tuple | Callable[[], list[str]] | None = None
    minimum: float | None = None
    exclusive_minimum: float | None = None
    maximum: float | None = None
    nullable: bool = False
    magnitude: float | None = None  # largest |value|; None: FLOAT_MAX or INT_MAX
    elsewhere: bool = False  # "any" checked where it lands (overrides): numbers not checked here


@dataclass(frozen=True)
class List(Node):
    item: Node
    doc: str = ""
    default: Any = REQUIRED
    min_items: int = 0
    max_items: int | None = None
    scalar_ok: bool = False  # accept a lone item where a list is expected
    nullable: bool = False


@dataclass(frozen=True)
class Map(Node):
    """A mapping from user-chosen names to values of one schema."""

    value: Node
    doc: str = ""
    default: Any = REQUIRED
    key_pattern: str = r"^[A-Za-z_][A-Za-z0-9_]*$"
    nullable: bool = False
    # The names an editor accepts, when the file may hold more than the loader checks
    # (a foreach template's 'T<k>' is expanded before validation): None = key_pattern.
    editor_key_pattern: str | None = None


@dataclass(frozen=True)
class Obj(Node):
    """A mapping with a fixed set of keys."""

    fields: Mapping[str, Node]
    doc: str = ""
    default: Any = REQUIRED
    open: bool = False  # unknown keys allowed (passed through)
    nullable: bool = False


@dataclass(frozen=True)
class Tagged(Node):
    """An object whose keys depend on the value of ``tag`` (``kind``, ``function``...).

    ``common`` are keys every variant has; ``variants()`` returns ``{tag value: {key:
    Node}}`` for the extra keys of each variant.
    """

    tag: str
    variants: Callable[[], Mapping[str, Mapping[str, Node]]]
    common: Mapping[str, Node] = field(default_factory=dict)
    doc: str = ""
    default: Any = REQUIRED
    tag_doc: str = ""
    tag_default: str | None = None
    nullable: bool = False
    unknown_hint: str = ""  # appended to an unknown tag's message (how to add one)


# --------------------------------------------------------------------------- checking


@dataclass
class Context:
    lines: LineMap | None
    file: str | None

    def error(self, path: KeyPath, message: str) -> NetsimError:
        file, line = self.lines.where(path) if self.lines else (self.file, None)
        return NetsimError(message, file=file or self.file, line=line,
                           key=format_path(path) or None)


def _describe(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"boolean {value}"
    if isinstance(value, (int, float)):
        return f"number {value!r}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _choices(node: Scalar) -> list[str] | None:
    if node.choices is None:
        return None
    return list(node.choices() if callable(node.choices) else node.choices)


def to_float(value: Any) -> float | None:
    """A number, or a fraction string ``"1/6"``; ``None`` when it is neither.

    A zero denominator and a boolean are neither.

    Examples
    --------
    >>> to_float(2), to_float("1/4"), to_float(" -3 / 4 ")
    (2.0, 0.25, -0.75)
    >>> to_float("1/0"), to_float(True), to_float("x")
    (None, None, None)
    >>> to_float(10**400), to_float(-10**400)
    (inf, -inf)
    """
    if isinstance(value, bool):
        return None
    try:
        if isinstance(value, (int, float)):
            return float(value)
        if isinstance(value, str):
            m = _FRACTION.match(value)
            if m:
                den = float(m.group(2))
                return float(m.group(1)) / den if den != 0 else None
    except OverflowError:  # an int of hundreds of digits: too large for any float
        return math.copysign(math.inf, -1 if str(value).lstrip().startswith("-") else 1)
    return None


def _check_scalar(value: Any, node: Scalar, path: KeyPath, ctx: Context) -> Any:
    if value is None and node.nullable:
        return None
    t = node.type
    if t == "any":
        if not node.elsewhere:
            _check_numbers_in(value, path, ctx)
        return value
    if t in ("quantity", "int_quantity") and isinstance(value, str) \
            and to_float(value) is None:
        return _check_quantity(value, path, ctx)
    if t == "quantity":
        t = "float"  # a plain number: the one number check below
    elif t == "int_quantity":
        t = "int"
    if t == "bool":
        if not isinstance(value, bool):
            raise ctx.error(path, f"expected true or false, found {_describe(value)}")
        return value
    if t == "str":
        if not isinstance(value, str):
            raise ctx.error(path, f"expected a name (string), found {_describe(value)}")
        allowed = _choices(node)
        if allowed is not None and value not in allowed:
            raise ctx.error(
                path,
                f"unknown value {value!r}; expected one of {', '.join(map(str, allowed))}"
                + closest(value, allowed),
            )
        return value
    if t in ("int", "float"):
        value = check_number(value, t, node, path, ctx)
    else:  # pragma: no cover - schema bug
        raise AssertionError(f"unknown scalar type {t}")
    if node.minimum is not None and value < node.minimum:
        raise ctx.error(path, f"expected a number >= {node.minimum}, found {value!r}")
    if node.exclusive_minimum is not None and value <= node.exclusive_minimum:
        raise ctx.error(path, f"expected a number > {node.exclusive_minimum}, found {value!r}")
    if node.maximum is not None and value > node.maximum:
        raise ctx.error(path, f"expected a number <= {node.maximum}, found {value!r}")
    return value


def _check_quantity(value: str, path: KeyPath, ctx: Context) -> str:
    """An expression over stimulus quantities (:mod:`netsim.spec.quantities`), kept as
    text until a stimulus resolves it."""
    from netsim.spec.quantities import names_in

    try:
        names_in(value)
    except ValueError as exc:
        raise ctx.error(path, str(exc)) from None
    return value.strip()


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 24 else f"{text[:10]}...{text[-6:]} ({len(text)} digits)"


def check_number(value: Any, t: str, node: Scalar, path: KeyPath = (),
                 ctx: Context | None = None) -> int | float:
    """The one check of every number slot: type, finiteness and magnitude.

    ``t`` is ``"int"`` or ``"float"``.  A float must be finite and 0 or of magnitude within
    [:data:`FLOAT_TINY`, ``node.magnitude`` or :data:`FLOAT_MAX`]; an int at most
    ``node.magnitude`` or :data:`INT_MAX` in magnitude (a whole float such as ``1e3`` is
    an int).  The range (``minimum``...) is checked after, by the caller.

    Examples
    --------
    >>> check_number("1/4", "float", Scalar("float")), check_number(3.0, "int", Scalar("int"))
    (0.25, 3)
    >>> check_number(1e308, "float", Scalar("float"), ("lambda",))
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: lambda: expected a number of magnitude at most 1e+12 (or 0 \
or at least 1e-30), found 1e+308
    >>> check_number(10**400, "int", Scalar("int"), ("bins",))
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: bins: expected a whole number of at most 9,007,199,254,740,992 \
in magnitude, found 1000000000...000000 (401 digits)
    """
    ctx = ctx or Context(None, None)
    if t == "int":
        if isinstance(value, bool) or not (
            isinstance(value, int) or (isinstance(value, float) and value.is_integer())
        ):
            if isinstance(value, float) and not math.isfinite(value):
                raise ctx.error(path, f"expected a finite whole number, found {value!r}")
            raise ctx.error(path, f"expected a whole number, found {_describe(value)}")
        limit = node.magnitude if node.magnitude is not None else INT_MAX
        if abs(value) > limit:
            raise ctx.error(path, f"expected a whole number of at most {int(limit):,} in "
                            f"magnitude, found {_short(value)}")
        return int(value)
    f = to_float(value)
    if f is None:
        raise ctx.error(path, f"expected a number, found {_describe(value)}")
    if math.isnan(f) or (math.isinf(f) and isinstance(value, float)):
        raise ctx.error(path, f"expected a finite number, found {value!r}")
    limit = node.magnitude if node.magnitude is not None else FLOAT_MAX
    if abs(f) > limit or (f != 0 and abs(f) < FLOAT_TINY):
        raise ctx.error(path, f"expected a number of magnitude at most {limit:g} (or 0 or "
                        f"at least {FLOAT_TINY:g}), found {_short(value)}")
    return f


_ANY = Scalar("any")


def _check_numbers_in(value: Any, path: KeyPath, ctx: Context) -> None:
    """Numbers inside a free-form value (``any``: stimulus parameters, a constraint's
    weight) get :func:`check_number` too: finite, and within the default magnitudes."""
    if isinstance(value, bool):
        return
    if isinstance(value, int):
        check_number(value, "int", _ANY, path, ctx)
    elif isinstance(value, float):
        check_number(value, "float", _ANY, path, ctx)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_numbers_in(v, path + (i,), ctx)
    elif isinstance(value, dict):
        for k, v in value.items():
            _check_numbers_in(v, path + (k,), ctx)


def _check_fields(data: dict, fields: Mapping[str, Node], path: KeyPath, ctx: Context,
                  open_: bool = False) -> dict:
    out = {}
    for key in data:
        if key not in fields and not open_:
            hint = closest(key, fields) or _nested_hint(key, data, fields)
            raise ctx.error(
                path + (key,),
                f"unknown key; expected one of {', '.join(fields)}" + hint,
            )
    for key, sub in fields.items():
        if key in data:
            out[key] = check(data[key], sub, path + (key,), ctx)
        else:
            default = getattr(sub, "default", REQUIRED)
            if default is REQUIRED:
                raise ctx.error(path + (key,), "missing required key")
            # A mapping default of an Obj ({}) still gets its own keys' defaults.
            out[key] = (check(_copy(default), sub, path + (key,), ctx)
                        if isinstance(sub, Obj) and isinstance(default, dict)
                        else _copy(default))
    if open_:
        for key in data:
            if key not in fields:
                out[key] = data[key]
    return out


def _nested_hint(key: str, data: dict, fields: Mapping[str, Node]) -> str:
    """``" (did you mean 'unit.lambda'?)"`` when ``key`` is a key of one of the mapping
    values beside it (``populations.flow.lambda`` for ``populations.flow.unit.lambda``)."""
    for name, sub in fields.items():
        value = data.get(name)
        if not isinstance(value, dict):
            continue
        keys: Mapping[str, Node] = {}
        if isinstance(sub, Obj):
            keys = sub.fields
        elif isinstance(sub, Tagged):
            tag = value.get(sub.tag, sub.tag_default)
            try:
                keys = {**sub.common, **sub.variants().get(tag, {})}
            except TypeError:
                keys = {}
        if key in keys:
            return f" (did you mean '{name}.{key}'?)"
    return ""


def _copy(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _copy(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_copy(v) for v in x]
    return x


def check(value: Any, node: Node, path: KeyPath = (), ctx: Context | None = None) -> Any:
    """Validate ``value`` against ``node``; return it with defaults filled in.

    Raises
    ------
    NetsimError
        On the first problem, naming the key path and (with a line map) the line.

    Examples
    --------
    >>> schema = Obj({"bins": Scalar("int", exclusive_minimum=0),
    ...               "lo": Scalar("float", default=0.0)})
    >>> check({"bins": 3}, schema)
    {'bins': 3, 'lo': 0.0}
    """
    ctx = ctx or Context(None, None)
    if value is None and getattr(node, "nullable", False):
        return None
    if isinstance(node, Scalar):
        return _check_scalar(value, node, path, ctx)
    if isinstance(node, List):
        if not isinstance(value, list):
            if node.scalar_ok and not isinstance(value, dict):
                value = [value]
            else:
                raise ctx.error(path, f"expected a list, found {_describe(value)}")
        if len(value) < node.min_items:
            raise ctx.error(path, f"expected at least {node.min_items} items, found {len(value)}")
        if node.max_items is not None and len(value) > node.max_items:
            raise ctx.error(path, f"expected at most {node.max_items} items, found {len(value)}")
        return [check(v, node.item, path + (i,), ctx) for i, v in enumerate(value)]
    if isinstance(node, Map):
        if not isinstance(value, dict):
            raise ctx.error(path, f"expected a mapping of names, found {_describe(value)}")
        out = {}
        for k, v in value.items():
            if not re.match(node.key_pattern, k):
                raise ctx.error(path + (k,), "a name must start with a letter or _ and hold "
                                "only letters, digits and _")
            out[k] = check(v, node.value, path + (k,), ctx)
        return out
    if isinstance(node, Obj):
        if not isinstance(value, dict):
            raise ctx.error(path, f"expected a mapping, found {_describe(value)}")
        return _check_fields(value, node.fields, path, ctx, node.open)
    if isinstance(node, Tagged):
        if not isinstance(value, dict):
            raise ctx.error(path, f"expected a mapping, found {_describe(value)}")
        variants = node.variants()
        tag = value.get(node.tag, node.tag_default)
        if tag is None:
            raise ctx.error(path + (node.tag,), f"missing required key; expected one of "
                            f"{', '.join(variants)}")
        if not isinstance(tag, str) or tag not in variants:
            raise ctx.error(
                path + (node.tag,),
                f"unknown {node.tag} {tag!r}; expected one of {', '.join(variants)}"
                + closest(str(tag), variants) + node.unknown_hint,
            )
        fields = {node.tag: Scalar("str", default=tag), **node.common, **variants[tag]}
        return _check_fields(value, fields, path, ctx)
    raise AssertionError(f"unknown schema node {node!r}")  # pragma: no cover


def frozen(x: Any) -> Any:
    """A deep read-only copy: mappings become ``MappingProxyType``, lists tuples.

    Examples
    --------
    >>> f = frozen({"a": [1, {"b": 2}]})
    >>> f["a"]
    (1, mappingproxy({'b': 2}))
    >>> f["c"] = 3
    Traceback (most recent call last):
    ...
    TypeError: 'mappingproxy' object does not support item assignment
    """
    kind = type(x)  # the exact types first: a network of a thousand entries is frozen
    if kind is dict:  # at every load (a sweep's points, the tests' mutants)
        return MappingProxyType({k: frozen(v) for k, v in x.items()})
    if kind is list or kind is tuple:
        return tuple([frozen(v) for v in x])
    if kind in _SCALARS:
        return x
    if isinstance(x, dict):
        return MappingProxyType({k: frozen(v) for k, v in x.items()})
    if isinstance(x, (list, tuple)):
        return tuple(frozen(v) for v in x)
    return x


_SCALARS = frozenset({str, int, float, bool, type(None)})


def thawed(x: Any) -> Any:
    """Inverse of :func:`frozen`: plain dicts and lists (for YAML output).

    Examples
    --------
    >>> from types import MappingProxyType
    >>> thawed(MappingProxyType({"a": (1, MappingProxyType({"b": (2, 3)}))}))
    {'a': [1, {'b': [2, 3]}]}
    """
    if isinstance(x, Mapping):
        return {k: thawed(v) for k, v in x.items()}
    if isinstance(x, tuple):
        return [thawed(v) for v in x]
    return x
