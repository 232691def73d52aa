"""The whole repository is linted: ``ruff check`` passes, and it skips no Python file.

A folder the linter silently skips (as ruff skips anything named ``build``) is a failing test
here, not a surprise later: the files ruff reads must be every Python file git knows.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT


def _ruff() -> list[str]:
    if shutil.which("ruff"):
        return ["ruff"]
    pytest.importorskip("ruff")
    return [sys.executable, "-m", "ruff"]


def _git_python_files() -> set[Path]:
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard",
                          "*.py"], cwd=ROOT, capture_output=True, text=True, check=True)
    return {(ROOT / line).resolve() for line in out.stdout.splitlines()
            if (ROOT / line).is_file()}


def test_ruff_is_clean_over_the_repository():
    proc = subprocess.run([*_ruff(), "check", "--no-cache", "."], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_ruff_reads_every_python_file():
    if not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    proc = subprocess.run([*_ruff(), "check", "--show-files", "."], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    seen = {Path(line.strip()).resolve() for line in proc.stdout.splitlines() if line.strip()}
    skipped = sorted(str(p.relative_to(ROOT)) for p in _git_python_files() - seen)
    assert len(seen) > 100
    assert not skipped, f"ruff skips these files (an exclude or a folder name?): {skipped}"
