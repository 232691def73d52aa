"""JSON Schema (draft 2020-12) generated from the spec layer's own schema nodes.

:func:`json_schema` walks a node of :mod:`netsim.spec.schema` (``Scalar``, ``List``,
``Map``, ``Obj``, ``Tagged``) and emits the equivalent JSON Schema, so that an editor (the
YAML language server behind VS Code, Neovim and others) can complete keys, show each key's
``doc`` on hover and flag mistakes before anything runs.  There is no hand-kept copy:
allowed names (unit functions, link kinds, site functions, stimulus kinds and any
registry-backed choice such as a relation name) are read from the registries when the
schema is generated, so a user module imported first (``netsim schema network --import
mymodule``) adds its names.

The schema is never stricter than the loader: whatever it rejects, :func:`check` rejects
too.  The loader checks more (cross-references between keys, shapes, sizes; see
``docs/editor.md``), and a few leaf checks JSON Schema cannot state are left to it: a
fraction string's value against a bound (``"1/6"`` is a valid number, its size is not
checked), a zero denominator, non-finite numbers.

Mapping of the nodes:

- ``Scalar("int")`` -> ``integer``; ``"float"`` -> a number *or* a fraction string
  (``pattern``); ``"str"`` -> ``string``, with ``enum`` when it has ``choices``;
  ``"bool"`` -> ``boolean``; ``"any"`` -> no constraint.  Bounds become ``minimum``,
  ``exclusiveMinimum`` and ``maximum``, within the loader's magnitudes (``INT_MAX``,
  ``FLOAT_MAX``; a float's "0 or at least ``FLOAT_TINY``" is a ``not``); ``nullable`` adds
  ``null`` to the types.
- ``List`` -> ``array`` with ``items``, ``minItems`` and ``maxItems`` (``scalar_ok``: or a
  lone item).
- ``Map`` -> ``object`` with ``propertyNames`` (the name pattern) and
  ``additionalProperties`` (the value schema).
- ``Obj`` -> ``object`` with ``properties``, ``required`` (keys without a default) and
  ``additionalProperties: false`` (unless the node is open).
- ``Tagged`` -> ``object`` whose tag has an ``enum`` of the registered names, plus one
  ``if``/``then`` per name: if the tag equals it, the object must match that variant's
  closed schema (its own keys, the common keys, ``additionalProperties: false``); the
  ``then`` branch carries the variant's docstring (a unit function's, a link kind's, a
  stimulus generator's) as its description.

Every node's ``doc`` becomes ``description``; every default that JSON can hold becomes
``default``.
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Callable, Mapping
from typing import Any

from netsim.spec.schema import (
    _FRACTION,
    FLOAT_MAX,
    FLOAT_TINY,
    INT_MAX,
    REQUIRED,
    List,
    Map,
    Node,
    Obj,
    Scalar,
    Tagged,
)

DIALECT = "https://json-schema.org/draft/2020-12/schema"
KINDS = ("network", "config", "sweep")
#: The pattern of a fraction string such as ``"1/6"``: the loader's own regular expression.
FRACTION_PATTERN = _FRACTION.pattern

VariantDoc = Callable[[Tagged, str], str]


def _jsonable(value: Any) -> tuple[bool, Any]:
    """``(True, value as JSON data)`` or ``(False, None)`` when JSON cannot hold it."""
    if isinstance(value, tuple):
        value = list(value)
    if isinstance(value, list):
        out = []
        for v in value:
            ok, v = _jsonable(v)
            if not ok:
                return False, None
            out.append(v)
        return True, out
    if isinstance(value, Mapping):
        out = {}
        for k, v in value.items():
            ok, v = _jsonable(v)
            if not ok or not isinstance(k, str):
                return False, None
            out[k] = v
        return True, out
    if value is None or isinstance(value, (bool, int, str)):
        return True, value
    if isinstance(value, float):
        return (True, value) if math.isfinite(value) else (False, None)
    if hasattr(value, "item") and not isinstance(value, (bytes, str)):  # numpy scalars
        return _jsonable(value.item())
    return False, None


def _annotate(out: dict, node: Node, default: Any = REQUIRED) -> dict:
    doc = getattr(node, "doc", "")
    if doc:
        out["description"] = doc
    if default is not REQUIRED:
        ok, value = _jsonable(default)
        if ok:
            out["default"] = value
    return out


def _types(names: list[str], nullable: bool) -> str | list[str]:
    names = names + (["null"] if nullable else [])
    return names[0] if len(names) == 1 else names


def _scalar(node: Scalar) -> dict:
    out: dict[str, Any] = {}
    t = node.type
    if t == "any":
        return _annotate(out, node, node.default)
    if t == "bool":
        out["type"] = _types(["boolean"], node.nullable)
    elif t == "str":
        out["type"] = _types(["string"], node.nullable)
        if node.choices is not None:
            names = list(node.choices() if callable(node.choices) else node.choices)
            out["enum"] = sorted(names, key=str) + ([None] if node.nullable else [])
    elif t == "int":
        out["type"] = _types(["integer"], node.nullable)
    elif t == "int_quantity":
        # A whole number, or an expression over stimulus quantities.
        out["type"] = _types(["integer", "string"], node.nullable)
    elif t == "quantity":
        # A number, a fraction string, or an expression over stimulus quantities.
        out["type"] = _types(["number", "string"], node.nullable)
    elif t == "float":
        # A number, or a string such as "1/6": `pattern` applies to strings only and the
        # bounds to numbers only, so one schema states both.
        out["type"] = _types(["number", "string"], node.nullable)
        out["pattern"] = FRACTION_PATTERN
    else:  # pragma: no cover - schema bug
        raise AssertionError(f"unknown scalar type {t}")
    if t in ("int", "float", "quantity", "int_quantity"):
        # The loader's magnitude bounds (schema.check_number) hold for every number slot.
        big = node.magnitude if node.magnitude is not None else (
            INT_MAX if t in ("int", "int_quantity") else FLOAT_MAX)
        if node.minimum is not None:
            out["minimum"] = max(node.minimum, -big)
        elif node.exclusive_minimum is None:
            out["minimum"] = -big
        if node.exclusive_minimum is not None:
            out["exclusiveMinimum"] = node.exclusive_minimum
        out["maximum"] = big if node.maximum is None else min(node.maximum, big)
        if t in ("float", "quantity"):  # 0, or a magnitude of at least FLOAT_TINY
            out["not"] = {"type": "number", "exclusiveMinimum": -FLOAT_TINY,
                          "exclusiveMaximum": FLOAT_TINY, "not": {"const": 0}}
    return _annotate(out, node, node.default)


def _object(fields: Mapping[str, Node], convert: Callable[[Node], dict],
            closed: bool) -> dict:
    out: dict[str, Any] = {"properties": {k: convert(v) for k, v in fields.items()}}
    required = [k for k, v in fields.items() if getattr(v, "default", REQUIRED) is REQUIRED]
    if required:
        out["required"] = required
    if closed:
        out["additionalProperties"] = False
    return out


def default_variant_doc(node: Tagged, name: str) -> str:
    """The docstring of variant ``name`` of ``node``, read from its registry.

    Unit functions and link kinds give their registered docstrings, stimulus kinds the
    generator's; any other tagged node gives ``""``.

    Examples
    --------
    >>> from netsim.spec.network import UNIT
    >>> default_variant_doc(UNIT, "p_unit").startswith("Feldman & Ballard's P-unit")
    True
    """
    from netsim.registry import _ensure_builtins
    from netsim.spec import config, network

    _ensure_builtins()
    if node is network.UNIT:
        from netsim.registry import UNIT_FUNCTIONS

        info = UNIT_FUNCTIONS.get(name)
        return _prose(info.doc) if info else ""
    if node is network.LINK:
        from netsim.registry import LINK_KINDS

        info = LINK_KINDS.get(name)
        return _prose(info.doc) if info else ""
    if node is config.CONFIG.fields["stimulus"]:
        from netsim.stimuli import STIMULI

        fn = STIMULI.get(name)
        return _prose(fn.__doc__) if fn else ""
    from netsim.sweep.spec import SWEEP

    if node is SWEEP.fields["point"]:
        from netsim.sweep.points import POINT_FUNCTIONS

        info = POINT_FUNCTIONS.get(name)
        return _prose(info.doc) if info else ""
    return ""


def _prose(doc: str | None) -> str:
    r"""A docstring without its numpydoc ``Examples`` section: an editor tooltip wants the
    description and the parameters, not doctests.

    Examples
    --------
    >>> _prose("Sum of a and b.\n\n    Examples\n    --------\n    >>> add(1, 2)\n    3\n")
    'Sum of a and b.'
    """
    lines = inspect.cleandoc(doc or "").splitlines()
    for i in range(len(lines) - 1):
        under = lines[i + 1].strip()
        if lines[i].strip() == "Examples" and len(under) >= 3 and set(under) == {"-"}:
            lines = lines[:i]
            break
    return "\n".join(lines).strip()


def _first_line(text: str) -> str:
    """The first paragraph of a docstring, on one line."""
    return " ".join(text.strip().split("\n\n")[0].split()) if text else ""


def _tagged(node: Tagged, convert: Callable[[Node], dict], variant_doc: VariantDoc) -> dict:
    variants = node.variants()
    names = sorted(variants)
    docs = {name: variant_doc(node, name) for name in names}
    tag: dict[str, Any] = {"type": "string", "enum": names}
    if node.tag_doc:
        tag["description"] = node.tag_doc
    if node.tag_default is not None:
        tag["default"] = node.tag_default
    if any(docs.values()):
        # Shown beside each name in completion lists by the YAML language server.
        tag["enumDescriptions"] = [_first_line(docs[n]) for n in names]
    out: dict[str, Any] = {
        "type": _types(["object"], node.nullable),
        "properties": {node.tag: tag, **{k: convert(v) for k, v in node.common.items()}},
    }
    if node.tag_default is None:
        out["required"] = [node.tag]
    branches = []
    for name in names:
        # The same key set the loader builds: tag, then common keys, then the variant's
        # (a variant key of the same name replaces a common one).
        fields = {node.tag: None, **node.common, **variants[name]}
        then = _object({k: v for k, v in fields.items() if v is not None}, convert, True)
        if fields[node.tag] is None:
            then["properties"] = {node.tag: {"const": name}, **then["properties"]}
        if docs[name]:
            then["description"] = docs[name]
        branches.append({"if": {"properties": {node.tag: {"const": name}},
                                "required": [node.tag]}, "then": then})
        if name == node.tag_default:
            branches.append({"if": {"not": {"required": [node.tag]}}, "then": then})
    if branches:
        out["allOf"] = branches
    return _annotate(out, node, node.default)


def json_schema(node: Node, *, variant_doc: VariantDoc = default_variant_doc) -> dict:
    """The JSON Schema (draft 2020-12) of a spec-layer schema node.

    Parameters
    ----------
    node : Node
        A :class:`~netsim.spec.schema.Scalar`, ``List``, ``Map``, ``Obj`` or ``Tagged``.
    variant_doc : callable, optional
        ``variant_doc(tagged_node, name) -> str``: the description of one variant of a
        tagged node; by default the registry's docstring (:func:`default_variant_doc`).

    Returns
    -------
    dict
        JSON data (no ``$schema`` key; see :func:`document_schema`).

    Examples
    --------
    >>> from netsim.spec.schema import Obj, Scalar
    >>> json_schema(Obj({"bins": Scalar("int", exclusive_minimum=0, doc="Bins.")}))
    ... # doctest: +NORMALIZE_WHITESPACE
    {'type': 'object', 'properties': {'bins': {'type': 'integer', 'exclusiveMinimum': 0,
    'maximum': 9007199254740992, 'description': 'Bins.'}}, 'required': ['bins'],
    'additionalProperties': False}
    """

    def convert(n: Node) -> dict:
        return json_schema(n, variant_doc=variant_doc)

    if isinstance(node, Scalar):
        return _scalar(node)
    if isinstance(node, List):
        array = {"type": _types(["array"], node.nullable), "items": convert(node.item)}
        if node.min_items:
            array["minItems"] = node.min_items
        if node.max_items is not None:
            array["maxItems"] = node.max_items
        if node.scalar_ok:  # the loader also takes a lone (non-mapping) item
            array = {"anyOf": [array, convert(node.item)]}
        return _annotate(array, node, node.default)
    if isinstance(node, Map):
        out = {"type": _types(["object"], node.nullable),
               "propertyNames": {"pattern": node.editor_key_pattern or node.key_pattern},
               "additionalProperties": convert(node.value)}
        return _annotate(out, node, node.default)
    if isinstance(node, Obj):
        out = {"type": _types(["object"], node.nullable),
               **_object(node.fields, convert, not node.open)}
        return _annotate(out, node, node.default)
    if isinstance(node, Tagged):
        return _tagged(node, convert, variant_doc)
    raise AssertionError(f"unknown schema node {node!r}")  # pragma: no cover


def _root(kind: str) -> Node:
    if kind == "network":
        from netsim.spec.network import NETWORK

        return NETWORK
    if kind == "config":
        from netsim.spec.config import CONFIG

        return CONFIG
    if kind == "sweep":
        from netsim.sweep.spec import SWEEP

        return SWEEP
    raise ValueError(f"unknown schema {kind!r}; expected one of {', '.join(KINDS)}")


def document_schema(kind: str) -> dict:
    """The schema of a whole ``network``, ``config`` or ``sweep`` file, with ``$schema`` and a
    title.

    Examples
    --------
    >>> s = document_schema("network")
    >>> s["$schema"], sorted(s["required"]), s["else"]["required"]
    ('https://json-schema.org/draft/2020-12/schema', ['name'], ['populations'])
    >>> "p_unit" in s["properties"]["populations"]["additionalProperties"][
    ...     "properties"]["unit"]["properties"]["function"]["enum"]
    True
    """
    from netsim.registry import _ensure_builtins

    _ensure_builtins()
    body = json_schema(_root(kind))
    if kind == "network":
        # A network that extends another may leave its populations to the base
        # (netsim.spec.expand); the loader checks the merged network.
        body["required"] = [k for k in body["required"] if k != "populations"]
        body["if"] = {"required": ["extends"]}
        # ... and remove a base entry with null; a network of its own may not.
        entries = {}
        for section in ("populations", "links"):
            sub = body["properties"].get(section, {})
            entry = sub.get("additionalProperties")
            if isinstance(entry, dict) and entry.get("type") == "object":
                # An object's keywords (properties, required) pass a null by themselves.
                entry["type"] = ["object", "null"]
                entries[section] = {"additionalProperties": {"type": "object"}}
        body["else"] = {"required": ["populations"], "properties": entries}
    return {
        "$schema": DIALECT,
        "title": f"netsim {kind} file",
        "$comment": f"Generated from netsim's spec layer by `netsim schema {kind}`; do not "
                    f"edit by hand.",
        **body,
    }


def schema_text(kind: str) -> str:
    """:func:`document_schema` as deterministic JSON text (2-space indent, final newline).

    Examples
    --------
    >>> import json
    >>> text = schema_text("config")
    >>> json.loads(text)["$schema"]
    'https://json-schema.org/draft/2020-12/schema'
    >>> text.splitlines()[1], text.endswith("}\\n"), text == schema_text("config")
    ('  "$schema": "https://json-schema.org/draft/2020-12/schema",', True, True)
    """
    return json.dumps(document_schema(kind), indent=2, ensure_ascii=False,
                      allow_nan=False) + "\n"


def schema_line(kind: str, schema_path: str) -> str:
    """The first line that points the YAML language server at a schema file.

    Examples
    --------
    >>> schema_line("network", "../schemas/network.schema.json")
    '# yaml-language-server: $schema=../schemas/network.schema.json'
    """
    if kind not in KINDS:
        raise ValueError(f"unknown schema {kind!r}")
    return f"# yaml-language-server: $schema={schema_path}"


def schema_file_name(kind: str) -> str:
    """``network`` -> ``network.schema.json``.

    Examples
    --------
    >>> schema_file_name("network"), schema_file_name("config")
    ('network.schema.json', 'config.schema.json')
    >>> schema_file_name("netwrk")
    Traceback (most recent call last):
    ...
    ValueError: unknown schema 'netwrk'
    """
    if kind not in KINDS:
        raise ValueError(f"unknown schema {kind!r}")
    return f"{kind}.schema.json"


def import_modules(names) -> None:
    """Import user modules (names, or paths of ``.py`` files) so that the unit functions,
    link kinds and relations they register appear in the schema.

    A module name is looked up with the working directory first on ``sys.path``, as
    ``python -m`` would.  A module that cannot be imported is a user error.

    Raises
    ------
    NetsimError
        ``key="--import"``, naming the module and the reason.

    Examples
    --------
    >>> import_modules(["netsim.builder.units"])
    >>> import_modules(["no_such_module_xyz"])
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: --import: cannot import 'no_such_module_xyz': \
ModuleNotFoundError: No module named 'no_such_module_xyz'
    """
    import importlib
    import importlib.util
    import os
    import sys
    from pathlib import Path

    from netsim.errors import NetsimError

    for name in names:
        try:
            if name.endswith(".py"):
                path = Path(name)
                if not path.is_file():
                    raise NetsimError("file does not exist; expected a Python module",
                                      file=name, key="--import")
                spec = importlib.util.spec_from_file_location(path.stem, path)
                module = importlib.util.module_from_spec(spec)
                sys.modules.setdefault(path.stem, module)
                spec.loader.exec_module(module)
            else:
                if os.getcwd() not in sys.path and "" not in sys.path:
                    sys.path.insert(0, os.getcwd())
                importlib.import_module(name)
        except NetsimError:
            raise
        except Exception as exc:  # a user module's own failure is the user's to fix
            raise NetsimError(f"cannot import '{name}': {type(exc).__name__}: {exc}",
                              key="--import") from None


def write_schema(kind: str, path) -> None:
    """Write :func:`schema_text` to ``path`` atomically (temp file + rename).

    The file gets the usual permissions of a new file (``0o666`` less the umask), not the
    private ones of a temporary file.

    Examples
    --------
    >>> import tempfile, pathlib, json
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "network.schema.json"
    >>> write_schema("network", p)
    >>> json.loads(p.read_text())["title"]
    'netsim network file'
    """
    from pathlib import Path

    from netsim import atomic

    path = Path(path)
    atomic.write_text(path, schema_text(kind))
