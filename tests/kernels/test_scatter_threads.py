"""The compiled scatter split between threads gives the one-thread numbers bit for bit.

Only votes of weight 1 into whole-number accumulators are split (their float64 sums are
exact in any order); weighted votes and votes that need the repeated-bin stamp never are.
``PARALLEL_MIN`` and ``PARALLEL_PER_BIN`` are lowered here so that small inputs split too.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, line_network
from test_kernels import assert_bits_equal, needs_numba

import netsim
import netsim.builder.links.constraint as constraint
from netsim.builder.builder import build

pytestmark = needs_numba


@pytest.fixture
def split(monkeypatch):
    """Two threads, a split from 1,000 votes a thread and as many votes as bins; records
    how calls were split."""
    monkeypatch.setenv("NETSIM_THREADS", "2")
    monkeypatch.setattr(constraint, "PARALLEL_MIN", 1000)
    monkeypatch.setattr(constraint, "PARALLEL_PER_BIN", 1)
    seen = []
    parts = constraint._parts

    def spy(shape, weighted, distinct, size=0):
        out = parts(shape, weighted, distinct, size)
        seen.append(len(out))
        return out

    monkeypatch.setattr(constraint, "_parts", spy)
    return seen


def test_parts_cover_the_rows_once_and_only_for_unweighted_votes(monkeypatch):
    monkeypatch.setenv("NETSIM_THREADS", "3")
    monkeypatch.setattr(constraint, "PARALLEL_MIN", 10)
    monkeypatch.setattr(constraint, "PARALLEL_PER_BIN", 1)
    p = constraint._parts((101, 7), False, True)
    assert len(p) == 12 and p[0][0] == 0 and p[-1][1] == 101  # four a thread
    assert all(a[1] == b[0] for a, b in zip(p, p[1:]))
    assert constraint._parts((101, 7), True, True) == [(0, 101)]   # weighted
    assert constraint._parts((101, 7), False, False) == [(0, 101)]  # repeated bins
    assert constraint._parts((2, 7), False, True) == [(0, 2)]       # 14 votes < 2 x 10
    assert constraint._parts((101, 7), False, True, 1000) == [(0, 101)]  # 707 votes, 1000 bins


def test_hough_line_split_between_threads(split):
    from skimage import data, feature
    from skimage.transform import hough_line

    image = feature.canny(data.camera()[::2, ::2].astype(float), sigma=2)
    angles = np.linspace(-np.pi / 2, np.pi / 2, 180, endpoint=False)
    model = build(line_network(image.shape, angles), kernels="numba")
    model.populations["edges"].state[0] = image
    H = model.links["votes"].votes()
    assert max(split) == 8  # two threads, four parts each
    assert_bits_equal(H, hough_line(image, angles)[0].astype(np.float64), "H")


def test_rigid_network_split_between_threads_equals_numpy(split):
    """Experiment 2 with 400 records, 9 frames: every state array, enabled bit and probe
    the same bytes as the numpy reference's, with the T-space votes split in two."""
    over = ["stimulus.n_points=200", "populations.members.axis.bins=400",
            "populations.members.axis.range=[0, 399]"]
    arrays = {}
    for kernels in ("numpy", "numba"):
        sim = netsim.load(ROOT / "configs/experiment2.yaml", [*over, f"run.kernels={kernels}"])
        sim.step(54)
        arrays[kernels] = sim.checkpoint_arrays()
    assert max(split) == 8  # two threads, four parts each
    for k, a in arrays["numpy"].items():
        if k != "meta":
            assert_bits_equal(arrays["numba"][k], a, k)
