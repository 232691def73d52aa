"""Every figure `netsim figures` writes has labelled axes with units, every parameter space
a colourbar and its winner marked (and the truth, which the stimulus knows); read from the
figure objects, not the pixels."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from matplotlib.collections import QuadMesh

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    from netsim.paper import run_rigid
    from netsim.paper.figures import keep_figures, write_figures

    runs = {n: run_rigid(f"configs/{n}.yaml", ["stimulus.n_frames=3"])
            for n in ("experiment1", "experiment2")}
    with keep_figures() as figs:
        paths = write_figures(runs, tmp_path_factory.mktemp("figs"))
    assert len(figs) == len(paths) == 7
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


def test_every_parameter_space_has_a_colourbar_a_winner_and_the_truth(figures):
    figs, runs = figures
    spaces = 0
    for number, fig in figs.items():
        colourbars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
        for ax in _panels(fig):
            if not any(isinstance(c, QuadMesh) for c in ax.collections):
                continue
            spaces += 1
            labels = [line.get_label() for line in ax.lines]
            assert "winner" in labels and "truth" in labels, (number, ax.get_title())
            assert ax.get_legend() is not None
        assert len(colourbars) == sum(
            any(isinstance(c, QuadMesh) for c in ax.collections) for ax in _panels(fig))
    assert spaces == 2 * 3 + 2 * 6  # Figures 7, 10: three panels; 8, 11: six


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
