"""``netsim animate``: a GIF with one frame per probe record; one-line errors."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from netsim.simulate.checkpoint import load as load_npz


@pytest.fixture
def finished(cli, kitchen_sink, tmp_path):
    d = tmp_path / "run"
    rc, out, err = cli("run", kitchen_sink, "--out", d)
    assert rc == 0, err
    return d


def _frames(path) -> list[np.ndarray]:
    im = Image.open(path)
    out = []
    for i in range(im.n_frames):
        im.seek(i)
        out.append(np.asarray(im.convert("L"), float))
    return out


@pytest.mark.parametrize(("population", "field", "key"), [
    ("flow", None, "flow.u"),          # the one probed field
    ("marks", "output", "marks.output"),
])
def test_frame_count_is_the_probe_records(cli, finished, tmp_path, population, field, key):
    out = tmp_path / f"{population}.gif"
    args = ["animate", finished, "--population", population, "--out", out]
    if field:
        args += ["--field", field]
    rc, text, err = cli(*args)
    assert rc == 0, err
    probes = load_npz(finished / "probes.npz")
    n = len(probes[key + ".steps"])
    assert n == {"flow.u": 11, "marks.output": 8}[key]  # every 5 / every 7 over 50 steps
    frames = _frames(out)
    assert len(frames) == n and f"({n} frames)" in text
    # The frames differ where the records do (the flow relaxes; GIF palettes quantise).
    changes = [float(np.abs(a - b).mean()) for a, b in zip(frames, frames[1:])]
    recs = probes[key]
    moved = [float(np.abs(a - b).max()) > 1e-3 for a, b in zip(recs, recs[1:])]
    assert any(c > 0 for c, m in zip(changes, moved) if m)
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize(("args", "text"), [
    (["--population", "gradient"], "population 'gradient' was not probed; probed: flow (u), "
                                   "marks (potential, output)"),
    (["--population", "marks"], "several probed fields (potential, output); name one with "
                                "--field"),
    (["--population", "flow", "--field", "v"], "field 'v' of population 'flow' was not "
                                               "probed; probed: u"),
])
def test_unprobed_populations_are_one_line_errors(cli, finished, tmp_path, args, text):
    out = tmp_path / "x.gif"
    rc, _, err = cli("animate", finished, *args, "--out", out)
    assert rc == 2 and text in err and err.count("\n") == 1
    assert not out.exists() and not list(tmp_path.glob(".x.gif*"))


def test_animate_needs_a_gif_name_and_a_run(cli, finished, tmp_path):
    rc, _, err = cli("animate", finished, "--population", "flow", "--out", tmp_path / "a.png")
    assert rc == 2 and "expected a .gif file name" in err
    rc, _, err = cli("animate", tmp_path, "--population", "flow", "--out", tmp_path / "a.gif")
    assert rc == 2 and "not a run directory" in err
