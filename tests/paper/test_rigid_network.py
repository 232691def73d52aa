"""The rigid-motion networks whole: tracks reach the records frame by frame, a run reports
its readouts and members, and the clock must match the input schedule.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import netsim

CONFIG1 = str(ROOT / "configs" / "experiment1.yaml")


# ------------------------------------------------------------------------ input, units


def test_tracks_reach_the_records_frame_by_frame():
    sim = netsim.load(CONFIG1)
    tr = sim.stimulus
    every = sim.experiment.config["input"]["every"]
    assert sim["records"].shape == (1, tr.n_points)
    for k in range(3):
        np.testing.assert_array_equal(sim["records"].field("x")[0], tr.positions[k, :, 0])
        np.testing.assert_array_equal(sim["records"].field("vz")[0], tr.velocities[k, :, 2])
        assert np.all(sim["records"].field("t") == k * tr.meta["dt"])
        sim.step(every)


# ------------------------------------------------------------------------- whole network


def test_network_run_reports_readouts_and_members(tmp_path):
    from netsim.rundir import run_experiment
    from netsim.spec.config import load_config

    config = ROOT / "configs" / "experiment2.yaml"
    result = run_experiment(load_config(config), tmp_path / "run", progress=False)
    assert not result["interrupted"]
    assert {"omega_star", "omega_fine_star", "Tx_star", "Tz_fine_star"} <= set(
        result["readouts"])
    probes = np.load(tmp_path / "run" / "probes.npz")
    assert any("members" in k for k in probes.files)


def test_clock_must_match_the_input_schedule():
    from netsim.paper.experiments import run_rigid

    with pytest.raises(netsim.NetsimError, match="input.every"):
        run_rigid(CONFIG1, ["input.every=5"])
