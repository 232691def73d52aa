"""Every block of docs/tutorial.md runs, in order, in an empty folder, and prints what the
page says it prints.

The page's blocks: a ``yaml`` or ``python`` block whose first line is ``# PATH`` is a file,
written there; any other ``python`` block runs as a script in the folder; a ``bash`` block's
``netsim`` lines run through this tree's CLI (both in this process, with the registries
restored afterwards so that the page's relation does not leak into other tests), other
lines in a shell; a ``text`` block is what the
command or script before it prints: each run of lines between ``...`` lines must appear in
its output, in order.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shlex
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

PAGE = ROOT / "docs" / "tutorial.md"
FILE = re.compile(r"^# ([\w./-]+\.(?:yaml|py))\n")


def _blocks() -> list[tuple[str, str]]:
    return re.findall(r"```(yaml|python|bash|text)\n(.*?)```", PAGE.read_text(encoding="utf-8"),
                      re.S)


def _contains(output: str, expected: str) -> str | None:
    """None when every run of lines of ``expected`` (split at ``...``) appears in
    ``output`` in order, else the first run that does not."""
    at = 0
    for chunk in re.split(r"^\.\.\.$\n?", expected, flags=re.M):
        chunk = chunk.strip("\n")
        if not chunk:
            continue
        found = output.find(chunk, at)
        if found < 0:
            return chunk
        at = found + len(chunk)
    return None


def test_the_page_has_its_pieces():
    blocks = _blocks()
    files = [FILE.match(code).group(1) for kind, code in blocks
             if kind in ("yaml", "python") and FILE.match(code)]
    assert files == ["networks/choice.yaml", "configs/choice.yaml", "speed_relation.py",
                     "networks/speed.yaml", "configs/speed.yaml"]
    kinds = [k for k, code in blocks if not (k in ("yaml", "python") and FILE.match(code))]
    assert kinds.count("python") >= 4 and kinds.count("bash") >= 6
    # Every command and script is followed by what it prints, except the first mkdir.
    runs = [i for i, (k, code) in enumerate(blocks)
            if k == "bash" or (k == "python" and not FILE.match(code))]
    assert all(blocks[i + 1][0] == "text" for i in runs[1:])
    # The page is linked from the README.
    assert "docs/tutorial.md" in (ROOT / "README.md").read_text(encoding="utf-8")


def _netsim(line: str) -> tuple[int, str]:
    """``netsim ARGS`` in this process (a fresh interpreter per command would cost a
    second each): (exit code, stdout + stderr)."""
    from netsim.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(shlex.split(line)[1:])
        except SystemExit as exc:  # argparse usage errors
            rc = exc.code
    return rc, out.getvalue() + err.getvalue()


@contextlib.contextmanager
def _sandbox(folder):
    """Work in ``folder`` with it on sys.path; afterwards the registries, modules, path and
    working folder are as they were, so the page's relation does not leak into other
    tests."""
    from netsim.registry import LINK_KINDS, UNIT_FUNCTIONS, _ensure_builtins
    from netsim.relations import RELATIONS

    _ensure_builtins()
    registries = [(r, dict(r)) for r in (RELATIONS, UNIT_FUNCTIONS, LINK_KINDS)]
    modules, path, cwd = set(sys.modules), list(sys.path), os.getcwd()
    saved_env = os.environ.pop("NETSIM_IMPORT", None)
    os.chdir(folder)
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        os.chdir(cwd)
        sys.path[:] = path
        for name in set(sys.modules) - modules:
            if name == "speed_relation" or name.startswith("speed_relation."):
                del sys.modules[name]
        for registry, before in registries:
            registry.clear()
            registry.update(before)
        if saved_env is not None:
            os.environ["NETSIM_IMPORT"] = saved_env
        import matplotlib.pyplot as plt

        plt.close("all")


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tutorial")
    last, checked = None, []
    with _sandbox(folder):
        for kind, code in _blocks():
            m = FILE.match(code)
            if kind in ("yaml", "python") and m:
                path = folder / m.group(1)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_text(code, encoding="utf-8")
                continue
            if kind == "text":
                assert last is not None, "an output block with no command before it"
                missing = _contains(last[1], code)
                assert missing is None, (last[0], missing, last[1][-3000:])
                checked.append(last[0])
                continue
            if kind == "python":
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    exec(compile(code, str(PAGE), "exec"), {"__name__": "__tutorial__"})  # noqa: S102
                last = (code, out.getvalue())
                continue
            printed = []
            for line in code.strip().splitlines():
                if line.startswith("netsim "):
                    rc, text = _netsim(line)
                else:
                    proc = subprocess.run(line, shell=True, capture_output=True, text=True,
                                          timeout=60)
                    rc, text = proc.returncode, proc.stdout + proc.stderr
                assert rc == 0, (line, text[-3000:])
                printed.append(text)
            last = (code, "".join(printed))
    return folder, checked


def test_every_block_runs_and_prints_what_the_page_says(ran):
    _, checked = ran
    assert len(checked) >= 10


def test_the_runs_found_the_speeds(ran):
    folder, _ = ran
    for run, speed in (("speed", 1.5), ("faster", np.hypot(2.4, 0.7))):
        result = json.loads((folder / "runs" / run / "result.json").read_text())
        (value,), = result["readouts"]["speed_star"]["values"]
        assert abs(value - speed) < 0.05, (run, value)  # within half a bin (0.1 px/frame)
        assert result["warnings"] == []


def test_the_stepper_drew_the_window(ran):
    import matplotlib.image

    folder, _ = ran
    assert matplotlib.image.imread(folder / "choice.png").std() > 0.01
    frames = sorted((folder / "out" / "show").glob("*.png"))
    assert [p.name for p in frames] == ["step_0001.png", "step_0002.png", "step_0003.png"]
