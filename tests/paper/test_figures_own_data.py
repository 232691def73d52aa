"""`netsim figures --configs DIR` with a user's own tracks: a one-line answer, not a
KeyError, and nothing written (the report scores claims against a truth they lack)."""

from __future__ import annotations

import re

from conftest import ROOT

import netsim


def test_figures_on_tracks_without_truth_says_what_to_run(cli, tmp_path):
    from netsim.stimuli.npz import save_tracks
    from netsim.stimuli.tracks import Tracks

    st = netsim.load(ROOT / "configs" / "experiment1.yaml").stimulus
    save_tracks(Tracks(st.positions, st.velocities), tmp_path / "mine.npz")
    configs = tmp_path / "configs"
    configs.mkdir()
    for name in ("experiment1", "experiment2"):
        text = (ROOT / "configs" / f"{name}.yaml").read_text()
        text = text.replace("network: ../networks/", f"network: {ROOT}/networks/")
        text = re.sub(r"stimulus:\n(  .*\n)+", f"stimulus: {{kind: npz, path: "
                      f"{tmp_path / 'mine.npz'}}}\n", text)
        text = re.sub(r"populations.members.axis: .*", "populations.members.axis: "
                      "{name: record, range: [0, 199], bins: 200}", text)
        (configs / f"{name}.yaml").write_text(text)
    rc, out, err = cli("figures", "--configs", configs, "--out", tmp_path / "out",
                       "--no-progress")
    assert rc == 2
    assert err.count("\n") == 1 and "no rigid-motion truth" in err and "netsim run" in err
    assert not (tmp_path / "out").exists()
