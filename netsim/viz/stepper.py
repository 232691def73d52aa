"""``netsim show``: an interactive stepper over a running simulator.

:class:`Stepper` is a plain controller object (step, step N, run / pause, reset, a
population and field selector, click a unit to inspect it) that draws into a matplotlib
Figure.  It is driven the same way from a notebook, from tests under the Agg backend, and
from the window ``netsim show`` opens, whose buttons, radio buttons and mouse clicks call
the same methods.

Drawn views: retinotopic populations as images with a colourbar; (u, v) flow as arrows
(:func:`netsim.viz.maps.plot_flow`); parameter populations as images in their axis units,
the first axis horizontal, with the winners of their readouts (:func:`netsim.cli.looking`'s
readouts, as ``readout_report`` gives them) and, when the stimulus's ``meta["truth"]`` names
the axes, the truth marked; a mask (:func:`netsim.viz.masks.plot_mask`) shows the links or
sources it cut over its population's image.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from netsim import atomic
from netsim.errors import NetsimError, closest
from netsim.viz.maps import is_records, plot_field, plot_flow, plot_records
from netsim.viz.masks import plot_mask

#: Lines of a unit's inspection shown in the text panel (the rest is elided).
PANEL_LINES = 40
#: Characters per line of the text panel (longer lines end in an ellipsis).
PANEL_WIDTH = 92
#: Milliseconds between steps while running in a window.
RUN_INTERVAL_MS = 50


class Stepper:
    """Step, run, pause, reset and look inside a simulator, in a window or headless.

    Parameters
    ----------
    sim : Simulator
        From :func:`netsim.load` or :func:`netsim.cli.looking.open_target`.
    population, field : str, optional
        The first view (default: the input population of the config, else the first).
    factory : callable, optional
        Makes a fresh simulator for :meth:`reset` (default: from ``sim.experiment``).
    step_n : int
        Steps taken by the "step N" button.

    Examples
    --------
    >>> import netsim
    >>> st = Stepper(netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[12, 14]"]))
    >>> st.step(); st.step(2); st.n_steps
    3
    >>> st.run(4); st.n_steps, st.running
    (7, False)
    >>> st.select("flow", "u"); st.click((2, 3)).index
    (2, 3)
    >>> st.reset(); st.n_steps
    0
    >>> fig = st.draw(); fig.axes[0].get_xlabel()
    'x (column)'
    >>> plt.close(fig)
    """

    def __init__(self, sim, population: str | None = None, field: str | None = None, *,
                 factory: Callable[[], object] | None = None, step_n: int = 10) -> None:
        self.sim = sim
        self._factory = factory
        self.step_n = int(step_n)
        self.running = False
        self._remaining = 0
        self._timer = None
        self.live = False  # True once show() has put the figure in a window
        self.fig = None
        self.report = None  # the last click's UnitReport
        self.mask: str | None = None
        self.on_step: Callable[[Stepper], None] | None = None
        self._view_axes: list = []
        self._widgets: dict = {}
        if population is None:
            inputs = getattr(sim, "inputs", None)
            population = inputs.population if inputs is not None else next(iter(sim.populations))
        self.select(population, field)

    # ------------------------------------------------------------------ controller
    @property
    def n_steps(self) -> int:
        """The step counter: steps the simulator has taken since step 0."""
        return int(self.sim.n_steps)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` synchronous steps (and redraw if a figure is open)."""
        self.sim.step(int(n))
        self._changed()

    def run(self, n: int | None = None) -> None:
        """Step until :meth:`pause` or ``n`` steps.  In a window a matplotlib timer takes
        the steps, so the window stays responsive, and ``n=None`` runs until paused (the
        "run" button); headless the steps are taken here, one at a time, with
        :attr:`on_step` (which may call :meth:`pause`) after each, and ``n=None`` means the
        config's ``run.steps`` less those done (at least 1), so a notebook never hangs."""
        if n is None and self.live:
            n = math.inf
        elif n is None:
            exp = getattr(self.sim, "experiment", None)
            total = int(exp.config["run"]["steps"]) if exp is not None else self.step_n
            n = max(1, total - self.n_steps)
        self._remaining = n
        self.running = self._remaining > 0
        if not self.running:
            return
        if self.live and self.fig is not None:
            if self._timer is None:
                self._timer = self.fig.canvas.new_timer(interval=RUN_INTERVAL_MS)
                self._timer.add_callback(self._tick)
            self._timer.start()
            return
        while self.running:
            self._tick()

    def pause(self) -> None:
        """Stop a :meth:`run` between steps (the state is never half-updated)."""
        self.running = False
        self._remaining = 0
        if self._timer is not None:
            self._timer.stop()

    def _tick(self) -> None:
        if not self.running:
            return
        self.sim.step()
        self._remaining -= 1
        if self._remaining <= 0:
            self.pause()
        if self.on_step is not None:
            self.on_step(self)
        self._changed()

    def reset(self) -> None:
        """A fresh simulator at step 0 from the same config (the selection is kept)."""
        self.pause()
        if self._factory is not None:
            self.sim = self._factory()
        else:
            exp = getattr(self.sim, "experiment", None)
            if exp is None:
                raise NetsimError("reset needs a simulator made from a config (netsim.load) "
                                  "or a factory= function")
            from netsim.experiment import simulator_for

            self.sim = simulator_for(exp)
        self.report = None
        self._changed()

    def select(self, population: str, field: str | None = None) -> None:
        """View ``population`` (its ``field``; default: (u, v) flow as arrows when it has
        both, else its output)."""
        view = self.sim[population]  # unknown names: one-line error with a suggestion
        if field is not None:
            view.field(field)
        self.population, self.field = population, field
        self.report = None
        self._changed(rebuild=True)

    def select_mask(self, name: str | None) -> None:
        """Overlay what mask ``name`` cut (None: no overlay)."""
        masks = [m.name for m in self.sim.model.masks]
        if name is not None and name not in masks:
            raise NetsimError(f"no mask named '{name}'; expected one of "
                              f"{', '.join(masks) or '(none)'}" + closest(name, masks),
                              key="--mask")
        self.mask = name
        self._changed()

    def click(self, index) -> object:
        """The inspection (:class:`~netsim.simulate.simulator.UnitReport`) of unit ``index``
        of the selected population; it also goes to the text panel."""
        self.report = self.sim.inspect(self.population, index)
        if self.fig is not None:
            self._draw_text()
            self.fig.canvas.draw_idle()
        return self.report

    def unit_at(self, x: float, y: float) -> tuple[int, ...]:
        """The unit of the selected population under data point (x, y) of the view:
        (row, column) of a retinotopic image, (0, record) of a row of records (drawn
        against the record index); the nearest bin centres of a parameter space (first
        axis horizontal); the nearest bin of a 1-d population."""
        pop = self._pop
        if not pop.axes:
            if len(pop.shape) == 1:
                return (int(np.clip(round(x), 0, pop.shape[0] - 1)),)
            return (int(np.clip(round(y), 0, pop.shape[0] - 1)),
                    int(np.clip(round(x), 0, pop.shape[1] - 1)))
        centres = pop.axis_centres()
        coords = (x,) if len(centres) == 1 else (x, y)
        return tuple(int(np.argmin(np.abs(c - v))) for c, v in zip(centres, coords))

    @property
    def _pop(self):
        return self.sim.model.populations[self.population]

    def _changed(self, rebuild: bool = False) -> None:
        if self.fig is not None:
            self.draw(rebuild=rebuild)
            self.fig.canvas.draw_idle()

    # ------------------------------------------------------------------ drawing
    def draw(self, rebuild: bool = False):
        """Render the current view, the step counter, the widgets and the inspection text
        into :attr:`fig` (made on the first call) and return it."""
        if self.fig is None:
            self.fig = plt.figure(figsize=(12, 7.5))
            manager = getattr(self.fig.canvas, "manager", None)
            if manager is not None:
                manager.set_window_title(f"netsim show {self.sim.model.spec.name}")
            rebuild = True
        fig = self.fig
        if plt.fignum_exists(fig.number):  # plt.colorbar draws into the current figure
            plt.figure(fig.number)
        for ax in self._view_axes:
            ax.remove()
        ax = fig.add_axes((0.06, 0.2, 0.5, 0.68))
        before = set(fig.axes)
        self._draw_view(ax)
        self._view_axes = [ax] + [a for a in fig.axes if a not in before]
        self.ax = ax
        mask = f"  mask {self.mask}" if self.mask else ""
        what = self.population + (f".{self.field}" if self.field else "")
        if getattr(self, "_suptitle", None) is None:
            self._suptitle = fig.suptitle("")
        self._suptitle.set_text(f"netsim show: {self.sim.model.spec.name}   step "
                                f"{self.n_steps}   {what}{mask}")
        if rebuild or not self._widgets:
            self._build_widgets()
        self._draw_text()
        return fig

    def _draw_view(self, ax) -> None:
        pop = self._pop
        if self.mask is not None:
            mask = next(m for m in self.sim.model.masks if m.name == self.mask)
            plot_mask(mask, field=self.field, ax=ax)
            return
        title = f"{pop.name} after step {self.n_steps}"
        if self.field is None and {"u", "v"} <= set(pop.fields):
            truth = self._true_flow(pop)
            plot_flow(pop.state[pop.index["u"]], pop.state[pop.index["v"]], ax=ax,
                      title=f"{title}: flow (u, v)", truth=truth)
            if truth is not None:
                ax.legend(loc="upper right", fontsize=7)
            return
        field = self.field or pop.output
        values = pop.state[pop.index[field]]
        if is_records(pop):  # one row of records: the field per record, not a strip
            plot_records(pop, field, ax=ax, title=f"{title}: {field}")
            return
        if pop.axes and values.ndim == 2:
            draw_parameter(pop, field, ax=ax, title=f"{title}: {field}",
                           readouts=self.sim.model.readouts,
                           truth=_truth(getattr(self.sim, "stimulus", None)))
            return
        plot_field(values, title=f"{title}: {field}", axes=pop.axes, ax=ax)
        if pop.axes and values.ndim == 1:
            ax.set_ylabel(field)
            mark_line(pop, ax, self.sim.model.readouts,
                      _truth(getattr(self.sim, "stimulus", None)))
        if values.ndim == 2:
            ax.images[0].colorbar.set_label(f"{pop.name}.{field}")

    def _true_flow(self, pop):
        """The stimulus's true flow at the current frame, when it is the flow's size."""
        seq = getattr(self.sim, "stimulus", None)
        flow = getattr(seq, "flow", None)
        if flow is None or tuple(flow.shape[1:3]) != tuple(pop.shape):
            return None
        f = flow[min(self.sim.frame, flow.shape[0] - 1)]
        return f[..., 0], f[..., 1]

    def _draw_text(self) -> None:
        fig = self.fig
        if getattr(self, "_text", None) is None:
            self._text = fig.text(0.6, 0.7, "", family="monospace", fontsize=7, va="top",
                                  ha="left")
        self._text.set_y(getattr(self, "_panel_top", 0.7))
        if self.report is None:
            body = "click a unit of the image to inspect it"
        else:
            lines = [ln if len(ln) <= PANEL_WIDTH else ln[:PANEL_WIDTH - 1] + "\u2026"
                     for ln in str(self.report).splitlines()]
            if len(lines) > PANEL_LINES:
                lines = lines[:PANEL_LINES - 1] + [f"  ... {len(lines) - PANEL_LINES + 1} "
                                                   "more lines (netsim inspect)"]
            body = "\n".join(lines)
        self._text.set_text(body)

    def _build_widgets(self) -> None:
        from matplotlib.widgets import Button, RadioButtons

        fig = self.fig
        for w in self._widgets.values():
            w.disconnect_events()
            w.ax.remove()
        self._widgets = {}
        actions = [("step", lambda _: self.step()),
                   (f"step {self.step_n}", lambda _: self.step(self.step_n)),
                   ("run", lambda _: self.run()), ("pause", lambda _: self.pause()),
                   ("reset", lambda _: self.reset())]
        if self.sim.model.masks:
            actions.append(("mask", lambda _: self._next_mask()))
        for k, (label, fn) in enumerate(actions):
            b = Button(fig.add_axes((0.06 + 0.085 * k, 0.03, 0.075, 0.05)), label)
            b.on_clicked(fn)
            self._widgets[label] = b
        pops = list(self.sim.populations)
        h = min(0.36, 0.03 * len(pops) + 0.02)
        rp = RadioButtons(fig.add_axes((0.63, 0.92 - h, 0.16, h)), pops,
                          active=pops.index(self.population))
        rp.ax.set_title("population", fontsize=8)
        rp.on_clicked(lambda name: self.select(name))
        self._widgets["population"] = rp
        fields = list(self._pop.fields)
        # The default view is (u, v) as arrows where there is flow, else the output field:
        # that field's own button is the default's, so no field is listed twice.
        arrows = {"u", "v"} <= set(fields)
        choices = (["(u, v) arrows"] if arrows else []) + fields
        shown = self.field if self.field is not None else (
            "(u, v) arrows" if arrows else self._pop.output)
        active = choices.index(shown) if shown in choices else 0
        hf = min(0.3, 0.03 * len(choices) + 0.02)
        rf = RadioButtons(fig.add_axes((0.81, 0.92 - hf, 0.16, hf)), choices, active=active)
        rf.ax.set_title("field", fontsize=8)
        rf.on_clicked(lambda f: self.select(self.population, None if f.startswith("(")
                                            else f))
        self._widgets["field"] = rf
        self._panel_top = 0.92 - max(h, hf) - 0.04  # the text panel starts below them
        if not getattr(self, "_connected", False):
            fig.canvas.mpl_connect("button_press_event", self._on_press)
            self._connected = True

    def _next_mask(self) -> None:
        names = [None] + [m.name for m in self.sim.model.masks]
        self.select_mask(names[(names.index(self.mask) + 1) % len(names)])

    def _on_press(self, event) -> None:
        if event.inaxes is not getattr(self, "ax", None) or event.xdata is None:
            return
        self.click(self.unit_at(event.xdata, event.ydata))

    def show(self) -> None:
        """Open the window (an interactive backend must be active) and block until closed."""
        self.live = True
        self.draw()
        self.fig.canvas.mpl_connect("close_event", lambda _: self.pause())
        plt.show()
        self.live = False

    def save_frames(self, folder: str | Path, steps: int) -> list[Path]:
        """Step ``steps`` times, writing what the window shows after each step to
        ``folder/step_KKKK.png`` (atomically); return the paths."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        paths = []
        for _ in range(int(steps)):
            self.sim.step()
            fig = self.draw()
            path = folder / f"step_{self.n_steps:04d}.png"
            atomic.save_figure(fig, path, dpi=80)
            paths.append(path)
        return paths


def _truth(stimulus) -> dict:
    return dict((getattr(stimulus, "meta", None) or {}).get("truth") or {})


def _extent(pop) -> tuple[float, float, float, float]:
    """Image extent of a 2-d parameter space: bin centres at pixel centres, axis 0 along x."""
    out = []
    for c in pop.axis_centres():
        d = (c[1] - c[0]) / 2 if c.size > 1 else 0.5
        out += [float(c[0] - d), float(c[-1] + d)]
    return tuple(out)


def _label(axis) -> str:
    return axis["name"] + (f" ({axis['units']})" if axis.get("units") else "")


def draw_parameter(pop, field: str, *, ax, title: str = "", readouts=None,
                   truth: dict | None = None):
    """A 2-d parameter population in its axis units, first axis horizontal, with a
    colourbar, the winners of the readouts of it (their bins, and the refined value of a
    readout on its axes) and the truth (``truth[axis name]``) when both axes are named.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/foe_points.yaml", ["stimulus.size=48"])
    >>> sim.step(5)
    >>> fig, ax = plt.subplots()
    >>> ax = draw_parameter(sim.model.populations["foe"], "output", ax=ax,
    ...                     readouts=sim.model.readouts, truth={"foe_x": 20.0, "foe_y": 30.0})
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('foe_x (px)', 'foe_y (px)')
    >>> [h.get_label() for h in ax.get_legend().legend_handles]
    ['foe_coarse_star winner', 'foe_star winner', 'truth']
    >>> plt.close(fig)
    """
    values = pop.state[pop.index[field]]
    a0, a1 = pop.axes
    im = ax.imshow(values.T, origin="lower", extent=_extent(pop), aspect="auto",
                   cmap="viridis", interpolation="nearest")
    ax.figure.colorbar(im, ax=ax, label=f"{pop.name}.{field}")
    ax.set_xlabel(_label(a0))
    ax.set_ylabel(_label(a1))
    ax.set_title(title)
    centres = pop.axis_centres()
    marks = ("o", "s", "D", "^")
    for k, (name, ro) in enumerate((readouts or {}).items()):
        base = ro.base
        here = pop in (ro.source, ro.values_pop)
        if not here and pop not in (base.source, base.values_pop):
            continue
        r = ro.read()
        if not r.found:
            continue
        if ro.offset_by is None or not here:  # values on this population's axes
            xs, ys = r.values[:, 0], r.values[:, 1]
        else:  # values are offsets added to another readout's: mark the bins here
            xs, ys = centres[0][r.bins[:, 0]], centres[1][r.bins[:, 1]]
        ax.plot(xs, ys, marks[k % len(marks)], mfc="none", mec="red", ms=9, mew=1.5,
                ls="none", label=f"{name} winner")
    truth = truth or {}
    if a0["name"] in truth and a1["name"] in truth:
        ax.plot([truth[a0["name"]]], [truth[a1["name"]]], "+", color="white", ms=12, mew=2,
                ls="none", label="truth")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7)
    return ax


def mark_line(pop, ax, readouts=None, truth: dict | None = None):
    """On a 1-d population's plot, the winners of the readouts of it (dashed red lines at
    their values) and the truth (``truth[axis name]``, a dotted line), with a legend.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/tta_plane.yaml", ["stimulus.size=48"])
    >>> sim.step(7)
    >>> fig, ax = plt.subplots()
    >>> pop = sim.model.populations["tta"]
    >>> ax.plot(pop.axis_centres()[0], pop.state[pop.index["output"]]) and None
    >>> ax = mark_line(pop, ax, sim.model.readouts, truth={"t": 49.0})
    >>> [h.get_label() for h in ax.get_legend().legend_handles]
    ['tta_coarse_star winner', 'truth']
    >>> plt.close(fig)
    """
    (axis,) = pop.axes
    colours = ("tab:red", "tab:orange", "tab:purple", "tab:brown")
    k = 0
    for name, ro in (readouts or {}).items():
        if pop not in (ro.source, ro.values_pop) or ro.offset_by is not None:
            continue  # an offset readout's values are not on this population's axis
        r = ro.read()
        if not r.found:
            continue
        for i, value in enumerate(np.asarray(r.values)[:, 0]):
            ax.axvline(float(value), color=colours[k % len(colours)], ls="--", lw=1.2,
                       label=f"{name} winner" if i == 0 else None)
        k += 1
    truth = truth or {}
    if axis["name"] in truth:
        ax.axvline(float(truth[axis["name"]]), color="tab:cyan", ls=":", lw=1.5,
                   label="truth")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=7)
    return ax


def interactive_backend() -> str:
    """Switch pyplot to an interactive backend (``MPLBACKEND`` if it names one, else
    TkAgg, then QtAgg) and return its name; a one-line error when none can open a window.

    Examples
    --------
    >>> import os
    >>> try:  # headless (no DISPLAY): the one-line error; with a display: a window's backend
    ...     ok = interactive_backend().lower() in ("tkagg", "qtagg", os.environ.get(
    ...         "MPLBACKEND", "tkagg").lower())
    ... except NetsimError as exc:
    ...     ok = "use --save-frames" in exc.one_line()
    >>> ok, matplotlib.get_backend().lower() != ""
    (True, True)
    >>> plt.switch_backend("Agg")
    """
    import os

    wanted = os.environ.get("MPLBACKEND", "")
    candidates = [b for b in (wanted, "TkAgg", "QtAgg") if b and b.lower() not in
                  ("agg", "pdf", "svg", "ps", "cairo", "template", "module://matplotlib_inline"
                   ".backend_inline")]
    errors = []
    for b in dict.fromkeys(candidates):
        try:
            plt.switch_backend(b)
        except Exception as exc:  # ImportError: no toolkit, or headless (no DISPLAY)
            errors.append(f"{b}: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}")
            continue
        return matplotlib.get_backend()
    plt.switch_backend("Agg")
    raise NetsimError("no interactive matplotlib backend could open a window ("
                      + "; ".join(errors) + "); use --save-frames DIR --steps N to write "
                      "the frames instead")
