"""A config's `network` may name a shipped network; `--set network=NAME` picks a variant."""

from __future__ import annotations

import pytest
from conftest import ROOT, write

from netsim.errors import NetsimError
from netsim.spec.config import load_config


@pytest.mark.parametrize("name", ["rigid_motion_great_circle", "rigid_motion_velocity_pairs",
                                  "rigid_motion_great_circle.yaml"])
def test_set_network_takes_a_shipped_name(name):
    exp = load_config(ROOT / "configs" / "experiment1.yaml", [f"network={name}"])
    assert exp.network.name == name.removesuffix(".yaml")
    assert exp.network.file == str((ROOT / "networks" / f"{exp.network.name}.yaml").resolve())


def test_a_file_beside_the_config_wins_over_the_shipped_name(tmp_path):
    mine = (ROOT / "networks" / "horn_schunck.yaml").read_text()
    write(tmp_path / "horn_schunck.yaml", mine.replace("name: horn_schunck", "name: mine"))
    cfg = write(tmp_path / "c.yaml", (ROOT / "configs" / "hs_sinusoid1.yaml").read_text()
                .replace("network: ../networks/horn_schunck.yaml", "network: horn_schunck"))
    assert load_config(cfg).network.name == "mine"


def test_a_misspelt_network_name_suggests_the_shipped_one():
    with pytest.raises(NetsimError, match="did you mean 'rigid_motion_great_circle'") as exc:
        load_config(ROOT / "configs" / "experiment1.yaml", ["network=rigid_motion_great_circel"])
    assert exc.value.key == "network"
