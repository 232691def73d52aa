"""parse_yaml checks the bounds (depth, alias expansion, tags, long integers) on the events
it composes, in one parse, with libyaml's parser when PyYAML has it: the same data, lines
and errors as the separate check (:func:`check_bounds`) followed by PyYAML's own loader."""

from __future__ import annotations

import glob

import pytest
import yaml
from conftest import ROOT

import netsim.spec.yamlio as yamlio
from netsim.errors import NetsimError
from netsim.spec.yamlio import Loader, check_bounds, parse_yaml

LOADERS = ["libyaml", "python"]


@pytest.fixture(params=LOADERS)
def loader(request, monkeypatch):
    if request.param == "libyaml" and yamlio._CParser is None:
        pytest.skip("PyYAML without libyaml")
    monkeypatch.setenv("NETSIM_YAML", "" if request.param == "libyaml" else "python")
    return request.param


def _shipped_yaml() -> list[tuple[str, str]]:
    """(file, text) of the project's YAML files that are UTF-8 text."""
    files = []
    for pattern in ("configs/**/*.yaml", "networks/**/*.yaml", "tests/**/*.yaml"):
        for f in sorted(glob.glob(str(ROOT / pattern), recursive=True)):
            try:
                files.append((f, open(f, encoding="utf-8").read()))
            except UnicodeDecodeError:
                continue  # broken-input corpora: refused before any YAML is read
    return files


def test_there_are_many_yaml_files():
    assert len(_shipped_yaml()) >= 60


def _reference(text: str, file: str):
    """What parse_yaml did before: check_bounds over the whole event stream, then a second
    parse by PyYAML's pure-Python composer, then the walk that records the lines."""
    try:
        check_bounds(text, file)
        node = yaml.compose(text, Loader=Loader)
        lines: dict = {}
        data = None if node is None else yamlio._walk(node, (), lines)
        return "ok", (data, lines)
    except NetsimError as exc:
        return "err", exc.located(file=file).one_line()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        return "malformed", mark.line + 1 if mark else None
    except yaml.YAMLError:
        return "malformed", None


def _ours(text: str, file: str):
    try:
        data, lines = parse_yaml(text, file)
        return "ok", (data, lines.lines)
    except NetsimError as exc:
        if "malformed YAML" in exc.message and "nesting" not in exc.message and \
                "alias" not in exc.message:
            return "malformed", exc.line  # libyaml words syntax errors its own way
        return "err", exc.one_line()


def test_every_yaml_file_of_the_project_reads_as_before(loader):
    for f, text in _shipped_yaml():
        ref = _reference(text, f)
        got = _ours(text, f)
        assert got == ref, f


def test_libyaml_and_python_give_the_same_lines(monkeypatch):
    if yamlio._CParser is None:
        pytest.skip("PyYAML without libyaml")
    for f, text in _shipped_yaml():
        out = []
        for mode in ("", "python"):
            monkeypatch.setenv("NETSIM_YAML", mode)
            try:
                data, lines = parse_yaml(text, f)
                out.append((data, lines.lines))
            except NetsimError as exc:
                out.append(exc.line)
        assert out[0] == out[1], f


HOSTILE = {
    "deep block": "".join("  " * i + f"k{i}:\n" for i in range(120)) + "  " * 120 + "x: 1\n",
    "deep flow": "a: " + "[" * 150 + "]" * 150 + "\n",
    "deep flow in block": "a:\n  b: " + "{c: " * 101 + "1" + "}" * 101 + "\n",
    "billion laughs": "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
                      + "".join(f"{chr(98 + i)}: &{chr(98 + i)} [" + ", ".join(
                          [f"*{chr(97 + i)}"] * 10) + "]\n" for i in range(6)),
    "python tag": "populations: !!python/object/apply:os.system [ls]\n",
    "python tag deep": "a:\n  b:\n    - 1\n    - !!python/tuple [1, 2]\n",
    "local tag": "a: {b: !x 1}\n",
    "long integer": "run:\n  steps: " + "9" * 5000 + "\n",
    "long negative integer": "x: [-" + "1" * 1200 + "]\n",
    "long key integer": "a:\n  " + "7" * 1001 + ": 1\n",
    "anchor after bomb": "a: &a [1, 2]\nb: *a\nc: !!python/name:os.system x\n",
}
FINE = {
    "quoted long digits": "a: '" + "9" * 5000 + "'\nb: \"" + "8" * 2000 + "\"\n",
    "block literal digits": "a: |\n  " + "9" * 3000 + "\n",
    "long float": "a: 0." + "1" * 2000 + "\n",
    "aliases under the limit": "a: &a [1, 2, 3]\nb: [*a, *a, *a]\nc: {<<: {x: 1}, y: 2}\n",
    "core tags": "a: !!str 12\nb: !!int '3'\nc: !!float 1\nd: !!map {x: 1}\ne: !!seq [1]\n",
    "nesting 99": "a: " + "[" * 99 + "]" * 99 + "\n",
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_yaml_gets_the_checks_error(loader, name):
    text = HOSTILE[name]
    with pytest.raises(NetsimError) as want:
        check_bounds(text, "h.yaml")
    with pytest.raises(NetsimError) as got:
        parse_yaml(text, "h.yaml")
    assert got.value.one_line() == want.value.one_line()
    assert got.value.line is not None


@pytest.mark.parametrize("name", sorted(FINE))
def test_fine_yaml_passes_and_reads_as_pyyaml_does(loader, name):
    text = FINE[name]
    check_bounds(text, "f.yaml")
    data, _ = parse_yaml(text, "f.yaml")
    assert data == yaml.load(text, Loader=Loader)


def test_one_parse_each_event_checked_once(loader, monkeypatch):
    text = (ROOT / "networks" / "foe.yaml").read_text(encoding="utf-8")
    n_events = sum(1 for _ in yaml.parse(text, Loader=Loader))
    fed = []
    real = yamlio._Bounds.feed
    monkeypatch.setattr(yamlio._Bounds, "feed", lambda self, e: (fed.append(type(e)),
                                                                 real(self, e))[1])
    monkeypatch.setattr(yamlio.yaml, "parse", lambda *a, **k: pytest.fail("a second parse"))
    parse_yaml(text, "foe.yaml")
    assert len(fed) == n_events > 100


def test_dump_yaml_writes_what_the_python_emitter_writes(monkeypatch):
    """dump_yaml (libyaml's emitter when present) against PyYAML's pure-Python emitter, on
    every shipped config resolved as a run writes it, as given and sized for its stimulus."""
    from netsim.experiment import sized_experiment
    from netsim.rundir import resolved_config
    from netsim.spec.config import load_config
    from netsim.spec.yamlio import dump_yaml

    n = 0
    for f in sorted(glob.glob(str(ROOT / "configs" / "*.yaml"))):
        exp = load_config(f)
        for e in (exp, sized_experiment(exp)):
            data = resolved_config(e)
            monkeypatch.setenv("NETSIM_YAML", "")
            fast = dump_yaml(data)
            monkeypatch.setenv("NETSIM_YAML", "python")
            assert fast == dump_yaml(data), f
            assert yaml.load(fast, Loader=Loader) == yaml.load(
                yaml.safe_dump(data, sort_keys=False), Loader=Loader), f
            n += 1
    assert n >= 20
