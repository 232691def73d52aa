"""netsim list (what ships, with descriptions), netsim --version, and help on every option."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

import pytest
import yaml
from conftest import ROOT, run_subprocess

from netsim.cli.main import _parser
from netsim.shipped import shipped_dir

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    tomllib = pytest.importorskip("tomli")


def test_list_names_every_shipped_network_and_config(cli):
    rc, out, err = cli("list")
    assert rc == 0, err
    lines = out.splitlines()
    heads = [i for i, line in enumerate(lines) if not line.startswith("  ")]
    assert [lines[i] for i in heads] == [f"{kind} ({shipped_dir() / kind}):"
                                         for kind in ("networks", "configs")]
    sections = {"networks": lines[heads[0] + 1:heads[1]], "configs": lines[heads[1] + 1:]}
    for kind, rows in sections.items():
        files = sorted((ROOT / kind).glob("*.yaml"))
        assert [r.split()[0] for r in rows] == [f.stem for f in files]
        for row, f in zip(rows, files):
            data = yaml.safe_load(f.read_text())
            text = row.split(None, 1)[1]
            if data.get("description"):
                assert text.startswith(data["description"].strip()), row
            if kind == "configs":
                net = yaml.safe_load((f.parent / data["network"]).read_text())
                assert text.endswith(f"[network {net['name']}]"), row


def test_version_is_the_packages(cli):
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    rc, out, err = cli("--version")
    assert rc == 0 and out == f"netsim {version}\n"
    proc = run_subprocess("--version")
    assert proc.returncode == 0 and proc.stdout == f"netsim {version}\n"


def test_python_dash_m_netsim_is_the_command(tmp_path):
    # ``python -m netsim`` (a checkout's or a given interpreter's netsim): same output, and a
    # user mistake is the same one line with exit code 2.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONWARNINGS": "ignore"}
    run = [sys.executable, "-m", "netsim"]
    proc = subprocess.run([*run, "--version"], capture_output=True, text=True, env=env,
                          cwd=tmp_path, timeout=120)
    assert proc.returncode == 0 and proc.stdout == run_subprocess("--version").stdout
    proc = subprocess.run([*run, "validate", "no_such.yaml"], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1
    assert "no_such.yaml" in proc.stderr and not (tmp_path / "no_such.yaml").exists()


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    (sub,) = [a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(sub.choices)


def test_every_option_of_every_command_has_help():
    commands = _subcommands()
    assert {"validate", "run", "step", "inspect", "plot", "schema", "new", "figures", "list",
            "graph"} <= set(commands)
    missing = [f"netsim {name} {a.option_strings or a.dest}"
               for name, p in commands.items() for a in p._actions
               if not isinstance(a, argparse._HelpAction) and not (a.help or "").strip()]
    missing += [f"netsim {a.option_strings}" for a in _parser()._actions
                if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))
                and not (a.help or "").strip()]
    assert not missing, f"options without help text: {missing}"
    (sub,) = [a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction)]
    helped = {c.dest for c in sub._choices_actions if (c.help or "").strip()}
    assert helped == set(commands), set(commands) - helped


@pytest.mark.parametrize("command", sorted(_subcommands()))
def test_command_help_lists_its_options(cli, command):
    rc, out, err = cli(command, "--help")
    assert rc == 0 and out.startswith(f"usage: netsim {command}")
    for action in _subcommands()[command]._actions:
        for option in action.option_strings:
            assert option in out, option
        assert (action.help or "").split()[0] in out  # the help text itself is printed
