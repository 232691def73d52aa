"""Activation maps with colourbars, flow fields as arrows, parameter spaces with axes."""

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
    fig, ax = plt.subplots(figsize=(6, 5))
    label = f"{pop.name}" + (f" after step {step}" if step is not None else "")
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
