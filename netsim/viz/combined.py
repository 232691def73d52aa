"""Figures of the combined flow-and-motion network (``networks/combined.yaml``).

- :func:`plot_recursive_filtering`: the counterpart of the paper's Figure 5 ("dark points
  have flow measurements which have the same rigid body parameters"): the records a mask
  marks drawn dark over the frame, and every smoothing link it deleted drawn as a red
  segment between the two unit centres.
- :func:`plot_segmentation`: the network's segmentation (members) over the frame with each
  body's true outline.
- :func:`plot_convergence`: parameter error, boundary and interior flow error and deleted
  links against step, with and without feedback, on one figure.

Both take plain arrays and the built stencil family, so any run can be drawn
(``netsim.paper.combined.run_curves`` records the curves).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from netsim import atomic  # noqa: E402


def deleted_segments(family) -> np.ndarray:
    """``(n, 2, 2)`` segments ``[[col, row], [col + d_col, row + d_row]]`` of the links of a
    2-d stencil family that exist and are disabled (a mask deleted them).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> fam = SimpleNamespace(offsets=[(0, 1)], exists=np.ones((1, 2, 2), bool),
    ...                       enabled=np.array([[[True, False], [True, True]]]))
    >>> deleted_segments(fam).tolist()
    [[[1.0, 0.0], [2.0, 0.0]]]
    """
    segs = []
    for k, off in enumerate(family.offsets):
        dr, dc = (int(x) for x in off)
        r, c = np.nonzero(family.exists[k] & ~family.enabled[k])
        segs.append(np.stack([np.stack([c, r], -1), np.stack([c + dc, r + dr], -1)], 1))
    out = np.concatenate(segs) if segs else np.zeros((0, 2, 2))
    return out.astype(float)


def plot_recursive_filtering(frame: np.ndarray, marks: np.ndarray, family, *, ax=None,
                             title: str | None = None, axes_in_px: bool = False):
    """Figure 5's counterpart: ``frame`` in grey, the marked records (``marks``, e.g. the
    ``gate`` population's ``marks``) darkened, the links of stencil ``family`` a mask
    deleted drawn red.  ``axes_in_px``: keep the axes, labelled in pixels (else they are
    hidden).  Returns the axes.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> marks = np.zeros((4, 4), bool)
    >>> marks[1:3, 1:3] = True
    >>> en = np.ones((1, 4, 4), bool)
    >>> en[0, 1:3, 0] = False   # the links from column 0 to column 1 of the marked rows
    >>> fam = SimpleNamespace(offsets=[(0, 1)], exists=np.ones((1, 4, 4), bool), enabled=en)
    >>> ax = plot_recursive_filtering(np.ones((4, 4)), marks, fam)
    >>> len(ax.collections[0].get_segments()), ax.get_title()
    (2, 'records consistent with the motion (dark), 2 smoothing links deleted')
    """
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5))
    f = np.asarray(frame, float)
    lo, hi = float(np.min(f)), float(np.max(f))
    grey = (f - lo) / (hi - lo) if hi > lo else np.full_like(f, 0.5)
    shown = np.where(np.asarray(marks, bool), 0.15 * grey, 0.45 + 0.55 * grey)
    ax.imshow(shown, cmap="gray", vmin=0.0, vmax=1.0, interpolation="nearest")
    segs = deleted_segments(family)
    ax.add_collection(LineCollection(segs, colors="red", linewidths=0.6,
                                     label="deleted smoothing links"))
    ax.set_title(title or f"records consistent with the motion (dark), {len(segs)} "
                 f"smoothing links deleted")
    if axes_in_px:
        ax.set_xlabel("x (px, image column)")
        ax.set_ylabel("y (px, image row)")
        ax.legend(loc="lower right", fontsize=7)
    else:
        ax.set_axis_off()
    return ax


def plot_segmentation(frame: np.ndarray, members: np.ndarray, labels: np.ndarray, *,
                      ax=None, title: str = "segmentation"):
    """Per-body segmentation overlay: ``frame`` in grey, the network's ``members`` (a
    boolean image) filled in colour, and the true outline of each body of ``labels``
    (label 0 the background) as a contour of its own colour.  Returns the axes.

    Examples
    --------
    >>> lab = np.zeros((8, 8), int)
    >>> lab[2:6, 2:6] = 1
    >>> ax = plot_segmentation(np.ones((8, 8)), lab == 1, lab)
    >>> ax.get_xlabel(), [t.get_text() for t in ax.get_legend().get_texts()]
    ('x (px, image column)', ['members (the network)', 'body 1 (truth)'])
    >>> plt.close(ax.figure)
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if ax is None:
        _, ax = plt.subplots(figsize=(5, 5))
    f = np.asarray(frame, float)
    lo, hi = float(np.min(f)), float(np.max(f))
    grey = (f - lo) / (hi - lo) if hi > lo else np.full_like(f, 0.5)
    ax.imshow(grey, cmap="gray", vmin=0.0, vmax=1.0, interpolation="nearest")
    overlay = np.zeros(f.shape + (4,))
    overlay[np.asarray(members, bool)] = (1.0, 0.55, 0.0, 0.55)
    ax.imshow(overlay, interpolation="nearest")
    handles = [Patch(color=(1.0, 0.55, 0.0, 0.55), label="members (the network)")]
    colours = plt.get_cmap("tab10")
    for k, body in enumerate(b for b in np.unique(labels) if b != 0):
        colour = colours((k + 2) % 10)
        ax.contour(np.asarray(labels) == body, levels=[0.5], colors=[colour],
                   linewidths=1.0)
        handles.append(Line2D([], [], color=colour, label=f"body {body} (truth)"))
    ax.legend(handles=handles, loc="lower right", fontsize=7)
    ax.set_xlabel("x (px, image column)")
    ax.set_ylabel("y (px, image row)")
    ax.set_title(title, fontsize=9)
    return ax


CURVES = (("band", "boundary band EPE (px)"), ("interior", "interior EPE (px)"),
          ("axis_deg", "axis error (deg)"), ("deleted", "deleted smoothing links (count)"))


def plot_convergence(curves: Mapping[str, Mapping[str, np.ndarray]], *, fig=None,
                     targets: bool = False):
    """Four panels against step (:data:`CURVES`): boundary and interior endpoint error,
    the axis error of the estimate, deleted links; one line per entry of ``curves``
    (e.g. ``{"feedback": ..., "no feedback": ...}``, each with ``step`` and the keys of
    :data:`CURVES`, as ``netsim.paper.combined.run_curves`` returns).  ``targets``: also
    draw issue 10's targets, dashed: the band error 30 % below the ``"no feedback"``
    curve, the interior 2 % above it, the axis error at 2 deg.  Returns the figure.

    Examples
    --------
    >>> c = {"step": np.array([1, 2]), "band": np.array([1.0, 0.5]),
    ...      "interior": np.array([0.3, 0.2]), "axis_deg": np.array([10.0, 2.0]),
    ...      "deleted": np.array([0, 40])}
    >>> fig = plot_convergence({"feedback": c, "no feedback": dict(c, deleted=c["deleted"] * 0)})
    >>> [ax.get_ylabel() for ax in fig.axes][:2]
    ['boundary band EPE (px)', 'interior EPE (px)']
    """
    if fig is None:
        fig = plt.figure(figsize=(9, 6))
    axes = fig.subplots(2, 2).ravel()
    for ax, (key, label) in zip(axes, CURVES):
        for name, c in curves.items():
            ax.plot(c["step"], c[key], label=name)
        off = curves.get("no feedback")
        if targets and off is not None and key in ("band", "interior"):
            factor = 0.7 if key == "band" else 1.02
            ax.plot(off["step"], factor * np.asarray(off[key], float), "k--", lw=0.8,
                    label=f"target: {'-30' if key == 'band' else '+2'} % of no feedback")
            ax.legend(fontsize=7)
        if targets and key == "axis_deg":
            ax.axhline(2.0, color="k", ls="--", lw=0.8, label="target: 2 deg")
            ax.legend(fontsize=7)
        ax.set_xlabel("step (synchronous network steps)")
        ax.set_ylabel(label)
    axes[0].legend()
    fig.tight_layout()
    return fig


def save_combined_figures(out: str | Path, frame: np.ndarray, marks: np.ndarray, family,
                          curves: Mapping[str, Mapping[str, np.ndarray]]) -> list[Path]:
    """Write ``recursive_filtering.png`` (:func:`plot_recursive_filtering`) and
    ``convergence.png`` (:func:`plot_convergence`) into folder ``out`` (atomically).

    Examples
    --------
    >>> import tempfile
    >>> from types import SimpleNamespace
    >>> fam = SimpleNamespace(offsets=[(0, 1)], exists=np.ones((1, 2, 2), bool),
    ...                       enabled=np.ones((1, 2, 2), bool))
    >>> c = {"step": np.array([1]), "band": np.ones(1), "interior": np.ones(1),
    ...      "axis_deg": np.ones(1), "deleted": np.zeros(1)}
    >>> paths = save_combined_figures(tempfile.mkdtemp(), np.ones((2, 2)),
    ...                               np.zeros((2, 2)), fam, {"feedback": c})
    >>> [p.name for p in paths]
    ['recursive_filtering.png', 'convergence.png']
    """
    out = Path(out)
    fig, ax = plt.subplots(figsize=(5, 5))
    plot_recursive_filtering(frame, marks, family, ax=ax)
    paths = [atomic.save_figure(fig, out / "recursive_filtering.png", dpi=120)]
    plt.close(fig)
    fig = plot_convergence(curves)
    paths.append(atomic.save_figure(fig, out / "convergence.png", dpi=120))
    plt.close(fig)
    return paths
