"""Every code block of docs/your-data.md runs, in order, in an empty folder, and prints
the answers the page says it prints."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT

PAGE = ROOT / "docs" / "your-data.md"
# The several-bodies example runs the combined network (about a minute): its own fixture,
# so that it runs once, beside the rest of the page on another worker, and not once per
# xdist worker that happens to take one of this module's tests.
BODIES = "## Frames and depth → several bodies"


def _sections() -> list[tuple[str, str]]:
    """(heading, text) of each ``## `` section of the page, in order."""
    parts = re.split(r"^(## .*)$", PAGE.read_text(encoding="utf-8"), flags=re.M)
    return [("", parts[0])] + list(zip(parts[1::2], parts[2::2]))


def _blocks(only: str | None = None, skip: str | None = None) -> list[tuple[str, str]]:
    return [block for heading, text in _sections()
            if (only is None or heading == only) and heading != skip
            for block in re.findall(r"```(python|bash)\n(.*?)```", text, re.S)]


def _run_blocks(folder, blocks) -> list[str]:
    """Run the page's blocks in order in ``folder``: python in one namespace, bash with
    ``netsim`` as this interpreter's module; the output of each bash block."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONWARNINGS": "ignore"}
    netsim = f"{sys.executable} -m netsim.cli.main"
    outputs = []
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        namespace: dict = {}
        for kind, code in blocks:
            if kind == "python":
                exec(compile(code, str(PAGE), "exec"), namespace)  # noqa: S102
                continue
            command = re.sub(r"^netsim ", netsim + " ", code.strip(), flags=re.M)
            proc = subprocess.run(command, shell=True, capture_output=True, text=True,
                                  env=env, timeout=300)
            assert proc.returncode == 0, (command, proc.stderr[-2000:])
            outputs.append(proc.stdout + proc.stderr)
    finally:
        os.chdir(cwd)
    return outputs


def test_the_page_has_its_examples():
    kinds = [k for k, _ in _blocks()]
    assert kinds.count("python") >= 3 and kinds.count("bash") >= 3


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    folder = tmp_path_factory.mktemp("your_data")
    return folder, _run_blocks(folder, _blocks(skip=BODIES))


@pytest.fixture(scope="module")
def ran_bodies(tmp_path_factory):
    folder = tmp_path_factory.mktemp("your_bodies")
    return folder, _run_blocks(folder, _blocks(only=BODIES))


def test_the_foe_example_prints_its_foe(ran):
    folder, outputs = ran
    assert "foe_star: foe_x = 251.3" in outputs[0]
    est = json.loads((folder / "runs/my_foe/result.json").read_text())["estimate"]["foe_star"]
    assert np.hypot(est["values"]["foe_x"] - 251.3, est["values"]["foe_y"] - 62.8) < 0.5


def test_the_tracks_example_finds_the_body(ran):
    folder, outputs = ran
    assert "members (recursive filtering): 150 records" in outputs[1]
    res = json.loads((folder / "runs/my_body/result.json").read_text())
    rigid = res["estimate"]["rigid"]
    Omega = np.array([0.02, -0.04, 0.03])
    assert abs(rigid["magnitude"] / np.linalg.norm(Omega) - 1) < 0.005
    angle = np.degrees(np.arccos(np.clip(np.dot(rigid["omega"], Omega / np.linalg.norm(Omega)),
                                         -1, 1)))
    assert angle < 0.1
    p, r = res["errors"]["rigid"]["precision"], res["errors"]["rigid"]["recall"]
    assert p >= 0.99 and r >= 0.99
    assert res["warnings"] == []


def test_the_noisy_tracks_example_declares_its_noise(ran):
    """The archive's velocity_noise reaches the votes (config.resolved.yaml), and the
    noisy body is found within issue 11's noisy targets (1 deg, 2 %, recall 0.9)."""
    folder, outputs = ran
    run = folder / "runs/my_noisy_body"
    assert "velocity_noise: 0.01" in (run / "config.resolved.yaml").read_text()
    res = json.loads((run / "result.json").read_text())
    rigid = res["estimate"]["rigid"]
    Omega = np.array([0.02, -0.04, 0.03])
    assert abs(rigid["magnitude"] / np.linalg.norm(Omega) - 1) < 0.02
    angle = np.degrees(np.arccos(np.clip(abs(np.dot(rigid["omega"],
                                                    Omega / np.linalg.norm(Omega))), -1, 1)))
    assert angle < 1.0
    assert res["errors"]["rigid"]["precision"] >= 0.95
    assert res["errors"]["rigid"]["recall"] >= 0.9


def test_the_frames_example_writes_a_flow_field(ran):
    folder, _ = ran
    assert (folder / "runs/my_flow/flow.png").is_file()
    with np.load(folder / "runs/my_flow/checkpoint.npz") as z:
        assert "state/flow" in z.files and np.isfinite(z["state/flow"]).all()


def test_the_figures_example_reports_the_estimate_unscored(ran):
    """`netsim figures --configs DIR` on the page's own tracks: every figure, the report,
    the estimate printed and saved (the tracks' |Omega| within 0.5 %), nothing scored
    against a truth the archive lacks, the members against its labels."""
    folder, outputs = ran
    out = folder / "out/my_figures"
    for n in (4, 6, 7, 8, 9, 10, 11, 12):
        assert (out / f"figure{n}.png").is_file()
    assert "carry no generator truth" in (out / "report.md").read_text(encoding="utf-8")
    res = json.loads((out / "results.json").read_text())["experiment2"]
    Omega = np.array([0.02, -0.04, 0.03])
    assert res["truth"] is None and res["omega_deg"] is None
    assert abs(res["estimate"]["magnitude"] / np.linalg.norm(Omega) - 1) < 0.005
    assert res["precision"] >= 0.99 and res["recall"] >= 0.99
    assert "(no truth to score against), precision/recall 1.000/1.000 against the labels" \
        in outputs[-1]


def test_the_bodies_example_prints_what_the_page_says(ran_bodies):
    """The several-bodies example finds the scene's two bodies through noise and holes, and
    prints the very lines the page shows (the run is seeded, so they are exact)."""
    folder, outputs = ran_bodies
    section = dict(_sections())[BODIES]
    shown = re.findall(r"```text\n(.*?)```", section, re.S)[0]
    for line in shown.strip().splitlines():
        assert line.strip() in outputs[0], line
    found = json.loads((folder / "runs/my_bodies/result.json").read_text())["estimate"]["bodies"]
    assert found["n_bodies"] == len(found["bodies"]) == 2
    for body, members in zip(found["bodies"], re.findall(r"(\d+) members", shown)):
        assert len(body["members"]) == int(members)
