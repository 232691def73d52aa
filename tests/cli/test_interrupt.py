"""Ctrl-C anywhere is one line and exit 1 with no half-written file; SIGKILL at random
moments always resumes bit for bit, result.json never ahead of the checkpoint (issue 13)."""

from __future__ import annotations

import json
import random
import signal
import subprocess
import time

import matplotlib.image as mpimg
import numpy as np
import pytest
from conftest import NETSIM, ROOT

CAMERA = str(ROOT / "configs/hs_camera_translate.yaml")
STEPS = 1500
SMALL = ["--set", "stimulus.size=64", "--set", "stimulus.n_frames=3", "--set",
         "input.every=500", "--set", f"run.steps={STEPS}", "--set", "run.checkpoint_every=7",
         "--no-progress"]


def _start(*argv):
    return subprocess.Popen([*NETSIM, *map(str, argv)], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _no_half_files(folder, temps_allowed: bool = False) -> None:
    """Every file a reader would open is whole.  A writer killed by SIGKILL cannot remove
    its temp file (``.NAME.<random>.tmp``, never a target's name): ``temps_allowed`` then;
    the next run in the folder removes them."""
    if not folder.exists():
        return
    if not temps_allowed:
        assert not [p.name for p in folder.rglob(".*.tmp*")]
    for png in folder.rglob("*.png"):
        if ".tmp" not in png.name:
            assert mpimg.imread(png).size > 0  # a whole PNG


def _load(path) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


@pytest.mark.parametrize("delay", [1.0, 3.0])
def test_ctrl_c_during_figures(tmp_path, delay):
    out = tmp_path / "paper"
    proc = _start("figures", "--out", out, "--no-progress")
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    if proc.returncode == 0:  # pragma: no cover - finished before the signal
        pytest.skip("figures finished before Ctrl-C")
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr and len(stderr.splitlines()) == 1, stderr
    assert stderr.startswith("netsim: interrupted")
    _no_half_files(out)


def test_ctrl_c_during_start_up(tmp_path):
    """While the stimulus is made and the network built (before the step loop)."""
    out = tmp_path / "run"
    proc = _start("run", CAMERA, "--set", "stimulus.size=512", "--set", "stimulus.n_frames=60",
                  "--out", out, "--no-progress")
    time.sleep(2.0)
    assert proc.poll() is None, proc.communicate()  # still making the stimulus
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 1, stderr
    assert "Traceback" not in stderr, stderr
    # Before the step loop: "netsim: interrupted"; inside it (a fast machine): the run
    # stops between steps and says so on stdout.
    assert stderr.startswith("netsim: interrupted") and len(stderr.splitlines()) == 1 \
        or "interrupted at step" in stdout, (stdout, stderr)
    _no_half_files(out)


@pytest.mark.slow
def test_sigkill_at_random_moments_resumes_bit_for_bit(tmp_path):
    full = tmp_path / "full"
    t0 = time.monotonic()
    p = subprocess.run([*NETSIM, "run", CAMERA, *SMALL, "--out", str(full)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    whole = time.monotonic() - t0  # start-up and the run: kills fall anywhere in it
    assert p.returncode == 0, p.stderr
    want = _load(full / "checkpoint.npz")
    rnd = random.Random(1234)
    killed_mid_run = 0
    for trial in range(20):
        run = tmp_path / f"t{trial}"
        proc = _start("run", CAMERA, *SMALL, "--out", run)
        time.sleep(rnd.uniform(0.05, 1.0) * whole)
        proc.kill()
        proc.wait()
        _no_half_files(run, temps_allowed=True)
        if (run / "result.json").exists():
            r = json.loads((run / "result.json").read_text())
            ck = json.loads(str(_load(run / "checkpoint.npz")["meta"]))
            assert r["steps"] <= ck["n_steps"], (trial, r["steps"], ck["n_steps"])
            killed_mid_run += 0 < ck["n_steps"] < STEPS
        if (run / "config.resolved.yaml").exists():
            argv = ["run", "--resume", str(run), "--no-progress"]
        else:  # killed before the run folder held a run: it starts again
            argv = ["run", CAMERA, *SMALL, "--out", str(run)]
        p = subprocess.run([*NETSIM, *argv], cwd=ROOT, capture_output=True, text=True,
                           timeout=300)
        assert p.returncode == 0, (trial, p.stderr)
        got = _load(run / "checkpoint.npz")
        assert set(got) == set(want)
        for k in want:
            if k != "meta":
                assert np.array_equal(got[k], want[k]), (trial, k)
        assert json.loads(str(got["meta"]))["n_steps"] == STEPS
        _no_half_files(run)  # the resumed run removed the killed writer's temp files
        assert json.loads((run / "result.json").read_text())["steps"] == STEPS
    assert killed_mid_run >= 3  # the kills did fall inside runs


def test_an_object_cut_short_by_the_ctrl_c_prints_nothing_at_exit(tmp_path):
    """A Ctrl-C inside a constructor (numba's compiler objects, while a kernel loads) can
    leave an object whose ``__del__`` fails at interpreter exit; after the one line the
    command prints nothing more.  Here a plugin makes such an object and is interrupted."""
    (tmp_path / "cut_short.py").write_text(
        "class Half:\n"
        "    def __del__(self):\n"
        "        self.missing_attribute\n"
        "KEEP = Half()\n"
        "raise KeyboardInterrupt\n")
    proc = subprocess.run([*NETSIM, "validate", "horn_schunck", "--import", "cut_short.py"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr == "netsim: interrupted (Ctrl-C); no file was left half-written\n"


def test_an_interrupt_wrapped_by_class_creation_is_an_interrupt():
    """A Ctrl-C during a cold import reaches main as __set_name__'s RuntimeError (seen on a
    fresh venv: networkx's MultiGraph); it is an interrupt, any other error is not."""
    from netsim.cli.main import _caused_by_interrupt

    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise RuntimeError("Error calling __set_name__") from ki
    except RuntimeError as exc:
        assert _caused_by_interrupt(exc)
    assert not _caused_by_interrupt(RuntimeError("a netsim bug"))
