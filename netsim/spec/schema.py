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
from typing import Any

from netsim.errors import NetsimError, closest
from netsim.spec.yamlio import KeyPath, LineMap, format_path

REQUIRED = object()  # sentinel: the key has no default
_FRACTION = re.compile(r"^\s*([-+]?[0-9]+(?:\.[0-9]*)?)\s*/\s*([0-9]+(?:\.[0-9]*)?)\s*$")


class Node:
    doc: str = ""


@dataclass(frozen=True)
class Scalar(Node):
    """A leaf value.

    ``type`` is one of ``"int"``, ``"float"`` (an int, a float, or a fraction string such
    as ``"1/6"``), ``"quantity"`` (a float, or an expression over stimulus quantities such
    as ``"2 * width"``, resolved at build time: :mod:`netsim.spec.quantities`), ``"str"``,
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
    """
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        m = _FRACTION.match(value)
        if m:
            den = float(m.group(2))
            return float(m.group(1)) / den if den != 0 else None
    return None


def _check_scalar(value: Any, node: Scalar, path: KeyPath, ctx: Context) -> Any:
    if value is None and node.nullable:
        return None
    t = node.type
    if t == "any":
        return value
    if t == "quantity" and isinstance(value, str) and to_float(value) is None:
        return _check_quantity(value, path, ctx)
    if t == "quantity":
        t = "float"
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
    if t == "int":
        if isinstance(value, bool) or not (
            isinstance(value, int) or (isinstance(value, float) and value.is_integer())
        ):
            raise ctx.error(path, f"expected a whole number, found {_describe(value)}")
        value = int(value)
    elif t == "float":
        f = to_float(value)
        if f is None:
            raise ctx.error(path, f"expected a number, found {_describe(value)}")
        if not math.isfinite(f):
            raise ctx.error(path, f"expected a finite number, found {value!r}")
        value = f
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


def _check_fields(data: dict, fields: Mapping[str, Node], path: KeyPath, ctx: Context,
                  open_: bool = False) -> dict:
    out = {}
    for key in data:
        if key not in fields and not open_:
            raise ctx.error(
                path + (key,),
                f"unknown key; expected one of {', '.join(fields)}" + closest(key, fields),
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
                + closest(str(tag), variants),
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
    from types import MappingProxyType

    if isinstance(x, dict):
        return MappingProxyType({k: frozen(v) for k, v in x.items()})
    if isinstance(x, (list, tuple)):
        return tuple(frozen(v) for v in x)
    return x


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
