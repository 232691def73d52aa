"""The figure of what a mask cut: every cut link drawn red, every disabled source marked."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import LineCollection

from netsim.builder.builder import build
from netsim.simulate.checkpoint import load as load_npz
from netsim.simulate.simulator import Simulator
from netsim.spec.network import network_from_data
from netsim.viz.masks import plot_mask


def test_plot_mask_cut_links_from_the_cli(cli, kitchen_sink, tmp_path):
    d = tmp_path / "run"
    assert cli("run", kitchen_sink, "--out", d)[0] == 0
    png = tmp_path / "cut.png"
    rc, out, err = cli("plot", d, "--population", "flow", "--mask", "cut", "--out", png)
    assert rc == 0, err
    assert plt.imread(png).shape[2] == 4
    rc, _, err = cli("plot", d, "--population", "flow", "--mask", "cutt", "--out", png)
    assert rc == 2 and "no mask named 'cutt'" in err and "did you mean 'cut'?" in err


def test_cut_links_are_the_disabled_existing_links(cli, kitchen_sink, tmp_path):
    from netsim.cli.looking import open_target

    d = tmp_path / "run"
    assert cli("run", kitchen_sink, "--out", d)[0] == 0
    sim = open_target(str(d))
    fam = sim.model.links["avg"]
    ck = load_npz(d / "checkpoint.npz")
    cut = fam.exists & ~ck["enabled/avg"]
    assert cut.sum() > 0
    ax = plot_mask(sim.model.masks[0])
    lines = [c for c in ax.collections if isinstance(c, LineCollection)]
    red = [c for c in lines if c.get_label() == "cut"][0]
    grey = [c for c in lines if c.get_label() == "enabled"][0]
    assert len(red.get_segments()) == int(cut.sum())
    assert len(grey.get_segments()) == int((fam.exists & ck["enabled/avg"]).sum())
    # Each red segment joins a unit to the source its cut link reads.
    k, r, c = np.argwhere(cut)[0]
    dr, dc = fam.offsets[k]
    segs = {tuple(map(tuple, s)) for s in red.get_segments()}
    assert ((c, r), (c + dc, r + dr)) in segs
    assert f"{int(cut.sum())} of {int(fam.exists.sum())} links of avg cut" in ax.get_title()
    plt.close(ax.figure)


def test_disabled_sources_are_marked():
    model = build(network_from_data({"name": "m", "retina": [8, 9], "populations": {
        "x": {"kind": "retinotopic", "fields": ["output"]},
        "marks": {"kind": "retinotopic", "fields": ["output"]},
        "y": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "norm"},
              "sites": {"input": {"function": "sum"}}}},
        "links": {"xy": {"kind": "one_to_one", "from": "x", "to": "y.input"},
                  "quiet": {"kind": "mask", "from": "marks", "to": "xy", "invert": True}}}))
    marks = np.random.default_rng(1).random((8, 9)) < 0.3
    model.populations["marks"].state[0] = marks
    Simulator(model).step()
    ax = plot_mask(model.masks[0])
    pts = ax.collections[-1].get_offsets()
    assert sorted(map(tuple, np.asarray(pts).astype(int).tolist())) == sorted(
        (int(c), int(r)) for r, c in np.argwhere(marks))
    assert f"{int(marks.sum())} of 72 sources of xy disabled" in ax.get_title()
    plt.close(ax.figure)
