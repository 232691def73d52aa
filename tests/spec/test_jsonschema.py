"""The JSON Schema generated from the spec layer: valid, fresh, and never stricter than the
loader (whatever the schema rejects, ``netsim validate`` rejects)."""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import zlib
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, run_subprocess, write
from hypothesis import given, settings
from hypothesis import strategies as st
from jsonschema import Draft202012Validator

from netsim import registry
from netsim.errors import NetsimError
from netsim.spec.jsonschema import (
    DIALECT,
    FRACTION_PATTERN,
    document_schema,
    json_schema,
    schema_line,
    schema_text,
)
from netsim.spec.network import network_from_data
from netsim.spec.schema import List, Map, Obj, Scalar, Tagged, check
from netsim.spec.yamlio import load_yaml

KINDS = ("network", "config", "sweep")
FOLDERS = {"network": "networks", "config": "configs", "sweep": "configs/sweeps"}
SHIPPED = [(kind, p) for kind in KINDS for p in sorted((ROOT / FOLDERS[kind]).rglob("*.yaml"))
           if kind != "config" or p.parent.name != "sweeps"]
BROKEN = ROOT / "tests" / "cli" / "broken"


def _id(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


@pytest.fixture(scope="module")
def validators():
    return {k: Draft202012Validator(document_schema(k)) for k in KINDS}


def _errors(validator, data) -> list[str]:
    return [f"{e.json_path}: {e.message}" for e in validator.iter_errors(data)]


def _loader_rejects(path: Path) -> str | None:
    """The error line ``netsim validate PATH`` prints, or None when it passes.

    Run in-process through the CLI itself, so the test follows whatever ``validate``
    checks (networks: loaded and sized; configs: loaded and built, stimulus included).
    """
    import contextlib
    import io

    from netsim.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(["validate", str(path)])
    if rc == 0:
        return None
    assert rc == 2, err.getvalue()
    return err.getvalue().strip()


def _kind_of(path: Path) -> str:
    """Network or config, as ``netsim validate`` decides."""
    from netsim.cli.main import _is_network

    return "network" if _is_network(str(path)) else "config"


# ------------------------------------------------------------------- the schemas


@pytest.mark.parametrize("kind", KINDS)
def test_schema_is_valid_draft_2020_12(kind):
    schema = document_schema(kind)
    assert schema["$schema"] == DIALECT
    Draft202012Validator.check_schema(schema)
    assert json.loads(schema_text(kind)) == schema


@pytest.mark.parametrize("kind,path", SHIPPED, ids=[_id(p) for _, p in SHIPPED])
def test_shipped_file_validates_against_schema(kind, path, validators):
    data, _ = load_yaml(path)
    errors = _errors(validators[kind], data)
    assert not errors, f"{_id(path)} does not validate against the {kind} schema: {errors}"


@pytest.mark.parametrize("kind,path", SHIPPED, ids=[_id(p) for _, p in SHIPPED])
def test_shipped_file_starts_with_schema_line(kind, path):
    schema_file = ROOT / "schemas" / f"{kind}.schema.json"
    ref = Path(os.path.relpath(schema_file, path.parent)).as_posix()
    expected = schema_line(kind, ref)
    first = path.read_text(encoding="utf-8").split("\n", 1)[0]
    assert first == expected, (
        f"{_id(path)}: its first line must be\n    {expected}\nso that editors find the "
        f"{kind} schema; found {first!r}. Add that line at the top of the file.")
    assert (path.parent / ref).resolve() == schema_file.resolve()


@pytest.mark.parametrize("kind", KINDS)
def test_committed_schema_is_fresh(kind):
    # A fresh interpreter: only the built-in registrations (tests register their own).
    proc = run_subprocess("schema", kind)
    assert proc.returncode == 0, proc.stderr
    committed = ROOT / "schemas" / f"{kind}.schema.json"
    hint = (f"schemas/{kind}.schema.json is stale (or missing); regenerate it with: "
            f"netsim schema {kind} --out schemas/{kind}.schema.json")
    assert committed.is_file(), hint
    assert committed.read_text(encoding="utf-8") == proc.stdout, hint


def test_schema_out_writes_the_printed_text(tmp_path):
    out = tmp_path / "n.json"
    proc = run_subprocess("schema", "network", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert out.read_text(encoding="utf-8") == run_subprocess("schema", "network").stdout
    assert not [p for p in tmp_path.iterdir() if p.name != "n.json"]  # no temp file left
    proc = run_subprocess("schema", "network", "--out", tmp_path / "no" / "n.json")
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_schema_command_needs_no_jsonschema():
    # `jsonschema` is only a test dependency: `netsim schema` must run without it.
    import subprocess
    import sys

    code = ("import sys; sys.modules['jsonschema'] = None\n"  # any import of it now fails
            "from netsim.cli.main import main\n"
            "sys.exit(main(['schema', 'config']))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["title"] == "netsim config file"
    assert "jsonschema" not in proc.stderr


# ------------------------------------------------------ what the schema says


def _unit_schema(schema: dict) -> dict:
    return schema["properties"]["populations"]["additionalProperties"]["properties"]["unit"]


def _link_schema(schema: dict) -> dict:
    return schema["properties"]["links"]["additionalProperties"]


def _branch(tagged: dict, tag: str, name: str) -> dict:
    for b in tagged["allOf"]:
        if b["if"].get("properties", {}).get(tag) == {"const": name}:
            return b["then"]
    raise AssertionError(f"no branch for {tag}={name}")


def test_schema_carries_docs_defaults_and_registry_names():
    from netsim.builder.units.horn_schunck import horn_schunck
    from netsim.spec.network import NETWORK

    s = document_schema("network")
    unit = _unit_schema(s)
    assert unit["type"] == ["object", "null"]  # a population may have no unit function
    names = unit["properties"]["function"]["enum"]
    assert names == registry.unit_function_names()
    hs = _branch(unit, "function", "horn_schunck")
    assert hs["additionalProperties"] is False
    assert hs["properties"]["lambda"]["default"] == 10.0
    assert hs["properties"]["lambda"]["exclusiveMinimum"] == 0.0
    assert hs["properties"]["lambda"]["description"] == \
        registry.UNIT_FUNCTIONS["horn_schunck"].params["lambda"].doc
    assert hs["description"].startswith(horn_schunck.__doc__.strip().split("\n")[0])
    assert _link_schema(s)["properties"]["kind"]["enum"] == registry.link_kind_names()
    site = s["properties"]["populations"]["additionalProperties"]["properties"]["sites"]
    assert site["additionalProperties"]["properties"]["function"]["enum"] == \
        sorted(registry.SITE_FUNCTIONS)
    assert s["properties"]["dtype"]["description"] == NETWORK.fields["dtype"].doc
    assert s["properties"]["links"]["default"] == {}
    c = document_schema("config")
    from netsim.stimuli import STIMULI

    assert c["properties"]["stimulus"]["properties"]["kind"]["enum"] == sorted(STIMULI)


def test_every_doc_becomes_a_description():
    # Walk the DSL and the JSON Schema side by side: every non-empty doc is there.
    from netsim.spec.config import CONFIG
    from netsim.spec.network import NETWORK

    seen = []

    def walk(node, js):
        if node.doc:
            assert js.get("description") == node.doc, (node, js)
            seen.append(node.doc)
        if isinstance(node, List):
            walk(node.item, js.get("items") or js["anyOf"][0]["items"])
        elif isinstance(node, Map):
            walk(node.value, js["additionalProperties"])
        elif isinstance(node, Obj):
            for k, sub in node.fields.items():
                walk(sub, js["properties"][k])
        elif isinstance(node, Tagged):
            for k, sub in node.common.items():
                walk(sub, js["properties"][k])
            for name, fields in node.variants().items():
                then = _branch(js, node.tag, name)
                for k, sub in fields.items():
                    walk(sub, then["properties"][k])

    walk(NETWORK, json_schema(NETWORK))
    walk(CONFIG, json_schema(CONFIG))
    assert len(seen) > 40


@pytest.mark.parametrize("value,ok", [
    ([0.25, "1/4", " -1 / 6 ", "2.5/5", 1], True),
    (["1/x"], False), (["one"], False), ([True], False), ([[1]], False)])
def test_fraction_strings_are_numbers(value, ok, validators):
    data, _ = load_yaml(ROOT / "networks" / "horn_schunck.yaml")
    data = copy.deepcopy(data)
    n = len(value)
    data["links"]["avg"]["offsets"] = data["links"]["avg"]["offsets"][:n]
    data["links"]["avg"]["weights"] = value
    assert (not _errors(validators["network"], data)) is ok
    try:
        network_from_data(data)
        loader_ok = True
    except NetsimError:
        loader_ok = False
    assert loader_ok is ok


def test_variant_keys_are_closed_per_variant(validators):
    # lambda belongs to horn_schunck: under p_unit both the schema and the loader refuse it.
    data = {"name": "t", "populations": {"a": {
        "kind": "retinotopic", "unit": {"function": "p_unit", "lambda": 1.0}}}}
    assert _errors(validators["network"], data)
    with pytest.raises(NetsimError, match="lambda: unknown key"):
        network_from_data(data)
    data["populations"]["a"]["unit"] = {"function": "p_unit", "beta": "1/2"}
    assert not _errors(validators["network"], data)
    network_from_data(data)
    data["populations"]["a"]["unit"] = None
    assert not _errors(validators["network"], data)
    network_from_data(data)


# ------------------------------------------- registries -> schema's allowed values


@pytest.fixture
def registered():
    """A unit function and a link kind registered for one test, then removed."""
    from netsim.builder.links.base import LinkFamily

    unit_name, link_name = "zz_test_schema_unit", "zz_test_schema_link"

    @registry.unit_function(unit_name, fields=("output",),
                            params={"gain": Scalar("float", default=2.0, minimum=0.0,
                                                   doc="Gain of the test unit.")})
    def _unit(ctx):
        """A unit registered by test_schema."""
        ctx.out[ctx.index("output")] = 0.0

    @registry.link_kind(link_name, params={"reach": Scalar("int", minimum=1,
                                                           doc="Reach of the test link.")})
    class _Link(LinkFamily):
        """A link kind registered by test_schema."""

    try:
        yield unit_name, link_name
    finally:
        registry.UNIT_FUNCTIONS.pop(unit_name, None)
        registry.LINK_KINDS.pop(link_name, None)


def test_registered_unit_function_and_link_kind_appear(registered):
    unit_name, link_name = registered
    s = document_schema("network")
    assert unit_name in _unit_schema(s)["properties"]["function"]["enum"]
    assert link_name in _link_schema(s)["properties"]["kind"]["enum"]
    gain = _branch(_unit_schema(s), "function", unit_name)["properties"]["gain"]
    assert gain["description"] == "Gain of the test unit." and gain["minimum"] == 0.0
    reach = _branch(_link_schema(s), "kind", link_name)
    assert "reach" in reach["required"]
    v = Draft202012Validator(s)
    doc = {"name": "t", "populations": {
        "a": {"kind": "retinotopic", "fields": ["output"],
              "unit": {"function": unit_name, "gain": 3},
              "sites": {"in": {}}}},
        "links": {"self": {"kind": link_name, "from": "a", "to": "a.in", "reach": 2}}}
    assert not _errors(v, doc)
    network_from_data(doc)
    for path, bad in [(("links", "self", "reach"), 0), (("populations", "a", "unit", "gain"),
                                                         -1.0)]:
        broken = copy.deepcopy(doc)
        node = broken
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = bad
        assert _errors(v, broken)
        with pytest.raises(NetsimError):
            network_from_data(broken)
    # Cleaned up afterwards: the names go with the registrations.


def test_registrations_are_gone_after_cleanup():
    s = document_schema("network")
    assert "zz_test_schema_unit" not in _unit_schema(s)["properties"]["function"]["enum"]


def _enums(js, out):
    if isinstance(js, dict):
        if isinstance(js.get("enum"), list):
            out.append(js["enum"])
        for v in js.values():
            _enums(v, out)
    elif isinstance(js, list):
        for v in js:
            _enums(v, out)
    return out


def _relations():
    """The relation registry (``netsim.relations``), or None where there is none."""
    try:
        import netsim.relations as rel
    except ImportError:
        return None
    return rel if hasattr(rel, "RELATIONS") and hasattr(rel, "relation") else None


def test_registered_relation_appears():
    rel = _relations()
    if rel is None:
        pytest.skip("no relation registry (netsim.relations) yet")
    registry._ensure_builtins()
    before = set(rel.RELATIONS)
    lists = [e for e in _enums(document_schema("network"), []) if before <= set(e)]
    assert lists, ("netsim.relations.RELATIONS exists but no key of the network schema "
                   "lists its names: give the relation parameter choices=relation_names")
    name = "zz_test_schema_relation"

    @rel.relation(name, inputs=("value",))
    def _rel(src, space, params):
        """A relation registered by test_schema."""
        return rel.Votes((src.values[0][:, None],))

    try:
        s = document_schema("network")
        lists = [e for e in _enums(s, []) if before <= set(e)]
        assert lists and all(name in e for e in lists)
        if "constraint" in registry.LINK_KINDS:
            branch = _branch(_link_schema(s), "kind", "constraint")
            assert name in branch["properties"]["relation"]["enum"]
            # and a network naming it validates against the schema
            doc = {"name": "t", "populations": {
                "a": {"kind": "value", "axis": {"name": "x", "range": [0, 1], "bins": 3},
                      "fields": ["output"]},
                "b": {"kind": "value", "axis": {"name": "y", "range": [0, 1], "bins": 3},
                      "fields": ["output"], "sites": {"votes": {}}}},
                "links": {"v": {"kind": "constraint", "from": "a", "to": "b.votes",
                                "relation": name, "fields": ["output"]}}}
            assert not _errors(Draft202012Validator(s), doc)
            doc["links"]["v"]["relation"] = name + "x"
            assert _errors(Draft202012Validator(s), doc)
    finally:
        rel.RELATIONS.pop(name, None)
    after = [e for e in _enums(document_schema("network"), []) if before <= set(e)]
    assert after and not any(name in e for e in after)  # gone with its registration


def test_schema_import_option_adds_user_registrations(tmp_path):
    write(tmp_path / "my_units.py", """
        from netsim.registry import unit_function
        from netsim.spec.schema import Scalar

        @unit_function("zz_user_unit", fields=("output",),
                       params={"k": Scalar("float", default=1.0, doc="User k.")})
        def zz_user_unit(ctx):
            '''A user unit.'''
            ctx.out[0] = ctx.params["k"]
    """)

    def names(*extra):
        proc = run_subprocess("schema", "network", *extra, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
        return _unit_schema(json.loads(proc.stdout))["properties"]["function"]["enum"]

    assert "zz_user_unit" not in names()
    assert "zz_user_unit" in names("--import", "my_units")  # found in the working dir
    assert "zz_user_unit" in names("--import", str(tmp_path / "my_units.py"))
    proc = run_subprocess("schema", "network", "--import", "no_such_module_zz", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "netsim: error: --import: cannot import 'no_such_module_zz': ModuleNotFoundError: "
        "No module named 'no_such_module_zz'"]


# --------------------------------- schema vs loader: the node-level property

_CHOICES = ("alpha", "beta")
NODES = {
    "int": Scalar("int", minimum=-2, maximum=5),
    "float": Scalar("float", exclusive_minimum=0.0, maximum=10.0),
    "float_nullable": Scalar("float", nullable=True),
    "str_choices_nullable": Scalar("str", choices=_CHOICES, nullable=True),
    "str_registry": Scalar("str", choices=lambda: list(_CHOICES)),
    "bool": Scalar("bool"),
    "pair": List(Scalar("int"), min_items=2, max_items=2),
    "scalar_ok": List(Scalar("str"), scalar_ok=True, min_items=1),
    "map": Map(Scalar("int")),
    "obj": Obj({"a": Scalar("int"), "b": Scalar("str", default="x")}),
    "open_obj": Obj({"a": Scalar("int")}, open=True),
    "tagged": Tagged("kind", lambda: {"alpha": {"n": Scalar("int", default=1)},
                                      "beta": {"s": Scalar("str")}},
                     common={"doc": Scalar("str", default="")}, tag_default="alpha",
                     nullable=True),
}

_leaf = st.one_of(
    st.none(), st.booleans(), st.integers(-5, 12), st.floats(allow_nan=True),
    st.sampled_from(["1/6", " 3 / 4 ", "-1/2", "20/1", "1/0", "x", "", "alpha", "beta",
                     "gamma", "a", "A_1", "1a"]),
    st.text(max_size=4),
)
_keys = st.sampled_from(["a", "b", "n", "s", "kind", "doc", "zz", "1a", "A_1"])
_values = st.recursive(_leaf, lambda inner: st.one_of(
    st.lists(inner, max_size=3), st.dictionaries(_keys, inner, max_size=3)), max_leaves=6)


def _known_gap(value) -> bool:
    """Values only the loader can refuse: non-finite numbers and fraction strings (their
    size against a bound, a zero denominator) anywhere inside ``value``."""
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, str):
        import re

        return re.match(FRACTION_PATTERN, value) is not None
    if isinstance(value, list):
        return any(_known_gap(v) for v in value)
    if isinstance(value, dict):
        return any(_known_gap(v) for v in value.values())
    return False


def _loader_ok(value, node) -> bool:
    try:
        check(copy.deepcopy(value), node)
    except NetsimError:
        return False
    return True


@pytest.mark.parametrize("name", list(NODES))
@settings(max_examples=150, deadline=None)
@given(value=_values)
def test_schema_and_loader_agree_on_one_node(name, value):
    node = NODES[name]
    schema_ok = Draft202012Validator(json_schema(node)).is_valid(value)
    loader_ok = _loader_ok(value, node)
    # Never stricter than the loader ...
    assert schema_ok or not loader_ok, f"schema rejects {value!r} that the loader takes"
    # ... and no looser either, but for what JSON Schema cannot state.
    if not _known_gap(value):
        assert loader_ok or not schema_ok, f"schema takes {value!r} that the loader refuses"


@pytest.mark.parametrize("name,value,ok", [
    ("tagged", {"n": 3}, True),                       # the tag's default variant
    ("tagged", {"kind": "beta", "s": "q"}, True),
    ("tagged", {"kind": "beta", "n": 3, "s": "q"}, False),  # n is alpha's
    ("tagged", {"kind": "beta"}, False),               # s required
    ("tagged", {"kind": "gamma"}, False),
    ("tagged", None, True),
    ("scalar_ok", "alpha", True),
    ("scalar_ok", [], False),
    ("map", {"1a": 1}, False),
    ("open_obj", {"a": 1, "zz": [1]}, True),
    ("obj", {"b": "y"}, False),
    ("int", 3.0, True),
    ("int", True, False),
    ("float", "1/6", True),
    ("float", 0, False),
    ("str_choices_nullable", None, True),
])
def test_schema_and_loader_agree_on_chosen_values(name, value, ok):
    node = NODES[name]
    assert Draft202012Validator(json_schema(node)).is_valid(value) is ok
    assert _loader_ok(value, node) is ok


# ------------------------------ schema vs loader: the broken-input corpus


def _corpus():
    if not BROKEN.is_dir():
        return []
    return sorted(p for p in BROKEN.rglob("*") if p.suffix in (".yaml", ".yml"))


_CORPUS = _corpus()


@pytest.mark.parametrize("path", _CORPUS or [None],
                         ids=[_id(p) for p in _CORPUS] or ["no-corpus"])
def test_schema_rejects_only_what_the_loader_rejects_on_corpus(path, validators):
    if path is None:
        pytest.skip("tests/cli/broken/ holds no YAML files")
    try:
        data, _ = load_yaml(path)
    except NetsimError:
        return  # not even YAML: the loader refuses it, and no schema applies
    kind = _kind_of(path)
    errors = _errors(validators[kind], data)
    if errors:
        assert _loader_rejects(path) is not None, (
            f"{_id(path)}: the {kind} schema rejects it ({errors[0]}) but netsim validate "
            f"accepts it")


# --------------------- schema vs loader: mutants of the shipped files

_REPLACEMENTS = (None, True, -1, 0, 2.5, "1/6", "zz_name", [], [1, 2], {"zz": 1})


def _paths(data, path=()):
    yield path, data
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, path + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, path + (i,))


def _set(data, path, value=None, delete=False):
    """``data`` with the value at ``path`` replaced (or deleted): the containers along the
    path are copied, the rest is shared with ``data`` (a deep copy per mutant was most of
    the mutant tests' time).  Sound while nothing modifies its input, which
    :func:`_mutation_runs` checks for every file."""
    out = copy.copy(data)
    node = out
    for k in path[:-1]:
        node[k] = copy.copy(node[k])
        node = node[k]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = copy.deepcopy(value)
    return out


def _pattern(path, data=None) -> str:
    """The kind of place ``path`` is: list indices as ``*``, and a population's or link's
    name as what decides its schema (its kind and unit function or relation), so that the
    same key of two entries of one kind (``omega_1``, ``omega_2`` of a foreach over bodies)
    is one kind of edit."""
    keys = ["*" if isinstance(k, int) else str(k) for k in path]
    if data is not None and len(path) >= 2 and path[0] in ("populations", "links"):
        entry = (data.get(path[0]) or {}).get(path[1])
        if isinstance(entry, dict):
            unit = entry.get("unit")
            how = unit.get("function") if isinstance(unit, dict) else entry.get("relation")
            keys[1] = f"<{entry.get('kind')}:{how}>"
    return ".".join(keys)


def mutants(data):
    """Every document one edit away from ``data``: each value replaced by each of
    :data:`_REPLACEMENTS` (and a misspelling of each string), each key deleted, an
    unknown key added to each mapping.

    Yields ``(kind of edit, description, make, path edited)``, ``make()`` building the
    document (a deep copy: built only for the edits a test keeps); the kind names the key
    path with list indices as ``*`` and the edit, so that tests can try each kind once
    across many files (their run time then grows with the number of distinct keys, not of
    files).
    """
    for path, value in _paths(data):
        pat = _pattern(path, data)
        if isinstance(value, dict):
            yield (pat, "add"), f"{path} += zz_unknown", (
                (lambda p=path, v=value: _set(data, p, {**v, "zz_unknown": 1})) if path
                else (lambda v=value: {**v, "zz_unknown": 1})), path + ("zz_unknown",)
        if not path:
            continue
        if isinstance(path[-1], str):
            yield ((pat, "del"), f"del {path}", lambda p=path: _set(data, p, delete=True),
                   path)
        for r in _REPLACEMENTS:
            if r != value or type(r) is not type(value):
                yield (pat, repr(r)), f"{path} = {r!r}", lambda p=path, r=r: _set(data, p, r), \
                    path
        if isinstance(value, str):
            yield ((pat, "misspelt"), f"{path} = {value + 'x'!r}",
                   lambda p=path, v=value: _set(data, p, v + "x"), path)


def _subschema(schema: dict, path) -> dict | None:
    """The schema of the value at ``path`` through ``properties``, ``additionalProperties``
    and ``items``; None where that needs a variant (an if/then branch)."""
    for key in path:
        if isinstance(key, int) and isinstance(schema.get("items"), dict):
            schema = schema["items"]
        elif key in schema.get("properties", {}):
            schema = schema["properties"][key]
        elif isinstance(schema.get("additionalProperties"), dict):
            schema = schema["additionalProperties"]
        else:
            return None
    return schema


def _local_validator(schema: dict, validators: dict, doc, changed):
    """A validator and the part of ``doc`` it must check after an edit at ``changed``.

    The document was valid before the edit, and these schemas constrain each value only
    through its own keys, so the edited document is valid iff the subtree two levels up
    from the edit still is (a population, a link, a config section): far cheaper to
    check than the whole document.  The exception is a whole entry of a network's
    ``populations`` or ``links``: whether it may be null (removing a base entry) depends on
    the document's ``extends``, so such an edit is checked on the whole document.
    """
    if len(changed) <= 2 and changed[:1] in (("populations",), ("links",)):
        return None, doc
    root = tuple(changed[:max(0, min(2, len(changed) - 1))])
    while root:
        sub = _subschema(schema, root)
        if sub is not None:
            node = doc
            for k in root:
                node = node[k]
            key = (id(schema), root)
            if key not in validators:
                validators[key] = Draft202012Validator(sub)
            return validators[key], node
        root = root[:-1]
    return None, doc


def _mutant_rejected(validator, cache, doc, changed) -> bool:
    local, part = _local_validator(validator.schema, cache, doc, changed)
    return not (local or validator).is_valid(part)


#: The network mutants are tried in this many parts, each its own test, so that the test
#: workers share them (about two minutes on one core at load 10 in one piece).
NETWORK_SHARDS = 4


def _shard(edit) -> int:
    return zlib.crc32(repr(edit).encode()) % NETWORK_SHARDS


def _mutation_runs(kind, validators, shard: int | None = None):
    """``(file, description, document, schema rejects it)`` for each kind of edit, once;
    with ``shard``, only the kinds of edit :func:`_shard` gives that number (the shards
    together are every kind, each once)."""
    v = validators[kind]
    cache: dict = {}
    seen = set()
    for path in (p for k, p in SHIPPED if k == kind):
        data, _ = load_yaml(path)
        pristine = copy.deepcopy(data)
        assert not _errors(v, data)
        for edit, what, make, changed in mutants(data):
            if edit in seen or (shard is not None and _shard(edit) != shard):
                continue
            seen.add(edit)
            doc = make()
            yield path, what, doc, _mutant_rejected(v, cache, doc, changed)
        # The mutants share what they did not edit with ``data``: had a validator or the
        # loader modified a document, the later mutants would not be one edit away.
        assert data == pristine, f"{_id(path)}: a mutant's check modified the document"


def test_local_validation_matches_whole_document(validators):
    # The shortcut of _mutant_errors agrees with validating the whole document.
    data, _ = load_yaml(ROOT / "networks" / "horn_schunck.yaml")
    v = validators["network"]
    cache: dict = {}
    for i, (_, what, make, changed) in enumerate(mutants(data)):
        if i % 7 == 0:
            doc = make()
            assert _mutant_rejected(v, cache, doc, changed) == bool(_errors(v, doc)), what


@pytest.mark.parametrize("shard", range(NETWORK_SHARDS))
def test_mutants_of_the_shipped_networks_agree(validators, shard):
    n = rejected = 0
    for path, what, doc, schema_rejects in _mutation_runs("network", validators, shard):
        n += 1
        if not schema_rejects:
            continue
        rejected += 1
        try:
            network_from_data(doc, file=str(path))
        except NetsimError:
            continue
        raise AssertionError(f"{_id(path)} with {what}: the schema rejects it "
                             f"({_errors(validators['network'], doc)[0]}) but the loader "
                             f"accepts it")
    # Teeth: the schema is not a blank cheque.  Each part held 1,634-1,680 kinds of edit
    # when written, of which the schema rejected 70-72 %.
    assert n > 1200 and rejected > 0.6 * n, (n, rejected)


def test_mutants_of_the_shipped_configs_agree(validators, tmp_path):
    shutil.copytree(ROOT / "networks", tmp_path / "networks")
    (tmp_path / "configs").mkdir()
    n = rejected = 0
    for path, what, doc, schema_rejects in _mutation_runs("config", validators):
        n += 1
        if not schema_rejects:
            continue
        rejected += 1
        target = tmp_path / "configs" / path.name
        target.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
        assert _loader_rejects(target) is not None, (
            f"{_id(path)} with {what}: the schema rejects it "
            f"({_errors(validators['config'], doc)[0]}) but netsim validate accepts it")
    assert n > 200 and rejected > 0.4 * n, (n, rejected)
