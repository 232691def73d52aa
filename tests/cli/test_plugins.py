"""Plugins on every command (issue 13, Deliver 5): ``--import MODULE``, ``NETSIM_IMPORT``;
the ``leaky_sum`` example of docs/architecture.md runs from ``netsim run --import``."""

from __future__ import annotations

import json
import os
import re
import subprocess

import numpy as np
from conftest import NETSIM, ROOT, write

ARCH = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")


def leaky_module(folder):
    """The docs' leaky_sum block, as it is printed there."""
    block = next(b for b in re.findall(r"```python\n(.*?)```", ARCH, re.S)
                 if '"leaky_sum"' in b)
    return write(folder / "leaky.py", block)


NETWORK = """
name: leaky
retina: [4, 5]
populations:
  src: {kind: retinotopic, fields: [output], unit: {function: test_const_one}}
  acc:
    kind: retinotopic
    fields: [output]
    unit: {function: leaky_sum, leak: 0.5}
    sites: {input: {function: sum}}
links:
  feed: {kind: one_to_one, from: src, to: acc.input}
"""

CONST = """
import netsim

@netsim.unit_function("test_const_one", fields=("output",), stateless=True)
def one(ctx):
    ctx.out[ctx.index("output")] = 1.0
"""


def _netsim(*argv, env=None, cwd):
    full = {**os.environ, "PYTHONWARNINGS": "ignore", "PYTHONPATH": str(ROOT), **(env or {})}
    full.pop("NETSIM_IMPORT", None) if env is None else None
    return subprocess.run([*NETSIM, *map(str, argv)], cwd=cwd, capture_output=True,
                          text=True, timeout=120, env=full)


def test_leaky_sum_from_the_docs_runs_with_import(tmp_path):
    leaky_module(tmp_path)
    write(tmp_path / "const.py", CONST)
    write(tmp_path / "leaky.yaml", NETWORK)
    write(tmp_path / "leaky_run.yaml", "network: leaky.yaml\nrun: {steps: 5, progress: false}\n")
    imports = ["--import", "leaky.py", "--import", "const"]  # a file and a module name
    p = _netsim("validate", "leaky.yaml", *imports, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    p = _netsim("run", "leaky_run.yaml", "--out", "r", *imports, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    with np.load(tmp_path / "r" / "checkpoint.npz") as z:
        acc = z["state/acc"][0]
    # output_t = 0.5 output_{t-1} + 1 with output_0 = 0; src is 1 from step 1 on, so acc
    # sees it from step 2: 4 steps of the recursion -> 1 + 0.5 + 0.25 + 0.125.
    assert np.allclose(acc, 1.875)
    p = _netsim("inspect", "r", "--unit", "acc[1,2]", *imports, cwd=tmp_path)
    assert p.returncode == 0 and "output: 1.875" in p.stdout, p.stderr
    p = _netsim("run", "--resume", "r", "--steps", 1, *imports, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert json.loads((tmp_path / "r" / "result.json").read_text())["steps"] == 6


def test_netsim_import_environment_variable(tmp_path):
    leaky_module(tmp_path)
    write(tmp_path / "const.py", CONST)
    write(tmp_path / "leaky.yaml", NETWORK)
    p = _netsim("validate", "leaky.yaml", env={"NETSIM_IMPORT": "leaky.py:const"},
                cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    p = _netsim("validate", "leaky.yaml", env={"NETSIM_IMPORT": "no_such_mod_q"},
                cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.startswith("netsim: error: NETSIM_IMPORT: "
                                                     "cannot import 'no_such_mod_q'")


def test_without_import_the_message_says_how(tmp_path, cli):
    write(tmp_path / "leaky.yaml", NETWORK)
    rc, _, err = cli("validate", tmp_path / "leaky.yaml")
    assert rc == 2 and len(err.splitlines()) == 1
    assert "unknown function 'test_const_one'" in err
    assert "--import MODULE" in err and "NETSIM_IMPORT" in err


def test_every_command_takes_import(cli):
    from netsim.cli.main import _parser

    p = _parser()
    sub = next(a for a in p._actions if a.dest == "command")
    for name, parser in sub.choices.items():
        assert any("--import" in a.option_strings for a in parser._actions), name
    rc, _, err = cli("figures", "--import", "no_such_mod_q", "--out", "x")
    assert rc == 2 and "--import: cannot import 'no_such_mod_q'" in err
