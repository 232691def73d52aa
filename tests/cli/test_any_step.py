"""Any step, any unit: `inspect` / `plot` at `--step K` of a run or a config, units by
parameter value, and winners in axis units from `step --show`."""

from __future__ import annotations

import re

import pytest

import netsim
from netsim.cli.looking import open_target, parse_unit


@pytest.fixture(scope="module")
def foe_run(tmp_path_factory):
    from netsim.cli.main import main

    out = tmp_path_factory.mktemp("runs") / "foe"
    assert main(["run", "foe_points", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("k", [0, 2, 4, 5])
def test_inspect_step_k_of_a_run_is_a_fresh_run_after_k_steps(cli, foe_run, k):
    rc, out, err = cli("inspect", foe_run, "--unit", "foe[180,201]", "--step", k)
    assert rc == 0, err
    fresh = netsim.load("configs/foe_points.yaml")
    fresh.step(k)
    assert out.strip() == str(fresh.inspect("foe", (180, 201))).strip()
    assert out.startswith(f"foe[180, 201] after step {k}")


def test_the_replay_has_the_runs_bits(foe_run):
    import numpy as np

    replay = open_target(str(foe_run), 3)
    fresh = netsim.load("configs/foe_points.yaml")
    fresh.step(3)
    for name, pop in fresh.model.populations.items():
        assert np.array_equal(replay.model.populations[name].state, pop.state), name


def test_inspect_a_config_at_a_step(cli):
    rc, out, err = cli("inspect", "configs/hs_sinusoid1.yaml", "--unit", "flow[10,12]",
                       "--step", "10", "--set", "stimulus.shape=[20, 24]")
    assert rc == 0, err
    sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    sim.step(10)
    assert out.strip() == str(sim.inspect("flow", (10, 12))).strip()


def test_a_unit_by_parameter_value_is_the_nearest_bin(cli, foe_run):
    sim = open_target(str(foe_run))
    pop, index = parse_unit("foe[foe_x=50.0, foe_y=75.0]", sim)
    centres = sim.model.populations["foe"].axis_centres()
    steps = [c[1] - c[0] for c in centres]
    for c, i, v, s in zip(centres, index, (50.0, 75.0), steps):
        assert abs(c[i] - v) <= s / 2 + 1e-9
    rc, out, err = cli("inspect", foe_run, "--unit", "foe[foe_y=75.0, foe_x=50.0]")
    assert rc == 0 and out.startswith(f"foe[{index[0]}, {index[1]}]")


@pytest.mark.parametrize("unit, words", [
    ("foe[foe_x=50, foe_z=1]", "no axis 'foe_z'"),
    ("foe[foe_x=50]", "missing foe_y"),
    ("foe[foe_x=1e9, foe_y=1]", "outside the axis range"),
    ("flow[u=1, v=2]", "name its units by index"),
    ("foe[foe_x=abc, foe_y=1]", "expected axis=value"),
])
def test_bad_parameter_values_are_one_line_errors(cli, foe_run, unit, words):
    rc, out, err = cli("inspect", foe_run, "--unit", unit)
    assert rc == 2 and words in err and err.count("\n") == 1


def test_a_step_beyond_the_run_is_refused(cli, foe_run):
    rc, out, err = cli("inspect", foe_run, "--unit", "flow[1,1]", "--step", "6")
    assert rc == 2 and "reached step 5" in err


def test_plot_at_a_step(cli, foe_run, tmp_path):
    rc, out, err = cli("plot", foe_run, "--population", "lines", "--step", "1",
                       "--out", tmp_path / "l.png")
    assert rc == 0, err
    assert (tmp_path / "l.png").read_bytes()[:4] == b"\x89PNG"


def test_step_show_prints_winners_in_axis_units(cli):
    rc, out, err = cli("step", "foe_points", "--steps", "5", "--show", "foe_peaks")
    assert rc == 0, err
    line = [l for l in out.splitlines() if "winner" in l][-1]
    m = re.search(r"foe_x=([-0-9.]+) px, foe_y=([-0-9.]+) px", line)
    assert m and abs(float(m.group(1)) - 50.0) < 1.0 and abs(float(m.group(2)) - 75.0) < 1.0
