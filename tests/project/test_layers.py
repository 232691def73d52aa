"""The layer map at the top of docs/architecture.md is the import rule, and it is true.

The map is the one place the layering is written: a table of rows (a folder or a module of
``netsim/``), each with its layer, its one job and the rows it imports today, and a table of
allowed exceptions.  Here the import graph of ``netsim/`` is built with :mod:`ast` from
every ``import`` and ``from ... import`` (also those inside functions, which run later but
still couple the layers), and a module may import only its own row and rows of lower
layers.  An exception is a (row, row) pair that holds only for imports inside a function.
The map's "imports" column must equal the rows each row really imports, so the document
stays true when an import is added or removed.
"""

from __future__ import annotations

import ast
import functools
import re
from dataclasses import dataclass
from pathlib import Path

import pytest
from conftest import ROOT

MAP = ROOT / "docs" / "architecture.md"
PACKAGE = ROOT / "netsim"


# ----------------------------------------------------------------------- the map


@dataclass(frozen=True)
class LayerMap:
    """The rows of the map: layer and documented imports per row, and the exceptions."""

    layer: dict[str, int]
    imports: dict[str, frozenset[str]]
    exceptions: dict[tuple[str, str], str]


def _table(text: str, marker: str) -> list[list[str]]:
    """The body rows of the Markdown table between ``<!-- marker -->`` and
    ``<!-- /marker -->``, each a list of cells with backquotes stripped."""
    m = re.search(rf"<!-- {marker} -->(.*?)<!-- /{marker} -->", text, re.S)
    assert m, f"{MAP}: no <!-- {marker} --> ... <!-- /{marker} --> table"
    lines = [ln.strip() for ln in m.group(1).strip().splitlines() if ln.strip().startswith("|")]
    rows = [[c.strip().replace("`", "") for c in ln.strip("|").split("|")] for ln in lines]
    return [r for r in rows[1:] if not set("".join(r)) <= set("-: ")]


def _names(cell: str) -> frozenset[str]:
    return frozenset(n.strip() for n in cell.split(",") if n.strip() and n.strip() != "—")


def row_name(path: str) -> str:
    """``spec/`` -> ``spec``, ``errors.py`` -> ``errors``, ``__init__.py`` -> ``__init__``."""
    return path.strip().removesuffix("/").removesuffix(".py")


def parse_map(text: str) -> LayerMap:
    """The layer map of the architecture document ``text``."""
    layer, imports = {}, {}
    for cells in _table(text, "layers"):
        level, path, _job, uses = cells[:4]
        name = row_name(path)
        assert name not in layer, f"row {path} twice in the map"
        layer[name] = int(level)
        imports[name] = frozenset(row_name(n) for n in _names(uses))
    exceptions = {}
    for cells in _table(text, "layer-exceptions"):
        src, dst, why = cells[:3]
        exceptions[(row_name(src), row_name(dst))] = why
    return LayerMap(layer, imports, exceptions)


# ----------------------------------------------------------------------- the import graph


@dataclass(frozen=True)
class Import:
    """``module`` imports ``target`` at ``line``; ``lazy`` when inside a function."""

    module: str
    target: str
    line: int
    lazy: bool


def module_sources(package: Path = PACKAGE) -> dict[str, tuple[str, bool]]:
    """Every module of the package: dotted name -> (source, is a package ``__init__``)."""
    return dict(_module_sources(package))


@functools.cache
def _module_sources(package: Path) -> tuple:
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (path.read_text(encoding="utf-8"), is_pkg)
    return tuple(out.items())


def _lazy_nodes(tree: ast.AST) -> set[int]:
    """ids of the import nodes inside a function (or lambda) body."""
    lazy = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            lazy |= {id(n) for n in ast.walk(fn) if isinstance(n, (ast.Import, ast.ImportFrom))}
    return lazy


def imports_of(module: str, source: str, is_package: bool, known: set[str]) -> list[Import]:
    """The imports of one module that name a module of ``known`` (the package's modules):
    ``from X import name`` imports ``X.name`` when that is a module, else ``X``."""
    tree = ast.parse(source)
    lazy = _lazy_nodes(tree)
    here = module if is_package else module.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                       for a in node.names]
        else:
            continue
        for target in dict.fromkeys(targets):
            while target and target not in known:  # import a.b.c of a non-module c
                target = target.rpartition(".")[0]
            if target:
                found.append(Import(module, target, node.lineno, id(node) in lazy))
    return found


def import_graph(sources: dict[str, tuple[str, bool]]) -> list[Import]:
    """Every import between the modules of ``sources`` (see :func:`module_sources`)."""
    known = frozenset(sources)
    return [imp for name, (src, is_pkg) in sources.items()
            for imp in _imports_of(name, src, is_pkg, known)]


@functools.cache
def _imports_of(module: str, source: str, is_package: bool, known: frozenset) -> tuple:
    return tuple(imports_of(module, source, is_package, set(known)))


def row_of(module: str, rows) -> str | None:
    """The map row a dotted module name belongs to: the longest matching path."""
    parts = module.split(".")[1:]
    for k in range(len(parts), 0, -1):
        if "/".join(parts[:k]) in rows:
            return "/".join(parts[:k])
    return "__init__" if not parts and "__init__" in rows else None


def violations(edges: list[Import], layers: LayerMap) -> list[str]:
    """One message per import that breaks the map (and per module the map does not place)."""
    bad = []
    for e in edges:
        a, b = row_of(e.module, layers.layer), row_of(e.target, layers.layer)
        for mod, row in ((e.module, a), (e.target, b)):
            if row is None:
                bad.append(f"{mod} is on no row of the layer map in {MAP.name}")
        if a is None or b is None or a == b:
            continue
        if e.lazy and (a, b) in layers.exceptions:
            continue
        if layers.layer[b] >= layers.layer[a]:
            bad.append(f"{e.module}:{e.line} imports {e.target}: {a} (layer "
                       f"{layers.layer[a]}) may not import {b} (layer {layers.layer[b]})")
    return sorted(set(bad))


def row_imports(edges: list[Import], layers: LayerMap) -> dict[str, set[str]]:
    """The rows each row imports (exceptions left out: they have their own table)."""
    out = {row: set() for row in layers.layer}
    for e in edges:
        a, b = row_of(e.module, layers.layer), row_of(e.target, layers.layer)
        if a and b and a != b and not (e.lazy and (a, b) in layers.exceptions):
            out[a].add(b)
    return out


# ----------------------------------------------------------------------- the tests


@pytest.fixture(scope="module")
def layers() -> LayerMap:
    return parse_map(MAP.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def graph() -> list[Import]:
    return import_graph(module_sources())


def test_no_module_imports_a_higher_layer(layers, graph):
    assert len(graph) > 150  # the graph saw the package's imports, lazy ones too
    assert any(e.lazy for e in graph) and any(not e.lazy for e in graph)
    assert violations(graph, layers) == []


def test_every_row_of_the_map_is_a_folder_or_module(layers):
    for name in layers.layer:
        path = PACKAGE / f"{name}.py"
        assert path.is_file() or (PACKAGE / name).is_dir(), f"map row {name}: no such file"


def test_the_map_says_what_each_row_imports(layers, graph):
    real = row_imports(graph, layers)
    def text(rows):  # as the map writes them: lowest layer first
        return ", ".join(sorted(rows, key=lambda r: (layers.layer[r], r))) or "—"

    wrong = {row: text(real[row]) for row in layers.layer
             if real[row] != set(layers.imports[row])}
    assert not wrong, f"correct the imports column of {MAP}: {wrong}"


def test_the_map_is_a_layering(layers):
    """What the map says a row imports is all in lower layers, and every exception is
    used (a stale exception would allow an upward import nobody needs)."""
    for row, uses in layers.imports.items():
        for other in uses:
            assert layers.layer[other] < layers.layer[row], (row, other)
    edges = import_graph(module_sources())
    used = {(row_of(e.module, layers.layer), row_of(e.target, layers.layer))
            for e in edges if e.lazy}
    assert set(layers.exceptions) <= used, set(layers.exceptions) - used
    assert all(layers.layer[b] >= layers.layer[a] for a, b in layers.exceptions)


# ------------------------------------------------- the checker itself catches a bad import


def _check(sources: dict[str, str], layers: LayerMap) -> list[str]:
    """Violations of the real package with some modules replaced (or added) by source."""
    real = module_sources()
    real.update({name: (src, name in real and real[name][1]) for name, src in sources.items()})
    return violations(import_graph(real), layers)


@pytest.mark.parametrize("source, line", [
    ("from netsim.cli.main import main\n", 1),                      # module level
    ("def f():\n    import netsim.cli.main\n    return netsim\n", 2),  # inside a function
    ("def f():\n    from netsim import cli\n", 2),                   # from the package
    ("from ..cli import main\n", 1),                                # relative
])
def test_checker_reports_a_lower_layer_importing_a_higher_one(layers, source, line):
    bad = _check({"netsim.spec.schema": source}, layers)
    assert len(bad) == 1, bad
    assert bad[0].startswith(f"netsim.spec.schema:{line} imports netsim.cli")
    assert f"spec/schema (layer 2) may not import cli (layer {layers.layer['cli']})" in bad[0]


def test_checker_allows_a_lower_layer_and_reports_a_same_layer_row(layers):
    assert _check({"netsim.simulate.probes": "import netsim.errors\n"}, layers) == []
    bad = _check({"netsim.rigid.motion": "from netsim.kernels import scatter\n"}, layers)
    assert bad == ["netsim.rigid.motion:1 imports netsim.kernels.scatter: rigid (layer 1) "
                   "may not import kernels (layer 1)"]


def test_an_exception_holds_only_inside_a_function(layers):
    assert ("registry", "builder") in layers.exceptions
    lazy = "def _ensure_builtins():\n    import netsim.builder.links\n"
    eager = "import netsim.builder.links\n"
    assert _check({"netsim.registry": lazy}, layers) == []
    assert _check({"netsim.registry": eager}, layers) == [
        "netsim.registry:1 imports netsim.builder.links: registry (layer 3) may not import "
        "builder (layer 5)"]


def test_a_module_off_the_map_is_reported(layers):
    layers2 = LayerMap({k: v for k, v in layers.layer.items() if k != "viz"},
                       layers.imports, layers.exceptions)
    bad = violations(import_graph(module_sources()), layers2)
    assert "netsim.viz.maps is on no row of the layer map in architecture.md" in bad
