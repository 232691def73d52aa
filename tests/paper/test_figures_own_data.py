"""`netsim figures --configs DIR` on a user's own tracks (issue 11: "works on one's own
data, truth optional"): the figures and the report are written, the estimates are the ones
`netsim run` gives on the same config, nothing is scored against a truth the tracks lack,
and recursive filtering is scored against the tracks' labels when they have them."""

from __future__ import annotations

import json
import re

from conftest import ROOT

import netsim


def _own_configs(tmp_path):
    """experiment1.yaml and experiment2.yaml in a folder of their own, fed the shipped
    experiments' first five frames saved as archives without the generator's truth:
    Experiment 1's without labels, Experiment 2's with them (five frames, not the
    experiments' nine: the figures' TIME = 9 panels go, the rest stays)."""
    from netsim.stimuli.npz import save_tracks
    from netsim.stimuli.tracks import Tracks

    configs = tmp_path / "configs"
    configs.mkdir()
    for name, labelled in (("experiment1", False), ("experiment2", True)):
        st = netsim.load(ROOT / "configs" / f"{name}.yaml").stimulus
        npz = tmp_path / f"{name}.npz"
        save_tracks(Tracks(st.positions[:5], st.velocities[:5],
                           st.labels if labelled else None), npz)
        text = (ROOT / "configs" / f"{name}.yaml").read_text()
        text = text.replace("network: ../networks/", f"network: {ROOT}/networks/")
        text = re.sub(r"stimulus:\n(  .*\n)+", f"stimulus: {{kind: npz, path: {npz}}}\n", text)
        (configs / f"{name}.yaml").write_text(text)
    return configs


def test_figures_on_tracks_without_truth_reports_the_estimates(cli, tmp_path):
    configs = _own_configs(tmp_path)
    out = tmp_path / "out"
    rc, stdout, err = cli("figures", "--configs", configs, "--out", out, "--no-progress")
    assert rc == 0, err
    for n in (4, 6, 7, 8, 9, 10, 11, 12):
        assert (out / f"figure{n}.png").stat().st_size > 10_000
    assert (out / "report.html").is_file()
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "carry no generator truth" in report and "FAILS" not in report
    assert report.count("| no truth |") == 12 and "deg from the truth" not in report
    results = json.loads((out / "results.json").read_text())
    for name in ("experiment1", "experiment2"):
        e = results[name]
        assert e["truth"] is None and e["omega_deg"] is None  # NaN: not scored
        # The same estimate as `netsim run` on the same config.
        rc, _, err = cli("run", configs / f"{name}.yaml", "--out", tmp_path / f"run_{name}",
                         "--no-progress")
        assert rc == 0, err
        run = json.loads((tmp_path / f"run_{name}" / "result.json").read_text())
        rigid = run["estimate"]["rigid"]
        assert e["estimate"]["magnitude"] == rigid["magnitude"]
        assert e["estimate"]["omega"] == rigid["omega"]
        assert e["estimate"]["v_b"] == rigid["v_b"]
    # Labels only in Experiment 2's archive: its members against them; Experiment 1's
    # recursive filtering cannot be scored.
    assert results["experiment1"]["precision"] is None
    assert (results["experiment2"]["precision"], results["experiment2"]["recall"]) == (1.0, 1.0)
    lines = {line.split(":")[0]: line for line in stdout.splitlines()}
    assert "no truth to score against" in lines["experiment1"]
    assert "no labels" in lines["experiment1"]
    assert "precision/recall 1.000/1.000 against the labels" in lines["experiment2"]
    # The estimate is printed, not NaN errors.
    assert "nan" not in lines["experiment1"] + lines["experiment2"]
    assert f"{results['experiment2']['estimate']['magnitude']:.6g} rad/frame" in \
        lines["experiment2"]
