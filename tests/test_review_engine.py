"""Regression tests for the engine review: user mistakes give one-line errors (exit 2)
before anything is written, and a run's figures overlay the truth its metrics use."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT, write

import netsim
from netsim.errors import NetsimError
from netsim.rundir import run_experiment
from netsim.spec.config import load_config

HS = (ROOT / "networks/horn_schunck.yaml").as_posix()


def hs_config(tmp_path, extra: str = "") -> str:
    return str(write(tmp_path / "hs.yaml", f"""
        network: {HS}
        stimulus: {{kind: square, shape: [24, 24], side: 8, n_frames: 3}}
        input: {{population: image, fields: [f0, f1]}}
        run: {{steps: 3, progress: false}}
        {extra}
        """))


@pytest.fixture
def hs_run(cli, tmp_path):
    d = tmp_path / "run"
    rc, out, err = cli("run", hs_config(tmp_path), "--out", d)
    assert rc == 0, err
    return d


@pytest.mark.parametrize("unit", ["flow[1-2]", "flow[1 2]", "flow[,]", "flow[1,,2]"])
def test_inspect_malformed_index_is_a_user_error(cli, hs_run, unit):
    rc, out, err = cli("inspect", hs_run, "--unit", unit)
    assert rc == 2 and len(err.splitlines()) == 1 and "expected POP[i,j]" in err


def test_inspect_index_with_spaces_and_trailing_comma(cli, hs_run):
    rc, out, err = cli("inspect", hs_run, "--unit", " flow[ 3 , 4 , ] ")
    assert rc == 0, err
    assert out.splitlines()[0] == "flow[3, 4] after step 3"


def test_metrics_on_a_stimulus_without_flow_fail_before_the_run(cli, tmp_path):
    exp1 = (ROOT / "configs/experiment1.yaml").read_text()
    cfg = write(tmp_path / "e1.yaml", exp1.replace("../networks", (ROOT / "networks")
                                                   .as_posix())
                + "metrics: {population: records, fields: [vx, vy]}\n")
    out = tmp_path / "out"
    rc, _, err = cli("run", cfg, "--out", out, "--set", "run.steps=1")
    assert rc == 2 and len(err.splitlines()) == 1
    assert "metrics: stimulus 'rigid_tracks' has no true flow" in err
    assert not out.exists()  # nothing written


def test_resume_with_a_different_stencil_is_a_user_error(cli, hs_run, tmp_path):
    before = (hs_run / "checkpoint.npz").read_bytes()
    rc, _, err = cli("run", hs_config(tmp_path), "--resume", hs_run, "--steps", 1,
                     "--set", "links.avg.offsets=[[0, 1]]", "--set", "links.avg.weights=[1]")
    assert rc == 2 and len(err.splitlines()) == 1
    # Refused before the checkpoint is read: the run's own config holds its stencil.
    assert "links.avg.offsets: differs from the run's config.resolved.yaml" in err
    assert (hs_run / "checkpoint.npz").read_bytes() == before


def test_one_frame_window_is_a_user_error(tmp_path):
    sim = netsim.load(hs_config(tmp_path), ["input.fields=[f0]",
                                            "links.frames_in.fields=[f0]"])
    with pytest.raises(NetsimError, match="at least two frames; found 1") as info:
        sim.step(1)
    assert info.value.key == "populations.gradient.sites.frames"


def test_figures_overlay_the_truth_frame_of_the_metrics(tmp_path, monkeypatch):
    cfg = hs_config(tmp_path, "metrics: {population: flow, truth_frame: 1}\n"
                    "        figures: [{population: flow}]")
    exp = load_config(cfg)
    seen = {}

    def fake_plot(pop, field, path, step=None, truth=None):
        seen["truth"] = truth
        return path

    monkeypatch.setattr("netsim.viz.maps.plot_population", fake_plot)
    result = run_experiment(exp, tmp_path / "out", progress=False)
    assert result["metrics"]["truth_frame"] == 1
    flow = netsim.load(cfg).stimulus.flow
    assert not np.array_equal(flow[0], flow[1])  # the two frames are told apart
    np.testing.assert_array_equal(seen["truth"][0], flow[1, ..., 0])
    np.testing.assert_array_equal(seen["truth"][1], flow[1, ..., 1])


def test_recursive_yaml_alias_is_a_user_error(cli, tmp_path):
    path = write(tmp_path / "rec.yaml", "populations: &x\n  a: *x\n")
    rc, _, err = cli("validate", path)
    assert rc == 2 and len(err.splitlines()) == 1 and "recursive alias" in err
    assert err.startswith(f"netsim: error: {path}: malformed YAML")


def test_exponent_without_a_dot_is_a_number(tmp_path):
    """YAML 1.1 reads ``1e-6`` as a string; netsim reads it as YAML 1.2 and JSON do."""
    from netsim.spec.config import parse_set
    from netsim.spec.yamlio import parse_yaml

    data, _ = parse_yaml("a: 1e-6\nb: -2E3\nc: .5e1\nd: e1\ne: '1e-6'\nf: 12\n")
    assert data == {"a": 1e-6, "b": -2000.0, "c": 5.0, "d": "e1", "e": "1e-6", "f": 12}
    assert parse_set("run.settle_tol=1e-6") == (("run", "settle_tol"), 1e-6)
    exp = load_config(hs_config(tmp_path, "overrides: {populations.flow.unit.lambda: 5e-1}"),
                      ["run.settle_tol=1e-6"])
    assert exp.config["run"]["settle_tol"] == 1e-6
    assert exp.network.populations["flow"].unit.params["lambda"] == 0.5


@pytest.mark.parametrize("override, word", [
    # Both refused before anything is generated (the stimulus size check, issue 13).
    ("stimulus.shape=[1000000, 1000000]", "too large"),
    ("stimulus.shape=[100000000000, 100000000000]", "too large"),       # numpy ValueError
])
def test_a_stimulus_too_large_for_memory_is_a_one_line_user_error(cli, tmp_path, override,
                                                                   word):
    from conftest import ROOT

    out = tmp_path / "run"
    rc, _, err = cli("run", ROOT / "configs" / "hs_sinusoid1.yaml", "--set", override,
                     "--out", out, "--no-progress")
    assert rc == 2 and not out.exists()
    line = err.strip()
    assert "\n" not in line and "stimulus" in line and word in line
