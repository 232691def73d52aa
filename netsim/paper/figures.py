"""Figures 6-12 of Ballard & Kimball from runs of :mod:`netsim.paper.experiments`.

- Figures 6 and 9: the 3-d flow vectors (the input), a few frames in one 3-d plot.
- Figures 7 and 10: H(omega_y, omega_z) on [-1, 1] with the paper's axis names OY, OZ and
  TIME labels: (a) after the first three frames, (b) after nine frames in the space
  rescaled around the maximum (drawn at its own OY, OZ coordinates); Figure 10 is
  "deliberately overexposed" (a clipped colour scale) to show the noise's singletons.
- Figures 8 and 11: the three (|Omega|, v_Tk) spaces, (a) the third frame, (b) nine frames.
- Figure 12: the 3-d flow with the vectors recursive filtering kept highlighted.
- Figure 4 (Section 3, :func:`figure_foe`): the focus of expansion by two Hough levels, from
  a run of ``configs/foe_points.yaml`` (:mod:`netsim.paper.foe`).
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

from netsim import atomic
from netsim.paper.experiments import RigidRun  # noqa: E402
from netsim.relations.rigid import tangent_basis  # noqa: E402
from netsim.rigid.motion import change_origin, screw_axis  # noqa: E402
from netsim.rigid.rotation import fold_hemisphere, plane_to_omega  # noqa: E402

__all__ = ["FigureDrawer", "figure_flow", "figure_foe", "figure_jobs", "figure_omega",
           "figure_translation", "keep_figures", "write_figures"]


_KEPT: list | None = None  # figures kept open by keep_figures(), for tests and notebooks


class keep_figures:
    """Collect the figures that the functions of this module draw, instead of closing
    them (they are still written): ``with keep_figures() as figs: write_figures(...)``.

    Examples
    --------
    >>> with keep_figures() as figs:
    ...     pass
    >>> figs
    []
    """

    def __enter__(self) -> list:
        global _KEPT
        self._previous, _KEPT = _KEPT, []
        return _KEPT

    def __exit__(self, *exc) -> None:
        global _KEPT
        _KEPT = self._previous


def _finish(fig, path: Path, dpi: int) -> Path:
    # zlib level 3, not PIL's 6: half the encoding time and no larger for these figures.
    atomic.save_figure(fig, path, dpi=dpi, pil_kwargs={"compress_level": 3})
    if _KEPT is not None:
        _KEPT.append(fig)
    else:
        plt.close(fig)
    return path


def _mark(ax, x, y, kind: str) -> None:
    """The winner (a red plus) or the truth (a cyan ring) of a parameter space."""
    if kind == "winner":
        ax.plot([x], [y], "+", color="tab:red", markersize=12, markeredgewidth=1.6,
                label="winner")
    else:
        ax.plot([x], [y], "o", markerfacecolor="none", markeredgecolor="tab:cyan",
                markersize=11, markeredgewidth=1.4, label="truth")


def _centres(axis) -> np.ndarray:
    return np.linspace(axis["range"][0], axis["range"][1], int(axis["bins"]))


def _edges(c: np.ndarray) -> np.ndarray:
    step = c[1] - c[0]
    return np.concatenate([c - step / 2, [c[-1] + step / 2]])


def figure_flow(run: RigidRun, path: Path, *, title: str, frames=(0, 4, 8),
                highlight: bool = False) -> Path:
    """3-d flow vectors of the given frames (Figures 6, 9; 12 with ``highlight``).

    Frames past the stimulus's last are left out; one 3-d panel per frame shown.

    Examples
    --------
    >>> import tempfile
    >>> from netsim.paper import run_rigid
    >>> run = run_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> path = figure_flow(run, Path(tempfile.mkdtemp()) / "flow.png", title="Experiment 1",
    ...                    frames=(0, 2, 8), highlight=True)
    >>> plt.imread(path).shape  # frame 8 left out: two 4.2-inch panels at 110 dpi
    (462, 924, 4)
    """
    st = run.stimulus
    frames = [k for k in frames if k < st.n_frames]
    fig = plt.figure(figsize=(4.2 * len(frames), 4.2))
    scale = 4.0
    for i, k in enumerate(frames):
        ax = fig.add_subplot(1, len(frames), i + 1, projection="3d")
        x, v = st.positions[k], st.velocities[k]
        if highlight and run.frames[k].members is not None:
            member = run.frames[k].members > 0.5
        else:
            member = np.zeros(len(x), bool)
        dim = ~member
        colour = "0.55" if highlight else "tab:blue"
        ax.quiver(x[dim, 0], x[dim, 2], x[dim, 1], scale * v[dim, 0], scale * v[dim, 2],
                  scale * v[dim, 1], color=colour, linewidth=0.5, alpha=0.5 if highlight
                  else 0.9, arrow_length_ratio=0.2,
                  label="not kept" if highlight else "3-d flow vectors")
        if member.any():
            ax.quiver(x[member, 0], x[member, 2], x[member, 1], scale * v[member, 0],
                      scale * v[member, 2], scale * v[member, 1], color="tab:orange",
                      linewidth=1.0, arrow_length_ratio=0.2, label="kept: satisfy (4.6)")
        ax.set_xlabel("x (length units)")
        ax.set_ylabel("z (length units)")
        ax.set_zlabel("y (length units)")
        if highlight:
            ax.legend(loc="upper left", fontsize=7)
        sub = f"TIME = {k + 1}"
        if highlight:
            sub += f": {int(member.sum())} of {len(x)} kept"
        ax.set_title(sub, fontsize=9)
    fig.suptitle(title + f" (velocities x{scale:g})")
    # Fixed margins, not tight_layout (which draws the figure once more: about a third
    # of netsim figures' drawing time); the labels fit these panel sizes.
    fig.subplots_adjust(left=0.0, right=0.97, bottom=0.03, top=0.86, wspace=0.08)
    return _finish(fig, path, 110)


OY_LABEL = "OY: omega_y (unit axis component)"
OZ_LABEL = "OZ: omega_z (unit axis component)"


def _omega_panel(ax, h: np.ndarray, axes, title: str, vmax=None, winner=None, truth=None):
    y, z = _centres(axes[0]), _centres(axes[1])
    # H[i, j] is (omega_y[i], omega_z[j]); the first axis (OY) is drawn horizontally.
    im = ax.pcolormesh(_edges(y), _edges(z), h.T, cmap="gray", vmin=0, vmax=vmax,
                       shading="flat")
    ax.figure.colorbar(im, ax=ax, label="C (fraction of the votes)", shrink=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel(OY_LABEL)
    ax.set_ylabel(OZ_LABEL)
    if truth is not None:
        _mark(ax, truth[1], truth[2], "truth")
    if winner is not None:
        _mark(ax, winner[0], winner[1], "winner")
    if winner is not None or truth is not None:
        ax.legend(loc="lower right", fontsize=7)
    ax.set_title(title, fontsize=9)
    return im


def _fine_panel(ax, h: np.ndarray, axes, centre_plane: np.ndarray, title: str,
                winner=None, truth=None):
    """The rescaled space drawn at its own (omega_y, omega_z) (a curvilinear grid): only
    the bins around the maximum are drawn, since the rest of the tangent space holds no
    votes.  The tangent axes are not OY and OZ, so the patch is a slanted quadrilateral;
    the corners of the panel outside it are hatched and named in the legend."""
    w0 = fold_hemisphere(plane_to_omega(centre_plane)[0])[0]  # as the relations centre it
    e1, e2 = tangent_basis(w0)
    # Show the 41 x 41 bins around the maximum (the whole space is mostly empty).
    i, j = np.unravel_index(int(np.argmax(h)), h.shape)
    r = 20
    si = slice(max(0, i - r), min(h.shape[0], i + r + 1))
    sj = slice(max(0, j - r), min(h.shape[1], j + r + 1))
    h = h[si, sj]
    d1 = _edges(_centres(axes[0]))[si.start:si.stop + 1]
    d2 = _edges(_centres(axes[1]))[sj.start:sj.stop + 1]
    g1, g2 = np.meshgrid(d1, d2, indexing="ij")
    w = w0 + g1[..., None] * e1 + g2[..., None] * e2
    w /= np.linalg.norm(w, axis=-1, keepdims=True)
    # Fold consistently with the centre (not per point) so the patch stays one piece.
    w *= np.sign(w @ fold_hemisphere(w0)[0])[..., None]
    from matplotlib.colors import PowerNorm

    im = ax.pcolormesh(w[..., 1], w[..., 2], h, cmap="gray", shading="flat",
                       norm=PowerNorm(0.5, vmin=0, vmax=float(h.max()) or 1.0))
    ax.figure.colorbar(im, ax=ax, label="C (fraction of the votes, square-root scale)",
                       shrink=0.8)
    ax.set_xlabel(OY_LABEL)
    ax.set_ylabel(OZ_LABEL)
    from matplotlib.patches import Rectangle

    outside = f"outside the {h.shape[0]} x {h.shape[1]} rescaled bins shown"
    ax.add_patch(Rectangle((0, 0), 1, 1, transform=ax.transAxes, facecolor="white",
                           edgecolor="0.7", hatch="///", linewidth=0, zorder=-1,
                           label=outside))
    if truth is not None:
        _mark(ax, truth[1], truth[2], "truth")
    if winner is not None:
        _mark(ax, winner[1], winner[2], "winner")
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title(title, fontsize=9)


def figure_omega(run: RigidRun, path: Path, *, title: str, overexpose: bool = False) -> Path:
    """H(omega_y, omega_z): TIME = 3 (a), TIME = 9 coarse, TIME = 9 rescaled (b).

    Examples
    --------
    >>> import tempfile
    >>> from netsim.paper import run_rigid
    >>> run = run_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> path = figure_omega(run, Path(tempfile.mkdtemp()) / "omega.png", title="Figure 7")
    >>> path.name, plt.imread(path).shape  # three panels, 14.5 x 4.6 inches at 110 dpi
    ('omega.png', (506, 1595, 4))
    """
    frames = run.frames
    first = next((f for f in frames if f.estimate.omega_folded is not None), frames[-1])
    last = frames[-1]
    fig, axs = plt.subplots(1, 3, figsize=(14.5, 4.6))
    ax_c = run.axes["omega"]
    vmax = None
    if overexpose:
        vmax = max(float(np.percentile(last.spaces["omega"][last.spaces["omega"] > 0], 60)),
                   1e-12) if np.any(last.spaces["omega"] > 0) else None
    truth = _true_axis(run, last.index)
    centre = None
    ro = run.sim.model.readouts["omega_star"].read()
    if ro.found:
        centre = ro.best
    for ax, f, label in ((axs[0], first, "(a) "), (axs[1], last, "")):
        w = f.estimate.omega_folded
        _omega_panel(ax, f.spaces["omega"], ax_c,
                     f"{label}TIME = {f.index + 1}: frames 1-{f.index + 1}", vmax,
                     winner=None if w is None else (w[1], w[2]), truth=truth)
    if centre is not None and "omega_fine" in last.spaces:
        fa = run.axes["omega_fine"][0]
        width = np.degrees((fa["range"][1] - fa["range"][0]) / (fa["bins"] - 1))
        _fine_panel(axs[2], last.spaces["omega_fine"], run.axes["omega_fine"], centre,
                    f"(b) TIME = {last.index + 1}, rescaled ({width:.3f} deg bins)",
                    winner=last.estimate.omega_folded, truth=truth)
    else:
        axs[2].set_axis_off()
    fig.suptitle(title)
    fig.subplots_adjust(left=0.06, right=0.965, bottom=0.11, top=0.87, wspace=0.4)
    return _finish(fig, path, 110)


def _true_axis(run: RigidRun, k: int) -> np.ndarray | None:
    """The true axis folded as the relations fold it, when the stimulus knows it."""
    truth = (run.stimulus.meta or {}).get("truth") or {}
    if "Omega" not in truth:
        return None
    W = np.asarray(truth["Omega"][k], float)
    return fold_hemisphere(W / np.linalg.norm(W))[0]


def _true_translation(run: RigidRun, k: int, advanced: bool,
                      origin: np.ndarray | None = None, screw: bool = False
                      ) -> np.ndarray | None:
    """(signed |Omega|, v_Tx, v_Ty, v_Tz) true at frame ``k``: about the point the
    per-frame spaces voted about (``origin``: the records' centroid; None: the viewer's
    origin) (a), or for the nine-frame sums (b) at the origin advanced by (4.2), where
    v_T = v_b, or on the screw axis (``screw``), where v_T is the slide along it."""
    truth = (run.stimulus.meta or {}).get("truth") or {}
    if not all(key in truth for key in ("Omega", "x_b", "v_b")):
        return None
    W = np.asarray(truth["Omega"][k], float)
    x_b, v_b = np.asarray(truth["x_b"][k], float), np.asarray(truth["v_b"][k], float)
    sign = fold_hemisphere(W / np.linalg.norm(W))[1]  # |Omega| signed along the folded axis
    at = np.zeros(3) if origin is None else np.asarray(origin, float)
    v = v_b if advanced else change_origin(x_b, v_b, W, at)
    if advanced and screw:
        v = screw_axis(x_b, v_b, W).translation * W / np.linalg.norm(W)
    return np.r_[sign * np.linalg.norm(W), v]


def _magnitude_scale(axis: dict, est) -> float:
    """The factor from a (|Omega|, v_Tk) space's first axis to signed |Omega|: 1 for an
    absolute axis, M* (signed along the folded axis) for one relative to the spin space."""
    if not str(axis.get("units", "")).startswith("|Omega| / M*") or est.magnitude is None:
        return 1.0
    sign = 1.0 if float(np.dot(est.omega, est.omega_folded)) >= 0 else -1.0
    return sign * float(est.magnitude)


def figure_translation(run: RigidRun, path: Path, *, title: str, frame: int = 2) -> Path:
    """The three (|Omega|, v_Tk) spaces at the third frame (a) and over nine frames (b).

    Examples
    --------
    >>> import tempfile
    >>> from netsim.paper import run_rigid
    >>> run = run_rigid("configs/experiment1.yaml", ["stimulus.n_frames=3"])
    >>> path = figure_translation(run, Path(tempfile.mkdtemp()) / "T.png", title="Figure 8")
    >>> path.name, plt.imread(path).shape  # 2 x 3 panels, 13 x 8 inches at 100 dpi
    ('T.png', (800, 1300, 4))
    """
    frames = run.frames
    frame = min(frame, len(frames) - 1)
    fig, axs = plt.subplots(2, 3, figsize=(13, 8))
    centroid = frames[frame].estimate.origin is not None
    sums = "on the screw axis" if frames[-1].frames_origin == "screw" else "advanced by (4.2)"
    for row, (label, f, suffix) in enumerate(
            ((f"(a) TIME = {frame + 1}, origin at the "
              f"{'records' + chr(39) + ' centroid' if centroid else 'viewer'}",
              frames[frame], ""),
             (f"(b) TIME = 1-{len(frames)}, origin {sums}", frames[-1],
              "_frames"))):
        for col, k in enumerate("xyz"):
            name = f"T{k}{suffix}"
            ax = axs[row, col]
            axes = run.axes[name]
            m, v = _centres(axes[0]) * _magnitude_scale(axes[0], f.estimate), \
                _centres(axes[1])
            h = f.spaces[name]
            im = ax.pcolormesh(_edges(m), _edges(v), h.T, cmap="gray", vmin=0,
                               vmax=float(h.max()) or None, shading="flat")
            fig.colorbar(im, ax=ax, label="C (fraction of the votes)")
            ax.set_xlabel("|Omega| (rad/frame, signed along the folded axis)")
            ax.set_ylabel(f"v_T{k} (length units/frame)")
            true = _true_translation(run, f.index, advanced=bool(suffix),
                                     origin=f.estimate.origin,
                                     screw=f.frames_origin == "screw")
            if true is not None:
                _mark(ax, true[0], true[1 + "xyz".index(k)], "truth")
            if h.max() > 0:
                i, j = np.unravel_index(int(np.argmax(h)), h.shape)
                _mark(ax, m[i], v[j], "winner")
            ax.legend(loc="upper right", fontsize=7)
            ax.set_title(f"{label}: (|Omega|, v_T{k})", fontsize=9)
    fig.suptitle(title)
    fig.subplots_adjust(left=0.06, right=0.955, bottom=0.07, top=0.92, wspace=0.42,
                        hspace=0.3)
    return _finish(fig, path, 100)


def _image_extent(axes) -> tuple[float, float, float, float]:
    """imshow extent (left, right, bottom, top) of a space whose first axis is drawn
    horizontally, its second vertically downwards (image orientation)."""
    e0, e1 = _edges(_centres(axes[0])), _edges(_centres(axes[1]))
    return float(e0[0]), float(e0[-1]), float(e1[-1]), float(e1[0])


def figure_foe(run, path: Path, *, title: str = "Figure 4: the focus of expansion by two "
               "Hough levels", n_lines: int = 40) -> Path:
    """Figure 4 from an FOE run (:func:`netsim.paper.foe.run_foe`, ``networks/foe.yaml``).

    (a) The flow field with the lines of ``n_lines`` of its vectors (each vector's line,
    which is what level 1 votes for; for pure translation they all pass through the FOE),
    the true FOE and the network's (readout ``foe_star``).  (b) The level-1 maxima (the
    winner-take-all units of ``line_peaks``) drawn at their normal feet
    ``origin + r (cos theta, sin theta)``: a circle through the origin with the FOE at the
    other end of its diameter.  (c) Level 1, C(r, theta), its maxima marked and the curve
    ``r = (F - origin) . (cos theta, sin theta)`` of the lines through the true FOE F.
    (d) Level 2, C(foe_x, foe_y) (``r/2 = a cos theta + b sin theta``, FOE = origin + (2a,
    2b)), the coarse winner and the truth.  (e) The finer space re-centred on the coarse
    winner (every vector's line again), drawn at its own foe_x, foe_y; its winner is the
    readout.

    Examples
    --------
    >>> import tempfile
    >>> from netsim.paper.foe import run_foe
    >>> run = run_foe("configs/foe_points.yaml")
    >>> path = figure_foe(run, Path(tempfile.mkdtemp()) / "figure4.png")
    >>> plt.imread(path).shape  # 14 x 9 inches at 80 dpi
    (720, 1120, 4)
    """
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle, Rectangle

    sim = run.sim
    pops = sim.model.populations
    truth, found, coarse = run.truth, run.estimate, run.coarse
    origin = np.asarray(sim.model.links["line_votes"].params["origin"], float)
    fl = pops["flow"]
    u, v = fl.state[fl.index["u"]], fl.state[fl.index["v"]]
    h, w = u.shape
    fig = plt.figure(figsize=(14, 9))
    grid = fig.add_gridspec(2, 6, left=0.05, right=0.955, bottom=0.07, top=0.9,
                            wspace=0.9, hspace=0.32)
    ax_a, ax_b = fig.add_subplot(grid[0, 0:3]), fig.add_subplot(grid[0, 3:6])
    ax_c, ax_d, ax_e = (fig.add_subplot(grid[1, 2 * i:2 * i + 2]) for i in range(3))

    def marks(ax, winner, label_truth=True):
        if truth is not None and label_truth:
            _mark(ax, truth[0], truth[1], "truth")
        if winner is not None:
            _mark(ax, winner[0], winner[1], "winner")

    # (a) the flow field and its lines
    speed = np.hypot(u, v)
    min_speed = float(sim.model.links["line_votes"].params["min_speed"])
    rows, cols = np.nonzero(speed > min_speed)
    keep = np.linspace(0, len(rows) - 1, min(len(rows), 400)).astype(int) if len(rows) else []
    r_, c_ = rows[keep], cols[keep]
    ax_a.quiver(c_, r_, u[r_, c_], v[r_, c_], angles="xy", scale_units="xy", scale=0.25,
                color="tab:blue", width=0.002, label=f"flow vectors (x4; {len(keep)} of "
                f"{len(rows)} shown)")
    if len(rows):
        pick = np.linspace(0, len(rows) - 1, min(len(rows), n_lines)).astype(int)
        y0, x0 = rows[pick].astype(float), cols[pick].astype(float)
        d = np.stack([u[rows[pick], cols[pick]], v[rows[pick], cols[pick]]], -1)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        far = 2.0 * np.hypot(h, w)
        segs = np.stack([np.stack([x0 - far * d[:, 0], y0 - far * d[:, 1]], -1),
                         np.stack([x0 + far * d[:, 0], y0 + far * d[:, 1]], -1)], 1)
        ax_a.add_collection(LineCollection(segs, colors="0.4", linewidths=0.5,
                                           label=f"the lines of {len(pick)} vectors"))
    marks(ax_a, found)
    ax_a.set_xlim(-0.5, w - 0.5)
    ax_a.set_ylim(h - 0.5, -0.5)
    ax_a.set_aspect("equal")
    ax_a.set_xlabel("x (px, image column)")
    ax_a.set_ylabel("y (px, image row, down)")
    ax_a.legend(loc="upper right", fontsize=7, framealpha=0.9)
    ax_a.set_title(f"(a) level 0: {len(rows)} flow vectors and their lines", fontsize=9)

    # (b) the level-1 maxima as normal feet: the circle on the origin and the FOE
    peaks = pops["line_peaks"]
    hp = peaks.state[peaks.index["output"]]
    rc, tc = _centres(peaks.axes[0]), _centres(peaks.axes[1])
    i, j = np.nonzero(hp > 0)
    feet = origin + rc[i, None] * np.stack([np.cos(tc[j]), np.sin(tc[j])], -1)
    sc = ax_b.scatter(feet[:, 0], feet[:, 1], s=8, c=hp[i, j], cmap="viridis",
                      label=f"{len(i)} level-1 maxima at origin + r (cos, sin)")
    fig.colorbar(sc, ax=ax_b, label="C(r, theta) at the maximum (fraction of the votes)",
                 shrink=0.85)
    if truth is not None:
        centre, radius = (origin + truth) / 2, float(np.hypot(*(truth - origin))) / 2
        ax_b.add_patch(Circle(tuple(centre), radius, fill=False, color="tab:cyan", ls="--",
                              lw=0.8, label="circle on the origin and the true FOE"))
    ax_b.plot(*origin, "ks", ms=5, label="origin of r")
    marks(ax_b, found)
    ax_b.add_patch(Rectangle((-0.5, -0.5), w, h, fill=False, color="0.6", lw=0.6,
                             label="the image"))
    ax_b.set_aspect("equal")
    ax_b.autoscale_view()
    ax_b.invert_yaxis()
    ax_b.set_xlabel("x (px, image column)")
    ax_b.set_ylabel("y (px, image row, down)")
    ax_b.legend(loc="lower right", fontsize=7, framealpha=0.9)
    ax_b.set_title("(b) level 1 maxima: a circle through the origin, diameter to the FOE",
                   fontsize=9)

    # (c) level 1: C(r, theta), theta horizontal
    lines = pops["lines"]
    hl = lines.state[lines.index["output"]]
    size = max(1, int(np.ceil(max(hl.shape) / 250)))  # a one-bin curve stays visible
    shown = ndimage.maximum_filter(np.sqrt(np.clip(hl, 0, None)), size=size)
    er, et = _edges(rc), _edges(tc)
    im = ax_c.imshow(shown, origin="lower", aspect="auto", cmap="magma",
                     interpolation="nearest", extent=(et[0], et[-1], er[0], er[-1]))
    fig.colorbar(im, ax=ax_c, label="sqrt C (fraction of the votes)", shrink=0.85)
    ax_c.plot(tc[j], rc[i], ".", color="tab:red", ms=2.5, label="winner: level-1 maxima")
    if truth is not None:
        t = np.linspace(et[0], et[-1], 300)
        ax_c.plot(t, (truth[0] - origin[0]) * np.cos(t) + (truth[1] - origin[1]) * np.sin(t),
                  "--", color="tab:cyan", lw=0.7, label="truth: lines through the FOE")
    ax_c.set_xlabel("theta (rad)")
    ax_c.set_ylabel("r (px)")
    ax_c.legend(loc="upper right", fontsize=7, framealpha=0.9)
    ax_c.set_title(f"(c) level 1: C(r, theta), {hl.shape[0]} x {hl.shape[1]} bins",
                   fontsize=9)

    # (d) level 2: C(foe_x, foe_y), image orientation
    f = pops["foe"]
    hf = f.state[f.index["output"]]
    im = ax_d.imshow(np.sqrt(np.clip(hf, 0, None)).T, origin="upper", cmap="magma",
                     interpolation="nearest", extent=_image_extent(f.axes))
    fig.colorbar(im, ax=ax_d, label="sqrt C (fraction of the votes)", shrink=0.85)
    ax_d.add_patch(Rectangle((-0.5, -0.5), w, h, fill=False, color="0.8", lw=0.6,
                             ls=":", label="the image"))
    marks(ax_d, coarse)
    step = float(_centres(f.axes[0])[1] - _centres(f.axes[0])[0])
    ax_d.set_xlabel("foe_x (px)")
    ax_d.set_ylabel("foe_y (px, down)")
    ax_d.legend(loc="upper right", fontsize=7, framealpha=0.9)
    ax_d.set_title(f"(d) level 2: C(foe_x, foe_y), {step:.2f} px bins", fontsize=9)

    # (e) the finer space around the coarse winner, at its own foe_x, foe_y
    ff = pops["foe_fine"]
    hff = ff.state[ff.index["output"]]
    centre = coarse if coarse is not None else np.zeros(2)
    left, right, bottom, top = _image_extent(ff.axes)
    im = ax_e.imshow(np.sqrt(np.clip(hff, 0, None)).T, origin="upper", cmap="magma",
                     interpolation="nearest",
                     extent=(centre[0] + left, centre[0] + right, centre[1] + bottom,
                             centre[1] + top))
    fig.colorbar(im, ax=ax_e, label="sqrt C (fraction of the votes)", shrink=0.85)
    marks(ax_e, found)
    fine = float(_centres(ff.axes[0])[1] - _centres(ff.axes[0])[0])
    err = run.error_px()
    ax_e.set_xlabel("foe_x (px)")
    ax_e.set_ylabel("foe_y (px, down)")
    ax_e.legend(loc="upper right", fontsize=7, framealpha=0.9)
    ax_e.set_title(f"(e) rescaled around the coarse winner, {fine:.3f} px bins: error "
                   f"{err:.3f} px", fontsize=9)
    fig.suptitle(title + f" ({run.name}: FOE {_xy(truth)}, found {_xy(found)})")
    return _finish(fig, path, 80)


def _xy(p) -> str:
    return "none" if p is None else f"({p[0]:.2f}, {p[1]:.2f}) px"


def figure_jobs(e1: RigidRun | None = None, e2: RigidRun | None = None,
                foe=None) -> list[tuple[int, object]]:
    """The drawing jobs ``(figure number, draw(path))`` of the runs given: Figure 4 from
    ``foe`` (a :class:`~netsim.paper.foe.FoeRun`), 6-8 from Experiment 1's run ``e1``,
    9-12 from Experiment 2's ``e2``; hand them to a :class:`FigureDrawer` as each run ends.

    Examples
    --------
    >>> figure_jobs()
    []
    """
    jobs = [] if foe is None else [(4, lambda p: figure_foe(foe, p))]
    if e1 is not None:
        jobs += [
            (6, lambda p: figure_flow(e1, p, title="Figure 6: Experiment 1, 3-d flow vectors")),
            (7, lambda p: figure_omega(e1, p, title="Figure 7: Experiment 1, "
                                       "H(omega_y, omega_z)")),
            (8, lambda p: figure_translation(e1, p, title="Figure 8: Experiment 1, "
                                             "(|Omega|, v_Tk)")),
        ]
    if e2 is not None:
        jobs += [
            (9, lambda p: figure_flow(e2, p, title="Figure 9: Experiment 2, 3-d flow with as "
                                      "many noise vectors")),
            (10, lambda p: figure_omega(e2, p, overexpose=True,
                                        title="Figure 10: Experiment 2, H(omega_y, omega_z), "
                                        "overexposed")),
            (11, lambda p: figure_translation(e2, p, title="Figure 11: Experiment 2, "
                                              "(|Omega|, v_Tk)")),
            (12, lambda p: figure_flow(e2, p, highlight=True, frames=(2, 5, 8),
                                       title="Figure 12: Experiment 2, recursive filtering: "
                                       "the vectors satisfying (4.6) highlighted")),
        ]
    return jobs


def write_figures(runs: dict[str, RigidRun], out: Path, progress: bool = False,
                  foe=None, workers: int | None = None) -> dict:
    """Figures 6-12 as PNG in ``out`` (and Figure 4 from ``foe``, a
    :class:`~netsim.paper.foe.FoeRun`, when given); returns {figure number: path}.

    ``runs`` holds ``experiment1`` and ``experiment2`` (:func:`~netsim.paper.run_rigid`).
    ``workers``: processes drawing at once (default: two per core where ``fork`` is
    available; 1 draws them here, one after the other).

    Examples
    --------
    Skipped: drawing the seven figures takes about 2 s (each of the functions above has
    a run example).

    >>> import tempfile
    >>> from netsim.paper import run_rigid
    >>> runs = {n: run_rigid(f"configs/{n}.yaml", ["stimulus.n_frames=3"])  # doctest: +SKIP
    ...         for n in ("experiment1", "experiment2")}
    >>> paths = write_figures(runs, Path(tempfile.mkdtemp()))  # doctest: +SKIP
    >>> {n: p.name for n, p in paths.items()}  # doctest: +SKIP
    {6: 'figure6.png', 7: 'figure7.png', 8: 'figure8.png', 9: 'figure9.png', 10: 'figure10.png',
     11: 'figure11.png', 12: 'figure12.png'}
    """
    jobs = figure_jobs(runs["experiment1"], runs["experiment2"], foe)
    with FigureDrawer(out, progress=progress, workers=workers, total=len(jobs)) as drawer:
        drawer.submit(jobs)
        return drawer.wait()


class FigureDrawer:
    """Draw figures while the runs that feed later ones go on: each submitted job is drawn
    in a process forked from this one at submission (so it sees every run made so far), at
    most ``workers`` at once, and :meth:`wait` collects ``{number: path}``.

    Matplotlib's drawing and PNG encoding are most of ``netsim figures``' time; drawing
    Experiment 1's figures while Experiment 2 runs keeps both cores busy.  Without ``fork``
    (Windows, macOS' default), with one worker, or while figures are kept for inspection
    (:class:`keep_figures`), a job is drawn here when submitted.  Leaving the block by an
    exception stops the workers and removes what they wrote (and ``out`` if it made it):
    nothing half-written is left.

    Examples
    --------
    >>> import tempfile
    >>> with FigureDrawer(Path(tempfile.mkdtemp()) / "figs", workers=1) as drawer:
    ...     drawer.submit([])
    ...     drawer.wait()
    {}
    """

    def __init__(self, out: str | os.PathLike, *, progress: bool = False,
                 workers: int | None = None, total: int | None = None) -> None:
        import multiprocessing as mp

        self.out = Path(out)
        if workers is None:
            cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") \
                else (os.cpu_count() or 1)
            workers = 2 * cores if cores > 1 else 1
        if _KEPT is not None or "fork" not in mp.get_all_start_methods() \
                or mp.get_start_method(allow_none=True) not in (None, "fork"):
            workers = 1
        self.workers = int(workers)
        self.progress = progress
        self.total = total
        self.paths: dict[int, Path] = {}
        self._pending: list = []
        self._running: dict = {}  # connection -> (process, number)

    def __enter__(self) -> FigureDrawer:
        self._made = not self.out.exists()
        self.out.mkdir(parents=True, exist_ok=True)
        self._bar = None
        if self.progress:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=self.total, unit="figure", desc="figures", leave=False)
        return self

    def __exit__(self, kind, exc, tb) -> None:
        import signal

        # Workers still drawing (a Ctrl-C, or another figure failed): a SIGINT lets each
        # remove its temporary file on the way out (atomic.replacing); one that does not
        # stop in time is killed, and what it left is removed here.
        for proc, _ in self._running.values():
            if proc.is_alive():
                os.kill(proc.pid, signal.SIGINT)
        for conn, (proc, number) in self._running.items():
            proc.join(timeout=5.0)
            if proc.is_alive():
                proc.kill()
                proc.join()
            conn.close()
            name = f"figure{number}.png"
            (self.out / name).unlink(missing_ok=True)
            for temp in self.out.glob(f".{name}.*"):
                if ".tmp" in temp.name:
                    temp.unlink(missing_ok=True)
        self._running = {}
        if self._bar is not None:
            self._bar.close()
        if kind is not None:
            for path in self.paths.values():
                path.unlink(missing_ok=True)
            if self._made and not any(self.out.iterdir()):
                self.out.rmdir()

    def submit(self, jobs: list) -> None:
        """Start drawing ``jobs`` (``(number, draw(path))``, :func:`figure_jobs`)."""
        if self.workers <= 1:
            for number, job in jobs:
                self._done(number, job(self.out / f"figure{number}.png"))
            return
        self._pending += list(jobs)
        self._start()

    def wait(self) -> dict[int, Path]:
        """Every submitted figure's path once written, by figure number."""
        from multiprocessing.connection import wait

        while self._running:
            for conn in wait(list(self._running)):
                # A worker stays in _running until its figure is in paths, so that an
                # interruption anywhere here leaves the figure for __exit__ to remove.
                proc, number = self._running[conn]
                try:
                    status, value = conn.recv()
                except EOFError:  # killed, or died before it could say
                    status, value = "error", f"figure {number}'s worker died"
                proc.join()
                if status != "ok":
                    raise RuntimeError(f"drawing figure {number} failed:\n{value}")
                self._done(number, Path(value))
                del self._running[conn]
                conn.close()
            self._start()
        return dict(sorted(self.paths.items()))

    def _start(self) -> None:
        import multiprocessing as mp

        ctx = mp.get_context("fork")
        while self._pending and len(self._running) < self.workers:
            number, job = self._pending.pop(0)
            here, there = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_draw_in_child, args=(there, job,
                                                             self.out / f"figure{number}.png"),
                               daemon=True)
            proc.start()
            there.close()
            self._running[here] = (proc, number)

    def _done(self, number: int, path: Path) -> None:
        self.paths[number] = path
        if self._bar is not None:
            self._bar.update(1)


def _draw_in_child(conn, job, path: Path) -> None:
    import traceback

    try:
        result = ("ok", str(job(path)))
    except KeyboardInterrupt:  # the parent is stopping (and says so): leave quietly
        os._exit(1)
    except BaseException:  # noqa: BLE001 - reported to the parent, which raises
        result = ("error", traceback.format_exc())
    try:
        conn.send(result)
    except OSError:  # the parent has gone
        pass
    finally:
        conn.close()
