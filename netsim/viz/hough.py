"""Hough spaces as the paper draws them: Figure 4's two levels and the time-to-adjacency
histogram (Section 3).

All functions take arrays (a population's field and its axes as in the network file) and
an optional matplotlib ``Axes``; nothing is modified.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

from netsim import atomic
from netsim.viz.maps import _label, plot_flow  # noqa: E402


def _extent(axes) -> tuple[float, float, float, float]:
    """imshow extent with bin edges: columns = second axis, rows = first."""
    def edges(a):
        lo, hi, n = float(a["range"][0]), float(a["range"][1]), int(a["bins"])
        half = (hi - lo) / (n - 1) / 2 if n > 1 else 0.5
        return lo - half, hi + half
    x0, x1 = edges(axes[1])
    y0, y1 = edges(axes[0])
    return x0, x1, y0, y1


def plot_line_space(h: np.ndarray, axes, *, foe=None, origin=(0.0, 0.0), ax=None,
                    title: str = "C(r, theta)"):
    """The (r, theta) space as an image, with the curve r(theta) of lines through ``foe``.

    Radial flow from F gives maxima on r = (F - origin) . (cos theta, sin theta): a circle
    through the origin in polar (r, theta) (Figure 4b), a sinusoid in these axes.

    Examples
    --------
    >>> ax = plot_line_space(np.ones((5, 4)), [{"name": "r", "range": [-2, 2], "bins": 5},
    ...                      {"name": "theta", "range": [-1.5, 1.0], "bins": 4}], foe=(1, 1))
    >>> ax.get_xlabel().startswith("theta"), len(ax.images)
    (True, 1)
    >>> plt.close(ax.figure)
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4.5))
    # Square root and a max-filter to screen resolution (display only): a one-bin curve in
    # a 1000-row image would otherwise vanish.
    size = max(1, int(np.ceil(max(h.shape) / 250)))
    shown = ndimage.maximum_filter(np.sqrt(np.clip(h, 0, None)), size=size)
    im = ax.imshow(shown, origin="lower", aspect="auto", extent=_extent(axes),
                   cmap="magma", interpolation="nearest")
    plt.colorbar(im, ax=ax, label="sqrt of value")
    if foe is not None:
        t = np.linspace(float(axes[1]["range"][0]), float(axes[1]["range"][1]), 400)
        fx, fy = foe[0] - origin[0], foe[1] - origin[1]
        ax.plot(t, fx * np.cos(t) + fy * np.sin(t) + 12, color="cyan", lw=0.6, ls="--",
                label="lines through the FOE (drawn 12 px above)")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(_label(axes[1]))
    ax.set_ylabel(_label(axes[0]))
    ax.set_title(title)
    return ax


def plot_line_circle(h: np.ndarray, axes, *, foe=None, origin=(0.0, 0.0), ax=None,
                     title: str = "maxima as normal feet r (cos, sin)"):
    """Every non-zero unit of an (r, theta) space drawn at its normal foot
    ``origin + r (cos theta, sin theta)`` in image coordinates (y down): for radial flow
    they lie on the circle with diameter from the origin to the FOE (Figure 4b).

    Examples
    --------
    Two lines through the FOE (2, 0): r = 2 at theta = 0 and r = 1 at theta = pi / 3.

    >>> axes = [{"name": "r", "range": [0, 2], "bins": 3, "units": "px"},
    ...         {"name": "theta", "range": [0.0, np.pi / 3], "bins": 2, "units": "rad"}]
    >>> h = np.zeros((3, 2))
    >>> h[2, 0] = h[1, 1] = 1.0
    >>> ax = plot_line_circle(h, axes, foe=(2.0, 0.0))
    >>> np.round(ax.collections[0].get_offsets(), 3).tolist()  # on |p - (1, 0)| = 1
    [[0.5, 0.866], [2.0, 0.0]]
    >>> ax.get_xlabel(), ax.get_ylabel(), bool(ax.yaxis_inverted())
    ('x (px)', 'y (px)', True)
    >>> plt.close(ax.figure)
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5))
    r = np.linspace(float(axes[0]["range"][0]), float(axes[0]["range"][1]), int(axes[0]["bins"]))
    t = np.linspace(float(axes[1]["range"][0]), float(axes[1]["range"][1]), int(axes[1]["bins"]))
    i, j = np.nonzero(h > 0)
    w = h[i, j]
    x = origin[0] + r[i] * np.cos(t[j])
    y = origin[1] + r[i] * np.sin(t[j])
    ax.scatter(x, y, s=4 + 30 * w / (w.max() if w.size else 1), c=w, cmap="viridis")
    if foe is not None:
        c = ((origin[0] + foe[0]) / 2, (origin[1] + foe[1]) / 2)
        rad = np.hypot(foe[0] - origin[0], foe[1] - origin[1]) / 2
        a = np.linspace(0, 2 * np.pi, 400)
        ax.plot(c[0] + rad * np.cos(a), c[1] + rad * np.sin(a), "c--", lw=0.8,
                label="circle on O and FOE")
        ax.plot(*foe, "r+", ms=12, label="FOE")
        ax.plot(*origin, "wo", mec="k", label="origin")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_aspect("equal")
    ax.invert_yaxis()
    ax.set_xlabel("x (px)")
    ax.set_ylabel("y (px)")
    ax.set_title(title)
    return ax


def plot_foe_space(h: np.ndarray, axes, *, truth=None, estimate=None, ax=None,
                   title: str = "C(foe_x, foe_y)", zoom: float | None = None):
    """The FOE space (rows: the first axis) drawn as an image in image orientation
    (x right, y down), the truth and the readout marked; ``zoom`` px crops around the
    truth.

    Examples
    --------
    >>> axes = [{"name": "foe_x", "range": [-0.5, 31.5], "bins": 65, "units": "px"},
    ...         {"name": "foe_y", "range": [-0.5, 23.5], "bins": 49, "units": "px"}]
    >>> h = np.zeros((65, 49))
    >>> h[41, 21] = 1.0  # foe_x = 20, foe_y = 10
    >>> ax = plot_foe_space(h, axes, truth=(20.0, 10.0), estimate=(20.0, 10.0), zoom=5)
    >>> ax.get_xlabel(), ax.get_ylabel(), ax.images[0].get_array().shape  # rows: y
    ('foe_x (px)', 'foe_y (px)', (49, 65))
    >>> [float(v) for v in ax.get_xlim() + ax.get_ylim()]  # y down
    [15.0, 25.0, 15.0, 5.0]
    >>> plt.close(ax.figure)
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5))
    x0, x1, y0, y1 = _extent([axes[1], axes[0]])
    im = ax.imshow(np.asarray(h).T, origin="upper", extent=(x0, x1, y1, y0),
                   cmap="magma", interpolation="nearest")
    plt.colorbar(im, ax=ax, label="value")
    if truth is not None:
        ax.plot(*truth, "c+", ms=14, mew=1.5, label="true FOE")
    if estimate is not None:
        ax.plot(*estimate, "wx", ms=9, mew=1.5, label="readout")
    if truth is not None or estimate is not None:
        ax.legend(loc="upper right", fontsize=8)
    if zoom and truth is not None:
        ax.set_xlim(truth[0] - zoom, truth[0] + zoom)
        ax.set_ylim(truth[1] + zoom, truth[1] - zoom)
    ax.set_xlabel(_label(axes[0]))
    ax.set_ylabel(_label(axes[1]))
    ax.set_title(title)
    return ax


def plot_tta_histogram(h: np.ndarray, axis, *, truth=None, estimate=None, ax=None,
                       title: str = "H(t): time to adjacency"):
    """The time-to-adjacency value population as a histogram over its axis.

    Examples
    --------
    >>> axis = {"name": "t", "range": [0, 100], "bins": 11, "units": "frames"}
    >>> h = np.zeros(11)
    >>> h[5] = 3.0
    >>> ax = plot_tta_histogram(h, axis, truth=49.0, estimate=50.0)
    >>> ax.get_xlabel(), ax.get_ylabel(), len(ax.patches), float(ax.patches[5].get_height())
    ('t (frames)', 'votes', 11, 3.0)
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['truth 49', 'readout 50']
    >>> plt.close(ax.figure)
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    lo, hi, n = float(axis["range"][0]), float(axis["range"][1]), int(axis["bins"])
    centres = np.linspace(lo, hi, n)
    width = (hi - lo) / (n - 1) if n > 1 else 1.0
    ax.bar(centres, h, width=width, color="0.3")
    if truth is not None:
        ax.axvline(truth, color="c", ls="--", label=f"truth {truth:.4g}")
    if estimate is not None:
        ax.axvline(estimate, color="r", ls=":", label=f"readout {estimate:.4g}")
    if truth is not None or estimate is not None:
        ax.legend(fontsize=8)
    ax.set_xlabel(_label(axis))
    ax.set_ylabel("votes")
    ax.set_title(title)
    return ax


def figure4(sim, out_dir, *, prefix: str = "fig4") -> list[Path]:
    """Figure 4 from a stepped FOE simulation: flow field, (r, theta) space with its
    circle of maxima, the FOE space; PNGs ``<prefix>_*.png`` in ``out_dir``.

    Examples
    --------
    >>> import tempfile
    >>> import netsim
    >>> sim = netsim.load("configs/foe_plane.yaml", ["stimulus.size=32",
    ...                                              "stimulus.foe=[16.0, 12.0]"])
    >>> sim.step(4)
    >>> paths = figure4(sim, tempfile.mkdtemp())
    >>> [p.name for p in paths]
    ['fig4_flow.png', 'fig4_line_space.png', 'fig4_foe_space.png']
    >>> [plt.imread(p).shape for p in paths]  # one panel, then two, 5 inches high at 110 dpi
    [(550, 660, 4), (550, 1320, 4), (550, 1320, 4)]
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    pops = sim.model.populations
    truth = sim.stimulus.meta.get("truth", {}) if sim.stimulus is not None else {}
    foe = (truth["foe_x"], truth["foe_y"]) if "foe_x" in truth else None
    origin = tuple(sim.model.links["line_votes"].params["origin"])
    best = sim.model.readouts["foe_star"].read().best
    paths = []

    def save(fig, name):
        path = out_dir / f"{prefix}_{name}.png"
        fig.tight_layout()
        atomic.save_figure(fig, path, dpi=110)
        plt.close(fig)
        paths.append(path)

    fl = pops["flow"]
    fig, ax = plt.subplots(figsize=(6, 5))
    plot_flow(fl.state[fl.index["u"]], fl.state[fl.index["v"]], ax=ax,
              title="level 0: the flow field")
    if foe is not None:
        ax.plot(*foe, "c+", ms=14, mew=1.5)
    save(fig, "flow")
    lines = pops["lines"]
    fig, axs = plt.subplots(1, 2, figsize=(12, 5))
    plot_line_space(lines.state[lines.index["output"]], lines.axes, foe=foe, origin=origin,
                    ax=axs[0], title="level 1: C(r, theta)")
    peaks = pops["line_peaks"]
    plot_line_circle(peaks.state[peaks.index["output"]], peaks.axes, foe=foe,
                     origin=origin, ax=axs[1],
                     title="level 1 maxima: a circle through the origin")
    save(fig, "line_space")
    f = pops["foe"]
    fig, axs = plt.subplots(1, 2, figsize=(12, 5))
    plot_foe_space(f.state[f.index["output"]], f.axes, truth=foe, estimate=best, ax=axs[0],
                   title="level 2: C(foe_x, foe_y)")
    plot_foe_space(f.state[f.index["output"]], f.axes, truth=foe, estimate=best, ax=axs[1],
                   title="level 2, 10 px around the FOE", zoom=10)
    save(fig, "foe_space")
    return paths
