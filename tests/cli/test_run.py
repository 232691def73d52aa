"""netsim run: the run directory contract, the real exit code, SIGINT, config.resolved.yaml,
and user mistakes found before anything is written.

Most commands run in-process (``netsim.cli.main.main``) for speed; the SIGINT test and
one plain run use a real subprocess for the real exit code and signal handling.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time

import numpy as np
import pytest
from conftest import NETSIM, ROOT, hs_config, load_npz, meta, run_subprocess, write

import netsim
from netsim.rundir import run_experiment
from netsim.spec.config import load_config

CAMERA = str(ROOT / "configs/hs_camera_translate.yaml")
SINUSOID = str(ROOT / "configs/hs_sinusoid1.yaml")


def test_run_directory_contract(cli, tmp_path):
    d = tmp_path / "run"
    rc, out, err = cli("run", SINUSOID, "--set", "stimulus.shape=[32, 32]", "--set",
                       "run.steps=20", "--no-progress", "--out", d)
    assert rc == 0, err
    assert out.strip().startswith(f"{d}: 20 steps")
    for name in ("config.resolved.yaml", "result.json", "probes.npz", "checkpoint.npz",
                 "flow.png"):
        assert (d / name).is_file(), name
    result = json.loads((d / "result.json").read_text())
    assert result["interrupted"] is False and "interrupted_at_step" not in result
    assert result["steps"] == 20 and result["figures"] == ["flow.png"]
    assert {"aae_deg", "epe", "density"} <= set(result["metrics"])
    probes = load_npz(d / "probes.npz")
    assert probes["flow.u.steps"].tolist() == [0, 10, 20]  # the config's every: 10
    ck = load_npz(d / "checkpoint.npz")
    assert np.array_equal(probes["flow.u"][-1], ck["state/flow"][0])  # step 20 both
    assert not list(d.glob(".*.tmp"))  # atomic writes leave no temp files


def test_real_process_exit_code_zero(tmp_path):
    proc = run_subprocess("run", SINUSOID, "--set", "stimulus.shape=[16, 16]", "--set",
                          "run.steps=3", "--no-progress", "--out", tmp_path / "r")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "r" / "checkpoint.npz").is_file()


# ---------------------------------------------------------------- SIGINT


def _checkpointed_steps(d) -> int:
    try:
        return int(json.loads((d / "result.json").read_text())["steps"])
    except (OSError, ValueError, KeyError):
        return -1


def test_sigint_leaves_a_consistent_checkpoint(tmp_path, cli):
    d = tmp_path / "run"
    proc = subprocess.Popen(
        [*NETSIM, "run", CAMERA, "--set", "run.steps=100000", "--set", "stimulus.size=64",
         "--set", "run.checkpoint_every=10", "--no-progress", "--out", str(d)],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        # A checkpoint (and result.json saying how far it got) is written at step 0 and
        # every 10 steps: wait until stepping passed the first of those.
        while _checkpointed_steps(d) < 10:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no checkpoint after 60 s"
            time.sleep(0.05)
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr
    result = json.loads((d / "result.json").read_text())
    assert result["interrupted"] is True
    step = result["interrupted_at_step"]
    assert 10 <= step < 100000 and result["steps"] == step
    assert f"interrupted at step {step}" in stdout
    ck = load_npz(d / "checkpoint.npz")
    assert meta(ck)["n_steps"] == step
    assert {"state/image", "state/gradient", "state/flow"} <= set(ck)
    assert np.isfinite(ck["state/flow"]).all() and np.abs(ck["state/flow"]).max() > 0
    assert (d / "probes.npz").is_file() and not list(d.glob(".*.tmp"))
    # The interrupted run resumes where it stopped.
    rc, out, err = cli("run", CAMERA, "--set", "run.steps=100000", "--set", "stimulus.size=64",
                       "--no-progress", "--resume", d, "--steps", 3)
    assert rc == 0, err
    assert json.loads((d / "result.json").read_text())["steps"] == step + 3


@pytest.mark.parametrize("config", sorted(p.name for p in (ROOT / "configs").glob("*.yaml")))
def test_resolved_config_round_trips(config, tmp_path):
    """config.resolved.yaml of every shipped config loads again to the same network and
    config (defaults written out must validate as given)."""
    from netsim.rundir import resolved_config
    from netsim.spec.config import load_config
    from netsim.spec.yamlio import dump_yaml

    exp = load_config(ROOT / "configs" / config)
    path = tmp_path / "config.resolved.yaml"
    path.write_text(dump_yaml(resolved_config(exp)))
    again = load_config(path)
    assert again.network.raw == exp.network.raw
    assert {k: v for k, v in again.config.items() if k not in ("network", "name")} == {
        k: v for k, v in exp.config.items() if k not in ("network", "name", "overrides")
    } | {"overrides": {}}


def test_metrics_on_a_stimulus_without_flow_fail_before_the_run(cli, tmp_path):
    exp1 = (ROOT / "configs/experiment1.yaml").read_text()
    cfg = write(tmp_path / "e1.yaml", exp1.replace("../networks", (ROOT / "networks")
                                                   .as_posix())
                + "metrics: {population: records, fields: [vx, vy]}\n")
    out = tmp_path / "out"
    rc, _, err = cli("run", cfg, "--out", out, "--set", "run.steps=1")
    assert rc == 2 and len(err.splitlines()) == 1
    assert "metrics: stimulus 'rigid_tracks' has no true flow" in err
    assert not out.exists()  # nothing written


def test_figures_overlay_the_truth_frame_of_the_metrics(tmp_path, monkeypatch):
    cfg = hs_config(tmp_path, "metrics: {population: flow, truth_frame: 1}\n"
                    "        figures: [{population: flow}]")
    exp = load_config(cfg)
    seen = {}

    def fake_plot(pop, field, path, step=None, truth=None):
        seen["truth"] = truth
        return path

    monkeypatch.setattr("netsim.viz.maps.plot_population", fake_plot)
    result = run_experiment(exp, tmp_path / "out", progress=False)
    assert result["metrics"]["truth_frame"] == 1
    flow = netsim.load(cfg).stimulus.flow
    assert not np.array_equal(flow[0], flow[1])  # the two frames are told apart
    np.testing.assert_array_equal(seen["truth"][0], flow[1, ..., 0])
    np.testing.assert_array_equal(seen["truth"][1], flow[1, ..., 1])
