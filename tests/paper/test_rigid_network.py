"""The rigid-motion networks whole: tracks reach the records frame by frame, a run reports
its readouts and members, the clock must match the input schedule, and the shipped
networks are their generator's output.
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


def test_shipped_rigid_networks_match_their_generator(tmp_path):
    """networks/rigid_motion*.yaml are written by networks/tools/make_rigid_networks.py."""
    import subprocess
    import sys

    root = ROOT
    subprocess.run([sys.executable, str(root / "networks/tools/make_rigid_networks.py"),
                    str(tmp_path)], check=True)
    for name in ("rigid_motion", "rigid_motion_great_circle", "rigid_motion_velocity_pairs"):
        assert (tmp_path / f"{name}.yaml").read_text() == \
            (root / "networks" / f"{name}.yaml").read_text(), (
            f"networks/{name}.yaml differs from its generator; run "
            f"python networks/tools/make_rigid_networks.py networks")
