"""netsim run --resume: a resumed run gives the bits an uninterrupted run gives, and a checkpoint
that does not fit the network is a user error that leaves it alone.
"""

from __future__ import annotations

import json

import numpy as np
from conftest import ROOT, assert_same_npz, hs_config, load_npz, meta

CAMERA = str(ROOT / "configs/hs_camera_translate.yaml")
SMALL_CAMERA = ["--set", "stimulus.size=48", "--set", "stimulus.n_frames=3",
                "--set", "input.every=30", "--no-progress"]


# ---------------------------------------------------------------- run, resume


def test_resume_through_the_cli_is_bit_identical(cli, kitchen_sink, tmp_path):
    full, part = tmp_path / "full", tmp_path / "part"
    rc, out, err = cli("run", kitchen_sink, "--out", full)
    assert rc == 0, err
    assert json.loads((full / "result.json").read_text())["steps"] == 50
    rc, out, err = cli("run", kitchen_sink, "--steps", 25, "--out", part)
    assert rc == 0, err
    assert meta(load_npz(part / "checkpoint.npz"))["n_steps"] == 25
    rc, out, err = cli("run", kitchen_sink, "--resume", part, "--steps", 25)
    assert rc == 0, err
    result = json.loads((part / "result.json").read_text())
    assert result["steps"] == 50 and result["steps_this_run"] == 25
    assert_same_npz(full / "checkpoint.npz", part / "checkpoint.npz")
    assert_same_npz(full / "probes.npz", part / "probes.npz")
    # config.resolved.yaml is itself a runnable config that gives the same bits.
    again = tmp_path / "again"
    rc, out, err = cli("run", full / "config.resolved.yaml", "--out", again)
    assert rc == 0, err
    assert_same_npz(full / "checkpoint.npz", again / "checkpoint.npz")


def test_resume_camera_config(cli, tmp_path):
    full, part = tmp_path / "full", tmp_path / "part"
    sets = [*SMALL_CAMERA, "--set", "run.steps=50"]
    assert cli("run", CAMERA, *sets, "--out", full)[0] == 0
    assert cli("run", CAMERA, *sets, "--steps", 25, "--out", part)[0] == 0
    assert cli("run", CAMERA, *sets, "--resume", part, "--steps", 25)[0] == 0
    a, b = load_npz(full / "checkpoint.npz"), load_npz(part / "checkpoint.npz")
    states = [k for k in a if k.startswith("state/")]
    assert states and all(np.array_equal(a[k], b[k]) for k in states)
    assert meta(a)["n_steps"] == meta(b)["n_steps"] == 50
    # Different seeds are not needed to change a deterministic network; same seed, same
    # bits was checked above.  The metrics agree too.
    ra = json.loads((full / "result.json").read_text())
    rb = json.loads((part / "result.json").read_text())
    assert ra["metrics"] == rb["metrics"] and ra["metrics"]["aae_deg"] > 0


def test_resume_with_a_different_stencil_is_a_user_error(cli, hs_run, tmp_path):
    before = (hs_run / "checkpoint.npz").read_bytes()
    rc, _, err = cli("run", hs_config(tmp_path), "--resume", hs_run, "--steps", 1,
                     "--set", "links.avg.offsets=[[0, 1]]", "--set", "links.avg.weights=[1]")
    assert rc == 2 and len(err.splitlines()) == 1
    # Refused before the checkpoint is read: the run's own config holds its stencil.
    assert "links.avg.offsets: differs from the run's config.resolved.yaml" in err
    assert (hs_run / "checkpoint.npz").read_bytes() == before
