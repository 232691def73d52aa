"""``netsim new``: commented starting files that carry the schema line, validate and run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, run_subprocess
from jsonschema import Draft202012Validator
from scipy import ndimage

from netsim.spec.jsonschema import document_schema
from netsim.spec.yamlio import load_yaml
from netsim.stimuli import sinusoid2

SCHEMA_LINE = "# yaml-language-server: $schema="


def _schema_of(path: Path) -> Path:
    first = path.read_text(encoding="utf-8").split("\n", 1)[0]
    assert first.startswith(SCHEMA_LINE), first
    return (path.parent / first[len(SCHEMA_LINE):]).resolve()


@pytest.fixture
def project(tmp_path, cli):
    """A fresh project folder with the tiny network and its config from ``netsim new``."""
    net = tmp_path / "networks" / "tiny.yaml"
    cfg = tmp_path / "configs" / "tiny.yaml"
    rc, out, err = cli("new", "network", "tiny", "--out", _mkparent(net))
    assert rc == 0, err
    rc, out, err = cli("new", "config", "tiny", "--network", net, "--out", _mkparent(cfg))
    assert rc == 0, err
    assert out.strip() == f"wrote {cfg}"
    return net, cfg


def _mkparent(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def test_new_files_point_at_the_repo_schemas_and_validate_against_them(project):
    net, cfg = project
    for path, kind in ((net, "network"), (cfg, "config")):
        schema_file = _schema_of(path)
        # No schemas/ above a tmp folder: the line points at this checkout's schema files.
        assert schema_file == (ROOT / "schemas" / f"{kind}.schema.json").resolve()
        data, _ = load_yaml(path)
        schema = json.loads(schema_file.read_text(encoding="utf-8"))
        errors = [e.message for e in Draft202012Validator(schema).iter_errors(data)]
        assert not errors, errors
        assert not list(Draft202012Validator(document_schema(kind)).iter_errors(data))


def test_new_files_prefer_a_projects_own_schemas(tmp_path, cli):
    (tmp_path / "schemas").mkdir()
    (tmp_path / "schemas" / "network.schema.json").write_text("{}", encoding="utf-8")
    out = _mkparent(tmp_path / "deep" / "networks" / "n.yaml")
    assert cli("new", "network", "n", "--out", out)[0] == 0
    assert out.read_text().splitlines()[0] == (
        "# yaml-language-server: $schema=../../schemas/network.schema.json")


def test_new_files_validate_and_run(project):
    net, cfg = project
    proc = run_subprocess("validate", net, cfg)
    assert proc.returncode == 0, proc.stderr
    assert "ok" in proc.stdout and "config 'tiny'" in proc.stdout
    run = net.parent.parent / "run"
    proc = run_subprocess("run", cfg, "--out", run, "--no-progress")
    assert proc.returncode == 0, proc.stderr
    assert "10 steps" in proc.stdout
    for name in ("config.resolved.yaml", "result.json", "probes.npz", "checkpoint.npz",
                 "activity.png"):
        assert (run / name).is_file(), name
    with np.load(run / "probes.npz") as probes:
        assert probes["activity.output"].shape[1:] == (16, 16)


def test_new_network_computes_what_its_comments_say(project):
    """The template's P-units, checked against the documented update written with numpy
    and scipy: p <- (1 - decay) p + beta (image + mean of the 4 neighbours' outputs that
    exist), output = clip(p, 0, 1); frame 0 of Sinusoid 2 held in ``image``."""
    import netsim

    net, cfg = project
    sim = netsim.load(cfg)
    sim.step(10)
    unit = load_yaml(net)[0]["populations"]["activity"]["unit"]
    beta, decay = unit["beta"], unit["decay"]
    image = sinusoid2(shape=(16, 16), n_frames=2).frames[0]
    cross = np.array([[0, 1, 0], [1, 0, 1], [0, 1, 0]], float)
    count = ndimage.correlate(np.ones_like(image), cross, mode="constant")
    p = np.zeros_like(image)
    out = np.zeros_like(image)
    for _ in range(10):
        lateral = ndimage.correlate(out, cross, mode="constant") / count
        p = (1 - decay) * p + beta * (image + lateral)
        out = np.clip(p, 0.0, 1.0)
    np.testing.assert_allclose(sim["activity"].field("potential"), p, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sim["activity"].field("output"), out, rtol=1e-12, atol=1e-12)
    assert 0.05 < out.mean() < 0.95  # the starting gain keeps the output unsaturated


def test_new_config_for_the_horn_schunck_network_runs_with_metrics(tmp_path, cli):
    cfg = _mkparent(tmp_path / "configs" / "hs.yaml")
    rc, _, err = cli("new", "config", "hs", "--network", ROOT / "networks" / "horn_schunck.yaml",
                     "--out", cfg)
    assert rc == 0, err
    data, _ = load_yaml(cfg)
    assert data["input"] == {"population": "image", "fields": ["f0", "f1"], "every": 0}
    assert data["metrics"]["population"] == "flow"
    assert (cfg.parent / data["network"]).resolve() == (ROOT / "networks" /
                                                        "horn_schunck.yaml").resolve()
    proc = run_subprocess("run", cfg, "--out", tmp_path / "run", "--no-progress")
    assert proc.returncode == 0, proc.stderr
    result = json.loads((tmp_path / "run" / "result.json").read_text())
    assert np.isfinite(result["metrics"]["aae_deg"])


def test_new_refuses_to_overwrite(project, cli):
    net, cfg = project
    before = net.read_bytes()
    rc, out, err = cli("new", "network", "other", "--out", net)
    assert rc == 2
    assert err.strip().splitlines() == [
        f"netsim: error: {net}: file exists; netsim new never overwrites: choose another "
        f"--out or remove it"]
    assert net.read_bytes() == before
    rc, _, err = cli("new", "config", "x", "--network", net, "--out", cfg)
    assert rc == 2 and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv,message", [
    (("new", "config", "c"), "--network: a config needs the network it runs"),
    (("new", "network", "n", "--network", "x.yaml"), "--network: --network is for"),
    (("new", "network", "a/b"), "NAME: expected a name"),
    (("new", "config", "c", "--network", "missing.yaml"), "file does not exist"),
    (("new", "thing", "c"), "invalid choice: 'thing'"),
])
def test_new_usage_errors_are_one_line(tmp_path, cli, monkeypatch, argv, message):
    monkeypatch.chdir(tmp_path)
    rc, out, err = cli(*argv)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not list(tmp_path.rglob("*.yaml"))


def test_new_defaults_to_the_usual_folders_and_prints_with_dash(tmp_path, cli, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli("new", "network", "n1")[0] == 0
    assert (tmp_path / "networks" / "n1.yaml").is_file()
    rc, out, _ = cli("new", "config", "c1", "--network", "networks/n1.yaml")
    assert rc == 0
    data, _ = load_yaml(tmp_path / "configs" / "c1.yaml")
    assert data["network"] == "../networks/n1.yaml" and data["name"] == "c1"
    rc, out, _ = cli("new", "network", "printed", "--out", "-")
    assert rc == 0 and out.startswith(SCHEMA_LINE) and "name: printed" in out
    assert not (tmp_path / "networks" / "printed.yaml").exists()


def test_new_quotes_names_yaml_would_misread(tmp_path, cli):
    out = _mkparent(tmp_path / "n" / "true.yaml")
    assert cli("new", "network", "true", "--out", out)[0] == 0
    assert load_yaml(out)[0]["name"] == "true"  # a string, not the boolean
