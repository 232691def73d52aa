"""Records (one row of 3-d flow tracks) are drawn as what they are, not as a 1 x N strip:
`netsim plot` as a 3-d scatter of the points with their velocities, coloured by the field;
rows without positions and the stepper's view as the field against the record index, where
a click picks that record; 1-d spaces in the stepper mark their winners."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import netsim  # noqa: E402
from netsim.viz.maps import plot_records  # noqa: E402
from netsim.viz.stepper import Stepper  # noqa: E402

SMALL = ["stimulus.n_frames=3"]


@pytest.fixture(scope="module")
def sim():
    s = netsim.load("configs/experiment1.yaml", SMALL)
    s.step(7)  # the second frame's records are in (6 steps per frame)
    return s


def test_records_are_a_3d_scatter_of_the_tracks(sim):
    pop = sim.model.populations["records"]
    ax = plot_records(pop, "vx")
    st = sim.stimulus
    k = int(pop.state[pop.index["t"]].ravel()[0])
    # The points are the generator's positions at that frame, drawn (x, z, y) as in the
    # paper's 3-d flow figures; the colours are the field's values.
    scatter, arrows = ax.collections[:2]
    xs, zs, ys = scatter._offsets3d
    order = np.argsort(np.asarray(xs))
    truth = st.positions[k]
    assert np.allclose(np.sort(np.asarray(xs)), np.sort(truth[:, 0]))
    assert np.allclose(np.asarray(zs)[order], truth[np.argsort(truth[:, 0]), 2])
    assert np.allclose(np.asarray(ys)[order], truth[np.argsort(truth[:, 0]), 1])
    assert np.allclose(scatter.get_array(), pop.state[pop.index["vx"]].ravel())
    assert arrows.get_label() == "velocities"
    assert ax.get_xlabel() == "x (length units)" and ax.get_zlabel() == "y (length units)"
    colourbar = [a for a in ax.figure.axes if a.get_label() == "<colorbar>"]
    assert len(colourbar) == 1 and colourbar[0].get_ylabel() == "records.vx"
    plt.close(ax.figure)


def test_netsim_plot_of_records_is_not_a_strip(cli, tmp_path):
    for population, field in (("records", "t"), ("accel", "a1x")):
        out = tmp_path / f"{population}.png"
        rc, _, err = cli("plot", "configs/experiment1.yaml", "--step", 7, "--population",
                         population, "--field", field, "--out", out)
        assert rc == 0, err
        img = plt.imread(out)
        h, w = img.shape[:2]
        assert h > 0.6 * w, (population, img.shape)  # a strip would be 1 : 200
        ink = (img[..., :3] < 0.9).any(axis=-1)
        assert ink[h // 4: 3 * h // 4, w // 4: 3 * w // 4].mean() > 0.01  # the middle drawn


def test_the_stepper_draws_records_per_record_and_a_click_picks_one(sim):
    st = Stepper(netsim.load("configs/experiment1.yaml", SMALL))
    try:
        st.step(7)
        st.select("records", "z")
        fig = st.draw()
        (line,) = st.ax.lines
        assert np.array_equal(line.get_xdata(), np.arange(200))
        assert np.allclose(line.get_ydata(), sim["records"].field("z").ravel())
        assert st.ax.get_xlabel() == "record (index)"
        index = st.unit_at(57.2, -3.0)
        assert index == (0, 57)
        assert str(st.click(index)) == str(sim.inspect("records", (0, 57)))
        assert fig is st.fig
    finally:
        plt.close("all")


def test_the_stepper_marks_the_winner_of_a_1d_space():
    sim = netsim.load("configs/tta_plane.yaml", ["stimulus.size=48"])
    st = Stepper(sim)
    try:
        st.step(7)
        st.select("tta")
        st.draw()
        winners = [ln for ln in st.ax.lines if ln.get_label() == "tta_coarse_star winner"]
        assert len(winners) == 1
        value = sim.model.readouts["tta_coarse_star"].read().values[0, 0]
        assert winners[0].get_xdata()[0] == pytest.approx(value)
        # The coarse maximum is the time to adjacency, 49 frames ((1000 - 20) / 20).
        assert abs(value - 49.0) <= 1.0
    finally:
        plt.close("all")
