"""The `netsim show` stepper: the controller (step, run, pause, reset, select, click) against
a fresh simulator stepped the same way, its figure's labels and markers, the widgets and the
mouse wired to it, and `--save-frames`."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from conftest import ROOT  # noqa: E402
from matplotlib.backend_bases import MouseEvent  # noqa: E402

import netsim  # noqa: E402
from netsim.viz.stepper import Stepper  # noqa: E402

SMALL = ["stimulus.size=48", "stimulus.n_points=300"]


def _fresh(steps: int):
    sim = netsim.load("configs/foe_points.yaml", SMALL)
    sim.step(steps)
    return sim


def _same_report(a, b) -> None:
    assert (a.population, a.index, a.step) == (b.population, b.index, b.step)
    assert a.fields == b.fields and a.sites == b.sites and a.position == b.position
    assert a.links == b.links and a.source_bits == b.source_bits
    assert str(a) == str(b)


@pytest.fixture
def stepper():
    st = Stepper(netsim.load("configs/foe_points.yaml", SMALL))
    yield st
    if st.fig is not None:
        plt.close(st.fig)


def test_step_run_pause_reset_select_click_equal_a_fresh_simulator(stepper):
    st = stepper
    assert (st.n_steps, st.population, st.field) == (0, "flow", None)
    st.step()
    st.step(2)
    assert st.n_steps == 3
    st.run(10)
    assert st.n_steps == 13 and not st.running
    # pause() from inside a run stops it between steps
    st.on_step = lambda s: s.pause() if s.n_steps == 15 else None
    st.run(10)
    assert st.n_steps == 15 and not st.running
    st.on_step = None
    old = st.sim
    st.reset()
    assert st.n_steps == 0 and st.sim is not old
    fresh0 = _fresh(0)
    for name, pop in fresh0.model.populations.items():
        assert np.array_equal(st.sim.model.populations[name].state, pop.state), name
    st.step(4)
    st.select("foe")
    assert (st.population, st.field) == ("foe", None)
    # the unit under foe_x=50 px, foe_y=75 px: the nearest bin centres on each axis
    index = st.unit_at(50.0, 75.0)
    cx, cy = st.sim.model.populations["foe"].axis_centres()
    assert index == (int(np.abs(cx - 50.0).argmin()), int(np.abs(cy - 75.0).argmin()))
    report = st.click(index)
    assert type(report).__name__ == "UnitReport" and report.links
    _same_report(report, _fresh(4).inspect("foe", index))
    st.select("flow", "v")
    _same_report(st.click((20, 31)), _fresh(4).inspect("flow", (20, 31)))
    with pytest.raises(netsim.NetsimError, match="did you mean 'foe'"):
        st.select("fo")
    with pytest.raises(netsim.NetsimError, match="no field 'w'"):
        st.select("flow", "w")


def test_the_figure_labels_units_marks_winners_and_truth(stepper):
    st = stepper
    st.step(5)
    st.select("foe")
    fig = st.draw()
    ax = st.ax
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("foe_x (px)", "foe_y (px)")
    assert ax.images[0].colorbar.ax.get_ylabel() == "foe.output"
    # first axis horizontal: the image is the field transposed, extent from the bin centres
    img = np.asarray(ax.images[0].get_array())
    values = st.sim["foe"].output
    assert np.array_equal(img, values.T)
    cx, cy = st.sim.model.populations["foe"].axis_centres()
    half = (cx[1] - cx[0]) / 2
    assert np.allclose(ax.images[0].get_extent(), [cx[0] - half, cx[-1] + half,
                                                   cy[0] - half, cy[-1] + half])
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    coarse = st.sim.model.readouts["foe_coarse_star"].read()
    x, y = lines["foe_coarse_star winner"].get_data()
    assert np.allclose(np.c_[x, y], coarse.values)
    fine = st.sim.model.readouts["foe_star"].read()  # the refined FOE, on foe's axes
    x, y = lines["foe_star winner"].get_data()
    assert np.allclose(np.c_[x, y], fine.values)
    assert [float(v[0]) for v in lines["truth"].get_data()] == [
        st.sim.stimulus.meta["truth"]["foe_x"], st.sim.stimulus.meta["truth"]["foe_y"]]
    assert "step 5" in fig._suptitle.get_text()
    st.select("flow")
    assert (st.ax.get_xlabel(), st.ax.get_ylabel()) == ("x (column)", "y (row)")
    assert st.ax.images[0].colorbar.ax.get_ylabel() == "|flow| (px/frame)"
    assert {q.get_label() for q in st.ax.collections} == {"true", "estimate"}
    st.select("lines")
    assert (st.ax.get_xlabel(), st.ax.get_ylabel()) == ("r (px)", "theta (rad)")
    # one image axes and one colourbar at any time: redraws do not pile axes up
    n_axes = len(fig.axes)
    st.step()
    st.step()
    assert len(fig.axes) == n_axes


def _press(fig, xy, button=1):
    for name in ("button_press_event", "button_release_event"):
        MouseEvent(name, fig.canvas, *xy, button=button)._process()


def _centre(ax):
    box = ax.get_window_extent()
    return (box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2


def test_buttons_radio_buttons_and_mouse_drive_the_controller(stepper):
    st = stepper
    fig = st.draw()
    fig.canvas.draw()
    _press(fig, _centre(st._widgets["step"].ax))
    assert st.n_steps == 1
    _press(fig, _centre(st._widgets["step 10"].ax))
    assert st.n_steps == 11
    _press(fig, _centre(st._widgets["reset"].ax))
    assert st.n_steps == 0
    st.step(4)
    radio = st._widgets["population"]
    fig.canvas.draw()
    label = [t.get_text() for t in radio.labels].index("foe")
    box = radio.labels[label].get_window_extent()
    _press(fig, ((box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2))
    assert st.population == "foe"
    # a mouse click on the image inspects the unit under the cursor
    fig.canvas.draw()
    _press(fig, st.ax.transData.transform((50.0, 75.0)))
    index = st.unit_at(50.0, 75.0)
    assert st.report is not None and st.report.index == index
    _same_report(st.report, _fresh(4).inspect("foe", index))
    assert st._text.get_text().splitlines()[0] == f"foe[{index[0]}, {index[1]}] after step 4"


def test_run_in_a_window_steps_on_the_timer_until_paused(stepper):
    st = stepper
    st.draw()
    st.live = True  # as show() sets it: steps come from the canvas timer, not run()
    st.run(3)
    assert st.running and st.n_steps == 0
    callbacks = [cb[0] for cb in st._timer.callbacks]
    assert callbacks == [st._tick]
    st._tick()
    st._tick()
    st.pause()
    st._tick()  # a tick the timer had queued before the pause: no step
    assert st.n_steps == 2 and not st.running
    st.run()  # the "run" button: until paused
    for _ in range(6):
        st._tick()
    assert st.running and st.n_steps == 8
    st.pause()
    assert not st.running
    st.live = False
    st.run()  # headless: the config's run.steps (5) less those done, at least one
    assert st.n_steps == 9
    st.reset()
    st.run()
    assert st.n_steps == 5


def test_mask_overlay_draws_the_cut_links(kitchen_sink):
    from matplotlib.collections import LineCollection

    st = Stepper(netsim.load(kitchen_sink))
    st.step(2)
    st.select("flow")
    st.select_mask("cut")
    fig = st.draw()
    assert st.ax.get_title().startswith("mask cut:")
    cut = [c for c in st.ax.collections if isinstance(c, LineCollection)
           and c.get_label() == "cut"]
    fam = st.sim.model.masks[0].family
    assert len(cut) == 1 and len(cut[0].get_segments()) == int((fam.exists & ~fam.enabled).sum())
    with pytest.raises(netsim.NetsimError, match="no mask named 'cutt'"):
        st.select_mask("cutt")
    plt.close(fig)


def test_save_frames_writes_one_png_per_step(cli, tmp_path):
    out = tmp_path / "frames"
    rc, text, err = cli("show", "foe_points", *[a for s in SMALL for a in ("--set", s)],
                        "--population", "foe", "--save-frames", out, "--steps", 3)
    assert rc == 0, err
    names = sorted(p.name for p in out.iterdir())
    assert names == ["step_0001.png", "step_0002.png", "step_0003.png"]
    images = [plt.imread(out / n) for n in names]
    assert all(im.shape == (600, 960, 4) for im in images)  # 12 x 7.5 in at 80 dpi
    assert not np.array_equal(images[0], images[2])  # the counter and the votes move
    assert "wrote 3 frames" in text


def test_show_errors_are_one_line(cli, tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.delenv("MPLBACKEND", raising=False)
    rc, _, err = cli("show", "foe_points")
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "no interactive matplotlib backend" in err and "--save-frames" in err
    assert matplotlib.get_backend().lower() == "agg"
    rc, _, err = cli("show", "foe_points", "--save-frames", tmp_path / "f")
    assert rc == 2 and "--save-frames needs --steps N" in err
    assert not (tmp_path / "f").exists()
    rc, _, err = cli("show", "foe_points", "--steps", "3")
    assert rc == 2 and "--steps goes with --save-frames" in err
    rc, _, err = cli("show", "foe_pionts", "--save-frames", tmp_path / "f", "--steps", "1")
    assert rc == 2 and "foe_points" in err and not (tmp_path / "f").exists()


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="needs Xvfb")
def test_a_real_tk_window_runs_on_its_timer(tmp_path):
    """Under Xvfb and TkAgg: show() opens a window, run() steps on the Tk timer and a
    closing timer ends the main loop."""
    script = tmp_path / "live.py"
    script.write_text(
        "import matplotlib.pyplot as plt, netsim\n"
        "from netsim.viz.stepper import Stepper, interactive_backend\n"
        "print(interactive_backend())\n"
        f"st = Stepper(netsim.load('configs/foe_points.yaml', {SMALL!r}))\n"
        "def done(s):\n"
        "    if s.n_steps == 4:\n"
        "        s.pause()\n"
        "        s.closer = s.fig.canvas.new_timer(interval=300)\n"
        "        s.closer.single_shot = True\n"
        "        s.closer.add_callback(plt.close, s.fig)\n"
        "        s.closer.start()\n"
        "st.on_step = done\n"
        "st.draw(); st.live = True\n"
        "start = st.fig.canvas.new_timer(interval=200, callbacks=[(st.run, (10,), {})])\n"
        "start.single_shot = True\n"
        "start.start()\n"
        "st.show()\n"
        "print(st.n_steps)\n")
    xvfb = subprocess.Popen(["Xvfb", ":97", "-screen", "0", "1600x1000x24"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(1.5)  # the display accepts connections
    try:
        env = {**os.environ, "DISPLAY": ":97", "MPLBACKEND": "TkAgg",
               "PYTHONPATH": str(ROOT)}
        out = subprocess.run([sys.executable, str(script)], cwd=ROOT, env=env,
                             capture_output=True, text=True, timeout=120)
    finally:
        xvfb.kill()
        xvfb.wait()
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["TkAgg", "4"]


def test_save_frames_from_a_run_folder_starts_at_the_given_step(cli, tmp_path):
    run = tmp_path / "run"
    sets = [a for s in SMALL for a in ("--set", s)]
    assert cli("run", "foe_points", *sets, "--out", run, "--no-progress")[0] == 0
    out = tmp_path / "frames"
    rc, _, err = cli("show", run, "--step", 2, "--save-frames", out, "--steps", 2)
    assert rc == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["step_0003.png", "step_0004.png"]


def test_field_selector_lists_each_field_once_with_the_default_active(stepper):
    # A parameter population (no flow): its fields, the output field's button active by
    # default; a flow population: (u, v) arrows first and active, then every field.
    st = stepper
    st.select("foe")
    st.draw()
    rf = st._widgets["field"]
    pop = st.sim.model.populations["foe"]
    assert [t.get_text() for t in rf.labels] == list(pop.fields)
    assert rf.value_selected == pop.output
    st.select("flow")
    st.draw()
    rf = st._widgets["field"]
    labels = [t.get_text() for t in rf.labels]
    assert labels == ["(u, v) arrows", *st.sim.model.populations["flow"].fields]
    assert rf.value_selected == "(u, v) arrows"
    st.select("foe", "potential")
    st.draw()
    assert st._widgets["field"].value_selected == "potential"
