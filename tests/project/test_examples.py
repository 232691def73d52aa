"""Every public function has an example, and every example in a docstring runs.

The style netsim follows (scikit-image's) gives every public function an ``Examples``
section.  Here each module's doctests are run (from the repository root, so examples may
name ``configs/...`` and ``networks/...``) and must pass and leave the registries of
relations, unit functions and link kinds as they found them, and a module-level public
function without a ``>>>`` example fails the second test.
"""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import inspect
import io
import pkgutil

import matplotlib
import pytest
from conftest import ROOT

import netsim

matplotlib.use("Agg")

# Every module of the package (every folder is a regular package, so walk_packages sees all).
MODULES = sorted(["netsim", *(m.name for m in pkgutil.walk_packages(netsim.__path__, "netsim."))])

# Modules whose functions are documented elsewhere than in docstring examples.
EXEMPT_MODULES = {
    "netsim.cli.main": "command handlers: `netsim COMMAND --help` and the README show them",
}
# Functions a user runs from the shell, not from Python.
EXEMPT_FUNCTIONS = {"main"}
# Modules that import numba (the optional 'fast' extra).
NEEDS_NUMBA = {"netsim.kernels.scatter", "netsim.kernels.relax"}


def public_functions(module) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return sorted(n for n in names
                  if inspect.isfunction(getattr(module, n, None))
                  and getattr(module, n).__module__ == module.__name__)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_pass(name, monkeypatch):
    if name in NEEDS_NUMBA:
        pytest.importorskip("numba")
    monkeypatch.chdir(ROOT)
    from netsim.registry import _ensure_builtins

    module = importlib.import_module(name)
    _ensure_builtins()  # the built-ins an example's imports would register are not leaks
    before = _registered()
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    report = io.StringIO()
    for test in finder.find(module, name):
        runner.run(test, out=report.write)
    assert runner.failures == 0, report.getvalue()
    # Examples that register a relation, unit function or link kind remove it again.
    after = _registered()
    assert after == before, {kind: (sorted(after[kind] - before[kind]),
                                    sorted(before[kind] - after[kind])) for kind in before}


def _registered() -> dict[str, set]:
    from netsim.registry import LINK_KINDS, UNIT_FUNCTIONS
    from netsim.relations import RELATIONS

    return {"relations": set(RELATIONS), "unit functions": set(UNIT_FUNCTIONS),
            "link kinds": set(LINK_KINDS)}


@pytest.mark.parametrize("name", [m for m in MODULES if m not in EXEMPT_MODULES])
def test_public_functions_have_examples(name):
    if name in NEEDS_NUMBA:
        pytest.importorskip("numba")
    module = importlib.import_module(name)
    missing = [n for n in public_functions(module) if n not in EXEMPT_FUNCTIONS
               and ">>>" not in (inspect.getdoc(getattr(module, n)) or "")]
    assert not missing, f"{name}: public functions without an Examples section: {missing}"


def test_the_checks_see_functions():
    """The two tests above would pass vacuously if nothing were found."""
    modules = [importlib.import_module(m) for m in MODULES if m not in NEEDS_NUMBA]
    assert len(modules) > 60
    assert {"netsim.spec.config", "netsim.builder.links.constraint"} <= set(MODULES)
    assert sum(len(public_functions(m)) for m in modules) > 100
    tests = [t for m in modules for t in doctest.DocTestFinder().find(m) if t.examples]
    assert len(tests) > 100
