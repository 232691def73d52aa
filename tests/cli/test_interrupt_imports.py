"""Ctrl-C while the command is still importing its modules: one line, exit 1, no traceback
(issue 13's gap: the first tenths of a second, before ``main``'s handler, used to end in a
KeyboardInterrupt traceback)."""

from __future__ import annotations

import subprocess
import sys

from conftest import ROOT

# A SIGINT delivered "during the imports": the process signals itself right after importing
# netsim.cli (as the console script and ``python -m netsim.cli.main`` do first) and then
# imports the heavy modules, as the command would.
EARLY = """
import os, signal, sys
sys.argv[0] = {arg0!r}
import netsim.cli
os.kill(os.getpid(), signal.SIGINT)
import numpy, scipy.ndimage, matplotlib.pyplot
import time; time.sleep(5)
print("not interrupted")
"""


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)


def test_ctrl_c_while_importing_is_one_line():
    for arg0 in ("/usr/local/bin/netsim", "-m"):
        done = _python(EARLY.format(arg0=arg0))
        assert done.returncode == 1, done.stderr
        assert done.stderr == "netsim: interrupted (Ctrl-C); no file was left half-written\n"
        assert "not interrupted" not in done.stdout


def test_a_library_import_leaves_the_handler_alone():
    """Imported by anything but the command (pytest, a notebook), SIGINT stays Python's."""
    done = _python(EARLY.format(arg0="/usr/bin/ipython"))
    assert done.returncode != 0 and "KeyboardInterrupt" in done.stderr
    assert "netsim: interrupted" not in done.stderr


def test_main_puts_the_default_handler_back():
    """Once the imports are done, Ctrl-C is a KeyboardInterrupt that ``main`` catches (so a
    run stops between steps and says so, as tests/cli/test_interrupt.py checks)."""
    code = """
import signal, sys
sys.argv[0] = "netsim"
import netsim.cli.main as m
assert signal.getsignal(signal.SIGINT) is not signal.default_int_handler
m.main(["list"])
assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
print("ok")
"""
    done = _python(code)
    assert done.returncode == 0 and done.stdout.strip().endswith("ok"), done.stderr


def test_ctrl_c_inside_a_string_exec_still_exits_1(tmp_path):
    """A Ctrl-C that lands inside a string ``exec`` (dataclasses and namedtuples build classes
    that way, so lazy imports hit it) sets CPython's "unhandled KeyboardInterrupt" flag even
    when ``main`` catches it; under ``python -m`` the process then died of SIGINT (-2)."""
    plugin = tmp_path / "interrupting_plugin.py"
    plugin.write_text('exec("raise KeyboardInterrupt")\n')
    done = subprocess.run([sys.executable, "-m", "netsim.cli.main", "list", "--import",
                           str(plugin)], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 1, (done.returncode, done.stderr)
    assert done.stderr == "netsim: interrupted (Ctrl-C); no file was left half-written\n"
