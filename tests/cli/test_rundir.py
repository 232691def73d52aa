"""A run folder is one run: resume from the run's own config, no silent overwrite, one
writer at a time, result.json never ahead of the checkpoint (issue 13, Deliver 1)."""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
import pytest
from conftest import NETSIM, ROOT, write

SINUSOID = str(ROOT / "configs/hs_sinusoid1.yaml")
SMALL = ["--set", "stimulus.shape=[16, 20]", "--no-progress"]
LAMBDA = ["--set", "populations.flow.unit.lambda=20"]


def load_npz(path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def states(path) -> dict:
    return {k: v for k, v in load_npz(path).items() if k.startswith(("state/", "enabled/"))}


def assert_same_bits(a, b) -> None:
    a, b = load_npz(a), load_npz(b)
    assert set(a) == set(b)
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def result(run) -> dict:
    return json.loads((run / "result.json").read_text())


def one_line_error(rc, err, *parts) -> None:
    assert rc == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for p in parts:
        assert p in err, (p, err)


@pytest.fixture
def straight_and_half(cli, tmp_path):
    """A 40-step run with lambda = 20 and the same run stopped at 20 steps."""
    full, part = tmp_path / "full", tmp_path / "part"
    assert cli("run", SINUSOID, *SMALL, *LAMBDA, "--set", "run.steps=40", "--out", full)[0] == 0
    rc, _, err = cli("run", SINUSOID, *SMALL, *LAMBDA, "--set", "run.steps=40", "--steps", 20,
                     "--out", part)
    assert rc == 0, err
    assert result(part)["steps"] == 20
    return full, part


# ------------------------------------------------------------ resume takes the run's config


def test_resume_without_config_uses_the_runs_own_values(cli, straight_and_half):
    full, part = straight_and_half
    rc, out, err = cli("run", "--resume", part, "--no-progress")
    assert rc == 0, err
    assert result(part)["steps"] == 40 and result(part)["steps_this_run"] == 20
    assert_same_bits(full / "checkpoint.npz", part / "checkpoint.npz")
    assert result(part)["metrics"] == result(full)["metrics"]
    assert "lambda: 20.0" in (part / "config.resolved.yaml").read_text()


def test_resume_repeating_the_set_gives_the_same_bits(cli, straight_and_half):
    full, part = straight_and_half
    rc, _, err = cli("run", SINUSOID, *SMALL, *LAMBDA, "--set", "run.steps=40",
                     "--resume", part)
    assert rc == 0, err
    assert_same_bits(full / "checkpoint.npz", part / "checkpoint.npz")


def test_resume_forgetting_the_set_is_refused(cli, straight_and_half):
    _, part = straight_and_half
    before = (part / "checkpoint.npz").read_bytes()
    rc, _, err = cli("run", SINUSOID, *SMALL, "--set", "run.steps=40", "--resume", part)
    one_line_error(rc, err, "hs_sinusoid1.yaml", "populations.flow.unit.lambda",
                   "differs from the run's config.resolved.yaml", "run: 20.0", "here: 0.5")
    assert (part / "checkpoint.npz").read_bytes() == before
    assert result(part)["steps"] == 20


def test_resume_with_another_config_is_refused(cli, straight_and_half, tmp_path):
    _, part = straight_and_half
    other = str(ROOT / "configs/hs_sinusoid2.yaml")
    rc, _, err = cli("run", other, *SMALL, *LAMBDA, "--resume", part)
    one_line_error(rc, err, "hs_sinusoid2.yaml", "differs from the run's config.resolved")
    assert result(part)["config"] == "hs_sinusoid1"


def test_resume_set_may_change_only_the_schedule(cli, straight_and_half):
    full, part = straight_and_half
    rc, _, err = cli("run", "--resume", part, "--set", "populations.flow.unit.lambda=1")
    one_line_error(rc, err, "--set populations.flow.unit.lambda", "may not change on resume")
    # run.steps may: the total grows and the run goes on to it.
    rc, _, err = cli("run", "--resume", part, "--set", "run.steps=30", "--no-progress")
    assert rc == 0, err
    assert result(part)["steps"] == 30
    rc, _, err = cli("run", "--resume", part, "--steps", 10, "--no-progress")
    assert rc == 0, err
    assert_same_bits(full / "checkpoint.npz", part / "checkpoint.npz")


# ----------------------------------------------------------------- the stateless mask target

FIVE_LINES = """
name: five
populations:
  a: {kind: retinotopic, fields: [f0]}
  m: {kind: retinotopic, fields: [output], unit: {function: test_noise, scale: 1.0}}
  t: {kind: retinotopic, fields: [output], unit: {function: test_copy},
      sites: {input: {function: mean}}}
links:
  s: {kind: stencil, from: a, fields: [f0], to: t.input, offsets: [[0, 0], [0, 1], [1, 0]],
      weights: [1, 2, 3]}
  cut: {kind: mask, from: m, to: s, rule: target, threshold: 0.3}
"""

FIVE_CONFIG = """
network: five.yaml
seed: 11
stimulus: {kind: sinusoid2, shape: [6, 7], n_frames: 2}
input: {population: a, fields: [f0]}
run: {steps: 12, progress: false}
probes: [{population: t}]
"""


def test_resume_restores_the_stateless_mask_target_that_must_run(cli, tmp_path):
    """``a`` is static after step 0 and ``t`` (stateless) runs only when its mask's bits
    change: the checkpoint must remember that ``t`` is due to run in the next step."""
    write(tmp_path / "five.yaml", FIVE_LINES)
    cfg = write(tmp_path / "five_config.yaml", FIVE_CONFIG)
    full = tmp_path / "full"
    assert cli("run", cfg, "--out", full)[0] == 0
    seen_dirty = False
    for k in (1, 2, 5, 11):
        part = tmp_path / f"part{k}"
        assert cli("run", cfg, "--steps", k, "--out", part)[0] == 0
        meta = json.loads(str(load_npz(part / "checkpoint.npz")["meta"]))
        seen_dirty |= "t" in meta["dirty"] and "a" not in meta["changed"]
        rc, _, err = cli("run", "--resume", part)
        assert rc == 0, err
        assert_same_bits(full / "checkpoint.npz", part / "checkpoint.npz")
        assert_same_bits(full / "probes.npz", part / "probes.npz")
    assert seen_dirty  # some checkpoint fell right after the mask changed its bits
    t = load_npz(full / "probes.npz")["t.output"]
    assert len({arr.tobytes() for arr in t[1:]}) > 3  # t did change as the mask did


# ----------------------------------------------------------------- --out, --force


def test_out_onto_an_existing_run_is_refused_and_force_replaces_it(cli, tmp_path):
    run = tmp_path / "run"
    assert cli("run", SINUSOID, *SMALL, "--set", "run.steps=3", "--out", run)[0] == 0
    (run / "old_figure.png").write_bytes(b"old")
    before = (run / "checkpoint.npz").read_bytes()
    rc, _, err = cli("run", SINUSOID, *SMALL, "--set", "run.steps=5", "--out", run)
    one_line_error(rc, err, str(run), "--out", "holds run 'hs_sinusoid1' (3 steps)",
                   "--resume", "--force")
    assert (run / "checkpoint.npz").read_bytes() == before
    rc, _, err = cli("run", SINUSOID, *SMALL, "--set", "run.steps=5", "--out", run, "--force")
    assert rc == 0, err
    assert result(run)["steps"] == 5 and result(run)["steps_this_run"] == 5
    assert not (run / "old_figure.png").exists()  # replaced whole
    assert sorted(p.name for p in run.iterdir() if not p.name.startswith(".")) == [
        "checkpoint.npz", "config.resolved.yaml", "flow.png", "probes.npz", "result.json"]


def test_out_onto_a_folder_that_is_not_a_run(cli, tmp_path):
    folder = tmp_path / "mine"
    write(folder / "notes.txt", "keep me")
    for extra in ([], ["--force"]):
        rc, _, err = cli("run", SINUSOID, *SMALL, "--out", folder, *extra)
        one_line_error(rc, err, str(folder), "--out", "not empty")
        assert (folder / "notes.txt").read_text() == "keep me"
        assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]
    empty = tmp_path / "empty"
    empty.mkdir()
    assert cli("run", SINUSOID, *SMALL, "--set", "run.steps=2", "--out", empty)[0] == 0


def test_a_failed_start_leaves_no_run_folder(cli, tmp_path):
    out = tmp_path / "never"
    rc, _, err = cli("run", SINUSOID, *SMALL, "--set", "run.steps=-1", "--out", out)
    assert rc == 2 and not out.exists()
    # A user error found only when the network first steps (a one-frame window).
    rc, _, err = cli("run", SINUSOID, *SMALL, "--set", "input.fields=[f0]",
                     "--set", "links.frames_in.fields=[f0]", "--out", out)
    assert rc == 2, err
    assert "at least two frames" in err
    assert not out.exists()


def test_stale_temp_files_are_removed_and_result_follows_the_checkpoint(cli, tmp_path):
    run = tmp_path / "run"
    assert cli("run", SINUSOID, *SMALL, "--set", "run.steps=6", "--set",
               "run.checkpoint_every=2", "--steps", 4, "--out", run)[0] == 0
    stale = [run / ".checkpoint.npz.k2j3_x.tmp", run / ".flow.png.abc.tmp.png"]
    for p in stale:
        p.write_bytes(b"half a file")
    rc, _, err = cli("run", "--resume", run)
    assert rc == 0, err
    assert not any(p.exists() for p in stale)
    r = result(run)
    assert r["steps"] == 6 and r["status"] == "finished" and r["interrupted"] is False
    meta = json.loads(str(load_npz(run / "checkpoint.npz")["meta"]))
    assert meta["n_steps"] == r["steps"]


# ----------------------------------------------------------------- the lock


def _start(*argv, cwd=ROOT):
    return subprocess.Popen([*NETSIM, *map(str, argv)], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def test_two_concurrent_runs_into_one_folder(tmp_path):
    """Started at once into a new folder: one runs, the other is refused."""
    run = tmp_path / "run"
    argv = ["run", SINUSOID, *SMALL, "--set", "run.steps=200", "--out", run]
    procs = [_start(*argv), _start(*argv)]
    outs = [p.communicate(timeout=120) for p in procs]
    codes = sorted(p.returncode for p in procs)
    assert codes == [0, 2], outs
    loser = outs[[p.returncode for p in procs].index(2)][1]
    assert len(loser.splitlines()) == 1 and "Traceback" not in loser
    assert "another netsim run is writing" in loser or "holds run" in loser \
        or "not empty" in loser, loser
    assert result(run)["steps"] == 200 and result(run)["status"] == "finished"


def test_the_lock_keeps_force_and_resume_out_while_a_run_writes(tmp_path, cli):
    run = tmp_path / "run"
    proc = _start("run", SINUSOID, *SMALL, "--set", "run.steps=100000000", "--set",
                  "run.checkpoint_every=50", "--out", run)
    try:
        deadline = time.monotonic() + 60
        while not (run / "result.json").exists():
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.05)
        for extra in (["--resume", run], [SINUSOID, *SMALL, "--out", run, "--force"]):
            rc, _, err = cli("run", *extra)
            one_line_error(rc, err, "another netsim run is writing into this folder")
        assert proc.poll() is None  # the first run is untouched
    finally:
        proc.kill()
        proc.wait()
    # Killed, it no longer holds the lock: the run resumes from its checkpoint.
    rc, _, err = cli("run", "--resume", run, "--set", "run.steps=1", "--steps", 2)
    assert rc == 0, err
    assert result(run)["steps"] == json.loads(str(load_npz(run / "checkpoint.npz")["meta"])
                                              )["n_steps"]


def test_python_api_refuses_a_used_folder(tmp_path):
    from netsim.errors import NetsimError
    from netsim.rundir import run_experiment
    from netsim.spec.config import load_config

    exp = load_config(SINUSOID, ["stimulus.shape=[16, 20]", "run.steps=2"])
    run_experiment(exp, tmp_path / "r", progress=False)
    with pytest.raises(NetsimError, match="holds run"):
        run_experiment(exp, tmp_path / "r", progress=False)
    assert run_experiment(exp, tmp_path / "r", progress=False, force=True)["steps"] == 2
    assert sys.modules["netsim.rundir"].LOCK_NAME == ".netsim.lock"
