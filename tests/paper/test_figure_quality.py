"""Every figure `netsim figures` writes has labelled axes with units, every parameter space
a colourbar and its winner marked (and the truth, which the stimulus knows); read from the
figure objects, not the pixels."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from matplotlib.collections import PathCollection, QuadMesh

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    from netsim.paper import run_rigid
    from netsim.paper.figures import keep_figures, write_figures
    from netsim.paper.foe import run_foe

    runs = {n: run_rigid(f"configs/{n}.yaml", ["stimulus.n_frames=3"])
            for n in ("experiment1", "experiment2")}
    runs["foe_points"] = run_foe("configs/foe_points.yaml")
    with keep_figures() as figs:
        paths = write_figures(runs, tmp_path_factory.mktemp("figs"), foe=runs["foe_points"])
    assert len(figs) == len(paths) == 8
    yield dict(zip(sorted(paths), figs)), runs
    import matplotlib.pyplot as plt

    for f in figs:
        plt.close(f)


def _panels(fig):
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>"
            and (ax.axison or ax.name == "3d")]  # Axes3D draws its own panes


def test_every_axis_has_a_label_with_units(figures):
    figs, _ = figures
    for number, fig in figs.items():
        for ax in _panels(fig):
            labels = [ax.get_xlabel(), ax.get_ylabel()]
            if hasattr(ax, "get_zlabel"):
                labels.append(ax.get_zlabel())
            for text in labels:
                assert text and "(" in text and ")" in text, (number, labels)


def _is_space(ax) -> bool:
    """A parameter space drawn as a mesh or an image."""
    return any(isinstance(c, QuadMesh) for c in ax.collections) or bool(ax.images)


def _is_mapped(ax) -> bool:
    """A panel whose colours stand for values: a space, or a colour-mapped scatter."""
    return _is_space(ax) or any(isinstance(c, PathCollection) and c.get_array() is not None
                                for c in ax.collections)


def test_every_parameter_space_has_a_colourbar_a_winner_and_the_truth(figures):
    figs, runs = figures
    spaces = 0
    for number, fig in figs.items():
        colourbars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
        for ax in _panels(fig):
            if not _is_space(ax):
                continue
            spaces += 1
            labels = [line.get_label() for line in ax.lines]
            assert any(lb.startswith("winner") for lb in labels), (number, ax.get_title())
            assert any(lb.startswith("truth") for lb in labels), (number, ax.get_title())
            assert ax.get_legend() is not None
        assert len(colourbars) == sum(_is_mapped(ax) for ax in _panels(fig)), number
    # Figures 7, 10: three panels; 8, 11: six; 4: (r, theta), FOE space, rescaled FOE space
    assert spaces == 2 * 3 + 2 * 6 + 3


def test_the_winner_marker_is_the_readout(figures):
    """Figure 7(b)'s winner is the network's folded axis estimate, and the truth marker is
    the generator's axis (folded as the relations fold it)."""
    figs, runs = figures
    run = runs["experiment1"]
    ax = _panels(figs[7])[2]
    lines = {line.get_label(): line for line in ax.lines}
    w = run.final.estimate.omega_folded
    assert np.allclose([lines["winner"].get_xdata()[0], lines["winner"].get_ydata()[0]],
                       [w[1], w[2]])
    W = np.asarray(run.stimulus.meta["truth"]["Omega"][run.final.index])
    W = W / np.linalg.norm(W) * np.sign(W[0])
    assert np.allclose([lines["truth"].get_xdata()[0], lines["truth"].get_ydata()[0]],
                       [W[1], W[2]])


def test_figure_12_has_a_legend_for_what_was_kept(figures):
    figs, _ = figures
    texts = [t.get_text() for ax in _panels(figs[12]) if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert "kept: satisfy (4.6)" in texts and "not kept" in texts


def test_parameter_maps_put_the_first_axis_horizontally():
    import matplotlib.pyplot as plt

    from netsim.viz.maps import plot_field

    axes = ({"name": "foe_x", "range": [0, 10], "bins": 3, "units": "px"},
            {"name": "foe_y", "range": [0, 4], "bins": 2, "units": "px"})
    values = np.arange(6.0).reshape(3, 2)  # values[i, j] at (foe_x[i], foe_y[j])
    ax = plot_field(values, axes=axes)
    assert ax.get_xlabel() == "foe_x (px)" and ax.get_ylabel() == "foe_y (px)"
    image = ax.images[0]
    assert image.get_array().shape == (2, 3)
    assert tuple(image.get_extent()) == (0, 10, 0, 4)
    plt.close(ax.figure)


def test_figure_4_marks_the_network_readouts_and_the_truth(figures):
    """Figure 4 reads the FOE network: (a) and (e) mark the readout foe_star, (d) the
    coarse readout, every panel the stimulus's FOE; (c)'s winners are the units of
    line_peaks still active, and they lie on the curve of the lines through the FOE."""
    figs, runs = figures
    run = runs["foe_points"]
    a, b, c, d, e = _panels(figs[4])
    truth = np.array([50.0, 75.0])  # configs/foe_points.yaml
    assert np.allclose(run.truth, truth)
    found = run.estimate
    assert np.hypot(*(found - truth)) < 0.1

    def marker(ax, label):
        line = next(ln for ln in ax.lines if ln.get_label() == label)
        return np.array([line.get_xdata()[0], line.get_ydata()[0]], float)

    for ax in (a, b, e):
        assert np.allclose(marker(ax, "winner"), found), ax.get_title()
        assert np.allclose(marker(ax, "truth"), truth), ax.get_title()
    assert np.allclose(marker(d, "winner"), run.coarse)
    assert np.allclose(marker(d, "truth"), truth)
    peaks = run.sim.model.populations["line_peaks"]
    active = peaks.state[peaks.index["output"]] > 0
    dots = next(ln for ln in c.lines if ln.get_label().startswith("winner"))
    theta, r = np.asarray(dots.get_xdata()), np.asarray(dots.get_ydata())
    assert len(theta) == int(active.sum()) == run.n_line_peaks() > 10
    # Every level-1 maximum is a line through the FOE: r = F . (cos, sin) within a bin.
    step = np.diff(peaks.axes[0]["range"])[0] / (peaks.axes[0]["bins"] - 1)
    assert np.max(np.abs(truth[0] * np.cos(theta) + truth[1] * np.sin(theta) - r)) < 2 * step
    # (b): the normal feet lie on the circle with diameter origin - FOE.
    feet = b.collections[0].get_offsets()
    radius = np.hypot(*truth) / 2
    assert np.max(np.abs(np.hypot(*(np.asarray(feet) - truth / 2).T) - radius)) < 2 * step
    # (e) is drawn at absolute FOE coordinates around the coarse winner.
    left, right, bottom, top = e.images[0].get_extent()
    assert left < found[0] < right and top < found[1] < bottom
