"""Regression tests for bugs found in review of the science modules."""

from __future__ import annotations

import pytest

from netsim.errors import NetsimError
from netsim.paper import EXPERIMENTS, run_rigid


def test_run_rigid_names_a_members_axis_that_does_not_fit_the_records():
    # 300 records but the shipped members axis has 200 bins: the records past the axis
    # were never tested and run.errors() died on a shape mismatch in precision_recall.
    with pytest.raises(NetsimError) as info:
        run_rigid(EXPERIMENTS["experiment1"], ["stimulus.n_points=300"])
    err = info.value
    assert err.key == "populations.members.axis"
    assert "200 record bins" in str(err) and "300 records" in str(err)
    assert "bins: 300, range: [0, 299]" in str(err)


@pytest.mark.parametrize("kind, key, bad", [
    ("rigid_tracks", "rng", {"a": 1}),      # the loader fuzz test's mutation: a mapping
    ("rigid_tracks", "rng", -1),
    ("rigid_tracks", "rng", "x"),
    ("rigid_images", "rng", 1.5),
    ("random_points", "seed", None),
    ("random_points", "focal", "x"),
    ("motorcycle", "sigma", [1, 2]),
    ("motorcycle", "sigma", -1.0),
])
def test_bad_stimulus_parameters_are_user_errors(kind, key, bad):
    # These reached numpy (TypeError / ValueError tracebacks) instead of naming the key.
    from netsim.stimuli import make_stimulus

    with pytest.raises(NetsimError) as info:
        make_stimulus(kind, **{key: bad})
    assert info.value.key == f"stimulus.{key}"


def test_seeds_still_give_numpys_streams():
    import numpy as np

    from netsim.stimuli import random_points, rigid_tracks

    a = rigid_tracks(n_points=5, n_frames=2, rng=3)
    b = rigid_tracks(n_points=5, n_frames=2, rng=np.random.default_rng(3))
    assert np.array_equal(a.positions, b.positions)
    p = random_points(n_points=10, size=16, foe=(4.0, 5.0), seed=np.int64(2))
    q = random_points(n_points=10, size=16, foe=(4.0, 5.0), seed=2)
    assert np.array_equal(p.flow, q.flow)


def test_netsim_run_refuses_more_records_than_members_bins(cli, tmp_path):
    # Caught when the network is built (the relation's check), before anything is written:
    # records past the members axis were silently never tested.
    from conftest import ROOT

    out = tmp_path / "run"
    rc, _, err = cli("run", ROOT / "configs" / "experiment1.yaml", "--set",
                     "stimulus.n_points=300", "--out", out, "--no-progress")
    assert rc == 2 and not out.exists()
    line = err.strip()
    assert "\n" not in line and "populations.members.axis" in line
    assert "200 record bins" in line and "300 records" in line
    assert "{bins: 300, range: [0, 299]}" in line
