"""Every file of the broken-input corpus (tests/cli/broken/) fails cleanly through the CLI.

The expectations table is ``tests/cli/broken/expected.yaml`` (its header says what each entry
means).  Each case must give exit code 2, exactly one line on stderr naming the file, the
line and the key path where they apply (and a did-you-mean where a valid name is close),
no traceback, and nothing in the run directory.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, run_subprocess

BROKEN = ROOT / "tests" / "cli" / "broken"
EXPECTED = yaml.safe_load((BROKEN / "expected.yaml").read_text(encoding="utf-8"))


def _commands(case: str, exp: dict) -> list[str]:
    if "argv" in exp:
        return ["argv"]
    return exp.get("commands", ["validate", "run"])


def _marks(exp: dict) -> list:
    # A known bug elsewhere: strict, so the entry must go once the bug is fixed.
    return [pytest.mark.xfail(strict=True, reason=exp["xfail"])] if "xfail" in exp else []


PARAMS = [pytest.param(case, cmd, id=f"{case}-{cmd}", marks=_marks(exp))
          for case, exp in EXPECTED.items() for cmd in _commands(case, exp)]


def _argv(case: str, exp: dict, command: str, tmp_path: Path) -> tuple[list[str], Path]:
    out = tmp_path / "run_dir"
    if command == "argv":
        return [str(out) if a == "OUT" else a for a in exp["argv"]], out
    target = BROKEN / case
    if command == "validate":
        return ["validate", str(target)], out
    if case.startswith("n_"):  # a network runs through a config that names it
        wrapper = tmp_path / "wrapper.yaml"
        wrapper.write_text(f"network: {target}\nrun: {{steps: 1, progress: false}}\n")
        target = wrapper
    return ["run", str(target), "--out", str(out)], out


def check_message(err: str, case: str, exp: dict) -> None:
    """The one-line message holds file:line: key: in that order, and the rest."""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {err!r}"
    msg = lines[0]
    assert msg.startswith("netsim: error: "), msg
    file = exp.get("file", case)
    line, key = exp.get("line"), exp.get("key")
    pattern = ""
    if file is not None:
        pattern += re.escape(file) + (f":{line}" if line is not None else "") + ": "
    else:
        assert line is None
    if key is not None:
        pattern += re.escape(key) + ": "
    # The file may be given with its folder; nothing but the folder may come before it.
    assert re.match(r"netsim: error: (\S*/)?" + pattern, msg), (pattern, msg)
    for text in exp.get("contains", ()):
        assert text in msg, (text, msg)
    if exp.get("suggest"):
        assert f"(did you mean '{exp['suggest']}'?)" in msg, msg
    else:
        assert "did you mean" not in msg, msg


def test_corpus_is_complete():
    """Every corpus file has an expectation, every expectation a file, and >= 30 cases."""
    files = {p.name for p in BROKEN.glob("*.yaml")} - {"expected.yaml", "good.yaml"}
    named = {c for c, e in EXPECTED.items() if "argv" not in e}
    assert files == named
    assert len(EXPECTED) >= 30


@pytest.mark.parametrize(("case", "command"), PARAMS)
def test_broken_input(case, command, cli, tmp_path, monkeypatch):
    monkeypatch.chdir(BROKEN)  # relative names in argv (good.yaml) resolve here
    exp = EXPECTED[case]
    argv, out = _argv(case, exp, command, tmp_path)
    rc, stdout, err = cli(*argv)
    assert rc == 2, (rc, err)
    check_message(err, case, exp)
    assert not out.exists()


def test_good_config_is_good(cli, tmp_path, monkeypatch):
    """The --set cases break a config that is itself valid."""
    monkeypatch.chdir(BROKEN)
    rc, out, err = cli("run", "good.yaml", "--out", tmp_path / "ok")
    assert rc == 0, err
    assert (tmp_path / "ok" / "checkpoint.npz").is_file()


@pytest.mark.parametrize("case", ["n_unknown_unit_function.yaml", "c_probe_missing_field.yaml"])
def test_real_exit_code_and_stderr(case, tmp_path):
    """The same through a fresh interpreter: the process's own exit code and stderr."""
    exp = EXPECTED[case]
    out = tmp_path / "run_dir"
    if case.startswith("n_"):
        argv = ["validate", BROKEN / case]
    else:
        argv = ["run", BROKEN / case, "--out", out]
    proc = run_subprocess(*argv)
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    check_message(proc.stderr, case, exp)
    assert not out.exists()
