"""The measurement noise declared once (issue 11): ``measurement.velocity_noise`` (or an npz
archive's ``velocity_noise``) is the stimulus quantity ``velocity_noise``, which every link
of the shipped rigid networks whose votes carry it takes when the network is built
(``netsim.spec.network.resolve_network``), with the velocity-pairs network's masking
across frames (``member_gate``'s ``gate``).  The one key must give exactly what the same
numbers set link by link give; with no noise declared the votes are the paper's exact
lines.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import ROOT

from netsim.errors import NetsimError
from netsim.experiment import sized_experiment
from netsim.spec.config import load_config
from netsim.stimuli import Tracks, load_tracks

CONFIG = ROOT / "configs" / "experiment2.yaml"
#: A small case: 40 body points and 40 noise vectors over three frames, 1 % velocity noise.
SMALL = ("stimulus.n_points=40", "stimulus.n_frames=3", "run.steps=21",
         "stimulus.velocity_noise=0.01")
#: What carries the noise, per network: the links' relation params and the gate.
CARRIERS = {
    "rigid_motion": ["links.spin_votes.params.velocity_noise",
                     "links.member_votes.params.velocity_noise"],
    "rigid_motion_great_circle": ["links.spin_votes.params.velocity_noise",
                                  "links.member_votes.params.velocity_noise"],
    "rigid_motion_velocity_pairs": ["links.spin_votes.params.velocity_noise",
                                    "links.member_votes.params.velocity_noise",
                                    "links.omega_votes.params.velocity_noise",
                                    "links.omega_fine_votes.params.velocity_noise",
                                    "populations.accel_late.unit.gate"],
}


def _value(net, key: str):
    node = net.raw
    for part in key.split("."):
        node = node[part]
    return node


def _sized(sets):
    return sized_experiment(load_config(CONFIG, list(sets))).network


@pytest.mark.parametrize("network", list(CARRIERS))
def test_one_setting_resolves_into_every_link_that_carries_it(network):
    net_sets = () if network == "rigid_motion" else (f"network={network}",)
    one = _sized((*SMALL, *net_sets, "measurement.velocity_noise=0.01"))
    by_link = _sized((*SMALL, *net_sets, *(f"{k}=0.01" for k in CARRIERS[network])))
    exact = _sized((*SMALL, *net_sets))
    for key in CARRIERS[network]:
        assert _value(one, key) == 0.01, key
        assert _value(exact, key) == 0.0, key  # nothing declared: exact votes, no masking
    # The whole resolved network is the one the same numbers set link by link give.
    assert dict(one.raw) == dict(by_link.raw)
    assert one.params_from_data == [] and exact.params_from_data == []


def test_one_setting_gives_the_per_link_result(cli, tmp_path):
    """Same result.json numbers from the one key as from the five per-link settings, on a
    tiny noisy case through the velocity-pairs network (that the one key reaches every
    link, and nothing with no noise declared, is the test above)."""
    results = {}
    forms = {"one": ("measurement.velocity_noise=0.01",),
             "links": tuple(f"{k}=0.01" for k in CARRIERS["rigid_motion_velocity_pairs"])}
    tiny = ("stimulus.n_points=20", "stimulus.n_frames=2", "run.steps=14",
            "stimulus.velocity_noise=0.01")  # two frames: the pairs vote from the first
    for name, sets in forms.items():
        argv = ["run", CONFIG, "--out", tmp_path / name, "--no-progress"]
        for s in (*tiny, "network=rigid_motion_velocity_pairs", *sets):
            argv += ["--set", s]
        rc, _, err = cli(*argv)
        assert rc == 0, err
        results[name] = json.loads((tmp_path / name / "result.json").read_text())
    one, links = results["one"], results["links"]
    assert one["estimate"]["rigid"]["found"] == "motion"
    assert one["estimate"] == links["estimate"] and one["errors"] == links["errors"]
    assert one["readouts"] == links["readouts"]
    resolved = (tmp_path / "one" / "config.resolved.yaml").read_text()
    assert "measurement: {velocity_noise: 0.01}" in resolved
    assert "gate: 0.01" in resolved and "velocity_noise: velocity_noise" not in resolved


def test_npz_archive_declares_its_noise_and_the_config_overrides_it(tmp_path):
    rng = np.random.default_rng(0)
    P, V = rng.normal(size=(3, 20, 3)), rng.normal(size=(3, 20, 3))
    path = tmp_path / "t.npz"
    np.savez(path, positions=P, velocities=V, velocity_noise=0.02)
    assert load_tracks(path).velocity_noise == 0.02
    stim = f"stimulus={{kind: npz, path: {path}}}"
    key = "links.member_votes.params.velocity_noise"
    assert _value(_sized((stim,)), key) == 0.02
    assert _value(_sized((stim, "measurement.velocity_noise=0.005")), key) == 0.005
    assert _value(_sized((stim, "measurement.velocity_noise=0")), key) == 0.0
    bad = tmp_path / "bad.npz"
    np.savez(bad, positions=P, velocities=V, velocity_noise=[0.01, 0.02])
    with pytest.raises(NetsimError, match="velocity_noise.*expected a scalar"):
        load_tracks(bad)
    with pytest.raises(NetsimError, match="velocity_noise.*>= 0"):
        Tracks(P, V, velocity_noise=-0.1)
    with pytest.raises(NetsimError, match="measurement.velocity_noise.*>= 0"):
        load_config(CONFIG, ["measurement.velocity_noise=-1"])


def test_an_unresolved_parameter_is_refused_when_built():
    from netsim.builder.builder import build

    exp = load_config(CONFIG, list(SMALL))
    assert ("links", "spin_votes", "params", "velocity_noise") in exp.network.params_from_data
    with pytest.raises(NetsimError, match="velocity_noise.*not resolved"):
        build(exp.network, (1, 80))
