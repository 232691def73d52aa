"""Activation maps with colourbars, flow fields as arrows, parameter spaces with axes,
records (one row of 3-d flow tracks) as a 3-d scatter."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from netsim import atomic  # noqa: E402


def plot_field(values: np.ndarray, *, title: str = "", axes: tuple = (), ax=None,
               cmap: str = "viridis"):
    """Draw a 1-d or 2-d field; parameter axes get their names, ranges and units.

    Examples
    --------
    >>> import numpy as np
    >>> ax = plot_field(np.eye(3), title="identity")
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 4))
    values = np.asarray(values)
    if values.ndim == 1:
        if axes:
            a = axes[0]
            x = np.linspace(a["range"][0], a["range"][1], values.size)
            ax.plot(x, values)
            ax.set_xlabel(_label(a))
        else:
            ax.plot(values)
            ax.set_xlabel("unit")
        ax.set_title(title)
        return ax
    if values.ndim > 2:
        values = values.reshape(values.shape[0], -1)
    extent = None
    origin = "upper"
    if len(axes) >= 2:
        # A parameter space with its first axis horizontal (the paper's orientation, and
        # an FOE space lies as the image it comes from): values[i, j] at (a0[i], a1[j]).
        values = values.T
        extent = (axes[0]["range"][0], axes[0]["range"][1], axes[1]["range"][0],
                  axes[1]["range"][1])
        origin = "lower"
    im = ax.imshow(values, cmap=cmap, extent=extent, origin=origin, aspect="auto"
                   if extent else "equal", interpolation="nearest")
    plt.colorbar(im, ax=ax)
    if len(axes) >= 2:
        ax.set_xlabel(_label(axes[0]))
        ax.set_ylabel(_label(axes[1]))
    else:
        ax.set_xlabel("x (column)")
        ax.set_ylabel("y (row)")
    ax.set_title(title)
    return ax


def _label(axis) -> str:
    return axis["name"] + (f" ({axis['units']})" if axis.get("units") else "")


def plot_flow(u: np.ndarray, v: np.ndarray, *, title: str = "", ax=None, step: int | None = None,
              truth: tuple[np.ndarray, np.ndarray] | None = None):
    """Flow field as arrows over its magnitude (image coordinates: y down).

    Examples
    --------
    >>> u, v = np.ones((8, 8)), np.zeros((8, 8))
    >>> ax = plot_flow(u, v, title="uniform", step=2, truth=(u, v))
    >>> ax.get_xlabel(), ax.get_ylabel(), ax.get_title()
    ('x (column)', 'y (row)', 'uniform')
    >>> [(q.get_label(), len(q.U)) for q in ax.collections]  # every 2nd pixel: 4 x 4 arrows
    [('true', 16), ('estimate', 16)]
    >>> plt.close(ax.figure)
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5))
    H, W = u.shape
    step = step or max(1, max(H, W) // 24)
    mag = np.hypot(u, v)
    im = ax.imshow(mag, cmap="magma", interpolation="nearest")
    plt.colorbar(im, ax=ax, label="|flow| (px/frame)")
    yy, xx = np.mgrid[0:H:step, 0:W:step]
    if truth is not None:
        ax.quiver(xx, yy, truth[0][::step, ::step], truth[1][::step, ::step], color="cyan",
                  angles="xy", scale_units="xy", scale=1.0 / step * 0.9, width=0.003,
                  label="true")
    ax.quiver(xx, yy, u[::step, ::step], v[::step, ::step], color="white", angles="xy",
              scale_units="xy", scale=1.0 / step * 0.9, width=0.003, label="estimate")
    ax.set_xlabel("x (column)")
    ax.set_ylabel("y (row)")
    ax.set_title(title)
    return ax


def is_records(pop) -> bool:
    """Whether ``pop`` holds records: one row of units (one per track or point, not a
    picture), e.g. the rigid network's ``records`` with fields x, y, z, vx, vy, vz, t.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> [n for n, p in sim.model.populations.items() if is_records(p)]
    ['records', 'accel', 'accel_late']
    """
    return pop.kind == "retinotopic" and len(pop.shape) == 2 and pop.shape[0] == 1 \
        and pop.shape[1] > 1


def plot_records(pop, field: str | None = None, *, ax=None, title: str = ""):
    """Records as what they are: with fields x, y, z, a 3-d scatter of the points (the
    paper's 3-d flow plots: x across, z into the scene, y up) coloured by ``field`` with
    a colourbar and, with vx, vy, vz, their velocities as arrows (scaled to a tenth of the
    points' extent); without positions, or given a 2-d ``ax`` (the stepper's, whose clicks
    pick a record), ``field`` against the record index.  ``ax`` None: one is made.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> sim.step(1)
    >>> ax = plot_records(sim.model.populations["records"], "t", title="records")
    >>> ax.name, ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()
    ('3d', 'x (length units)', 'z (length units)', 'y (length units)')
    >>> [c.get_label() for c in ax.collections], len(ax.collections[0].get_offsets())
    (['records (colour: t)', 'velocities'], 200)
    >>> ax = plot_records(sim.model.populations["accel"], "a1x")
    >>> ax.name, ax.get_xlabel(), ax.get_ylabel(), len(ax.lines[0].get_xdata())
    ('rectilinear', 'record (index)', 'accel.a1x', 200)
    >>> plt.close("all")
    """
    field = field or pop.output
    values = pop.state[pop.index[field]].ravel()
    if {"x", "y", "z"} <= set(pop.fields) and (ax is None or ax.name == "3d"):
        x, y, z = (pop.state[pop.index[k]].ravel() for k in ("x", "y", "z"))
        if ax is None:
            ax = plt.figure(figsize=(6, 5)).add_subplot(projection="3d")
        sc = ax.scatter(x, z, y, c=values, cmap="viridis", s=12, depthshade=False,
                        label=f"{pop.name} (colour: {field})")
        ax.figure.colorbar(sc, ax=ax, label=f"{pop.name}.{field}", shrink=0.7, pad=0.12)
        if {"vx", "vy", "vz"} <= set(pop.fields):
            vx, vy, vz = (pop.state[pop.index[k]].ravel() for k in ("vx", "vy", "vz"))
            span = max(float(np.ptp(np.concatenate([x, y, z]))), 1e-12)
            speed = float(np.max(np.sqrt(vx * vx + vy * vy + vz * vz), initial=0.0))
            scale = 0.1 * span / speed if speed > 0 else 1.0
            ax.quiver(x, z, y, scale * vx, scale * vz, scale * vy, color="0.4",
                      linewidth=0.5, arrow_length_ratio=0.2, label="velocities")
        ax.set_xlabel("x (length units)")
        ax.set_ylabel("z (length units)")
        ax.set_zlabel("y (length units)")
        ax.legend(loc="upper left", fontsize=7)
    else:
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        ax.plot(np.arange(values.size), values, ".", markersize=4)
        ax.set_xlabel("record (index)")
        ax.set_ylabel(f"{pop.name}.{field}")
    ax.set_title(title)
    return ax


def plot_population(pop, field: str | None, path: str | Path, *, step: int | None = None,
                    truth=None) -> Path:
    """Write a PNG of a built population's field (or its (u, v) flow as arrows).

    Examples
    --------
    >>> import tempfile
    >>> import netsim
    >>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> out = Path(tempfile.mkdtemp())
    >>> path = plot_population(sim.model.populations["flow"], None, out / "flow.png", step=0)
    >>> path.name, plt.imread(path).shape  # 6 x 5 inches at 110 dpi
    ('flow.png', (550, 660, 4))
    >>> [p.name for p in out.iterdir()]  # written through a temp file, none left
    ['flow.png']
    """
    path = Path(path)
    label = f"{pop.name}" + (f" after step {step}" if step is not None else "")
    if is_records(pop):
        fig = plt.figure(figsize=(6.5, 5))
        three_d = {"x", "y", "z"} <= set(pop.fields)
        ax = fig.add_subplot(projection="3d" if three_d else None)
        plot_records(pop, field, ax=ax, title=f"{label}: {field or pop.output}")
        fig.tight_layout()
        try:
            atomic.save_figure(fig, path, dpi=110)
        finally:
            plt.close(fig)
        return path
    fig, ax = plt.subplots(figsize=(6, 5))
    if field is None and {"u", "v"} <= set(pop.fields):
        plot_flow(pop.state[pop.index["u"]], pop.state[pop.index["v"]], ax=ax,
                  title=f"{label}: flow (u, v)", truth=truth)
    else:
        field = field or pop.output
        plot_field(pop.state[pop.index[field]], title=f"{label}: {field}", axes=pop.axes,
                   ax=ax)
    fig.tight_layout()
    try:
        atomic.save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)
    return path
