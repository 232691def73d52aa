"""Per-body segmentation of a several-bodies network: the records each body claimed.

The records (3-d flow vectors) are drawn projected on the image plane (x, y) and seen from
above (x, z), coloured by the body whose ``consistent_<b>`` units claimed them (grey: no
body); with labels, a second row colours them by the truth, so the two can be compared.
Each found body's screw axis is drawn dashed through its point along its direction, and a
found body takes the colour of the true body most of its members belong to.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from netsim import atomic  # noqa: E402
from netsim.analysis.bodies import is_bodies, read_bodies  # noqa: E402

__all__ = ["is_bodies", "plot_bodies"]

_COLOURS = ("tab:red", "tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:brown")


def plot_bodies(sim, out: str | Path, labels: np.ndarray | None = None) -> Path:
    """Write the segmentation figure of a several-bodies run to ``out`` (PNG); return it.

    ``labels`` (one per record; default the stimulus's) adds the truth row.

    Examples
    --------
    >>> import tempfile
    >>> import netsim
    >>> sim = netsim.load("configs/bodies_three.yaml",  # one body: settled in 12 steps
    ...                   ["stimulus.n_bodies=1", "input.every=12"])
    >>> sim.step(36)
    >>> path = plot_bodies(sim, Path(tempfile.mkdtemp()) / "bodies.png")
    >>> path.name, path.stat().st_size > 10_000
    ('bodies.png', True)
    """
    found = read_bodies(sim.model)
    if "records" not in sim.model.populations:   # an image network: its members are pixels
        return _plot_image_bodies(sim, found, Path(out))
    rec = sim.model.populations["records"]
    x, y, z = (rec.state[rec.index[f]].reshape(-1) for f in ("x", "y", "z"))
    claimed = np.full(x.size, -1)
    for j, body in enumerate(found["bodies"]):
        claimed[np.asarray(body["members"], int)] = j
    if labels is None:
        labels = getattr(getattr(sim, "stimulus", None), "labels", None)
    names = [f"body {b['body']}" for b in found["bodies"]]
    colour = list(range(len(names)))  # a found body takes the colour of its true body
    if labels is not None:
        labels = np.asarray(labels).reshape(-1)
        for j, body in enumerate(found["bodies"]):
            got = labels[np.asarray(body["members"], int)]
            got = got[got >= 0]
            if got.size:
                colour[j] = int(np.bincount(got).argmax())
    rows = [("found by the network", claimed, names, colour)]
    if labels is not None:
        n_true = int(labels.max()) + 1 if labels.size and labels.max() >= 0 else 0
        rows.append(("truth (labels)", labels, [f"label {j}" for j in range(n_true)],
                     list(range(n_true))))
    fig, axes = plt.subplots(len(rows), 2, figsize=(10, 4.2 * len(rows)), squeeze=False)
    for (title, which, names, colour), row in zip(rows, axes):
        for ax, (a, b, an, bn) in zip(row, ((x, y, "x", "y"), (x, z, "x", "z"))):
            other = which < 0
            ax.scatter(a[other], b[other], s=4, c="0.75", label="none")
            for j, name in enumerate(names):
                sel = which == j
                ax.scatter(a[sel], b[sel], s=6, c=_COLOURS[colour[j] % len(_COLOURS)],
                           label=f"{name} ({int(sel.sum())})")
            lims = ax.get_xlim(), ax.get_ylim()
            if which is claimed:
                _screw_axes(ax, found["bodies"], colour, an, bn)
            ax.set_xlim(*lims[0])
            ax.set_ylim(*lims[1])
            ax.set_xlabel(an)
            ax.set_ylabel(bn)
            ax.set_title(f"{title}: {bn} against {an}")
        row[0].legend(fontsize=7, loc="best")
    fig.suptitle(f"{found['n_bodies']} bodies found (at most {found['max_bodies']}), "
                 f"step {sim.n_steps}")
    fig.tight_layout()
    path = atomic.save_figure(fig, Path(out), dpi=90)
    plt.close(fig)
    return path


def _screw_axes(ax, bodies, colour, an: str, bn: str) -> None:
    """Each body's screw axis (dashed; about the viewer's origin of the paper's
    description it passes near the viewer, often outside the records' extent)."""
    i, j = "xyz".index(an), "xyz".index(bn)
    for k, body in enumerate(bodies):
        p, d = np.asarray(body["screw_point"]), np.asarray(body["omega"])
        seg = p[None, :] + np.array([-10.0, 10.0])[:, None] * d[None, :]
        ax.plot(seg[:, i], seg[:, j], "--", lw=1, c=_COLOURS[colour[k] % len(_COLOURS)])


def _plot_image_bodies(sim, found: dict, out: Path) -> Path:
    """An image network's bodies over frame 0: each found body's members filled in its
    colour, the scene's true outlines (when it has labels) drawn on top."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    seq = sim.stimulus
    frame = np.asarray(seq.frames[0], float)
    lo, hi = float(frame.min()), float(frame.max())
    fig, ax = plt.subplots(figsize=(5.5, 5.5 * frame.shape[0] / frame.shape[1]),
                           layout="constrained")
    ax.imshow((frame - lo) / (hi - lo) if hi > lo else frame * 0 + 0.5, cmap="gray",
              vmin=0, vmax=1, interpolation="nearest")
    overlay = np.zeros(frame.shape + (4,))
    handles = []
    for j, body in enumerate(found["bodies"]):
        rgba = matplotlib.colors.to_rgba(_COLOURS[j % len(_COLOURS)], 0.55)
        overlay.reshape(-1, 4)[np.asarray(body["members"], int)] = rgba
        handles.append(Patch(color=rgba, label=f"body {body['body']}: {body['n_members']} "
                                                f"members, {body['rotation_deg_per_frame']:.3g}"
                                                f" deg/frame"))
    ax.imshow(overlay, interpolation="nearest")
    labels = (seq.meta or {}).get("labels")
    if labels is not None:
        lab = np.asarray(labels[0])
        for k in (v for v in np.unique(lab) if v != 0):
            ax.contour(lab == k, levels=[0.5], colors=["white"], linewidths=0.8)
        handles.append(Line2D([], [], color="white", label="true outlines"))
    ax.legend(handles=handles, loc="lower right", fontsize=7, facecolor="0.3",
              labelcolor="white")
    ax.set_title(f"{found['n_bodies']} bodies found (at most {found['max_bodies']}), "
                 f"step {sim.n_steps}", fontsize=9)
    ax.set_xlabel("x (px, image column)")
    ax.set_ylabel("y (px, image row)")
    path = atomic.save_figure(fig, out, dpi=90)
    plt.close(fig)
    return path
