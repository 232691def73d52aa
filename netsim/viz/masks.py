"""What a mask cut: stencil links drawn between unit centres over the population image
(cut links highlighted), or the sources a per-source mask disabled marked."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

from netsim import atomic  # noqa: E402
from netsim.errors import NetsimError, closest  # noqa: E402

#: Largest window (units per side) whose links are drawn one by one.
MAX_WINDOW = 64


def _image(pop, field: str | None) -> tuple[np.ndarray, str]:
    """The population's image under the links: a field, or |(u, v)| of a flow."""
    if field is None and {"u", "v"} <= set(pop.fields):
        return np.hypot(pop.state[pop.index["u"]], pop.state[pop.index["v"]]), "|(u, v)|"
    field = field or pop.output
    if field not in pop.index:
        raise NetsimError(f"population '{pop.name}' has no field '{field}'; expected one of "
                          f"{', '.join(pop.fields)}" + closest(field, pop.fields), key="--field")
    return pop.state[pop.index[field]], field


def _window(cut: np.ndarray, shape: tuple[int, int], size: int) -> tuple[slice, slice]:
    """A ``size`` x ``size`` box (or the whole image) centred on the cut links."""
    H, W = shape
    if H <= size and W <= size:
        return slice(0, H), slice(0, W)
    if cut.any():
        r, c = (int(np.median(i)) for i in np.nonzero(cut))
    else:
        r, c = H // 2, W // 2
    r0 = int(np.clip(r - size // 2, 0, max(0, H - size)))
    c0 = int(np.clip(c - size // 2, 0, max(0, W - size)))
    return slice(r0, min(H, r0 + size)), slice(c0, min(W, c0 + size))


def plot_mask(mask, *, field: str | None = None, ax=None, window: int = MAX_WINDOW):
    """Draw what ``mask`` (a built :class:`~netsim.builder.links.mask.MaskLinks`) cut.

    Stencil family (a bit per link): the image of the family's population (``field``, or
    the speed of a (u, v) population) with every existing link drawn between unit
    centres, enabled ones thin and grey, cut ones thick and red; a window of at most
    ``window`` units per side around the cuts.  Constraint, one_to_one and weights families
    (a bit per source unit): the image of the family's source population with every
    disabled source marked by a red cross.  The title counts what was cut.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "m", "retina": [6, 6], "populations": {
    ...     "x": {"kind": "retinotopic", "fields": ["output"]},
    ...     "marks": {"kind": "retinotopic", "fields": ["output"]},
    ...     "y": {"kind": "retinotopic", "fields": ["output"],
    ...           "sites": {"input": {"function": "mean"}}, "unit": {"function": "norm"}}},
    ...     "links": {"avg": {"kind": "stencil", "from": "x", "to": "y.input",
    ...                       "offsets": [[0, 1], [1, 0]]},
    ...               "cut": {"kind": "mask", "from": "marks", "to": "avg"}}}))
    >>> model.populations["marks"].state[0, :, :3] = 1.0
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> ax = plot_mask(model.masks[0])
    >>> ax.get_title()
    'mask cut: 6 of 60 links of avg cut'
    >>> plt.close(ax.figure)
    """
    fam = mask.family
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5.5))
    if not mask.per_source:
        pop = fam.target
        if len(pop.shape) != 2:
            raise NetsimError(f"mask '{mask.name}': only 2-d stencil families are drawn; "
                              f"'{pop.name}' has {len(pop.shape)} axes", key="--mask")
        img, label = _image(pop, field)
        cut = (fam.exists & ~fam.enabled)
        rows, cols = _window(cut.any(axis=0), pop.shape, window)
        im = ax.imshow(img, cmap="gray", interpolation="nearest")
        plt.colorbar(im, ax=ax, label=f"{pop.name}.{label}")
        segs = {True: [], False: []}
        for k, off in enumerate(fam.offsets):
            live = fam.exists[k][rows, cols]
            for r, c in zip(*np.nonzero(live)):
                r, c = r + rows.start, c + cols.start
                seg = [(c, r), (c + off[1], r + off[0])]
                segs[bool(fam.enabled[k, r, c])].append(seg)
        ax.add_collection(LineCollection(segs[True], colors="0.7", linewidths=0.4,
                                         label="enabled"))
        ax.add_collection(LineCollection(segs[False], colors="red", linewidths=1.6,
                                         label="cut"))
        ax.set_xlim(cols.start - 0.5, cols.stop - 0.5)
        ax.set_ylim(rows.stop - 0.5, rows.start - 0.5)
        n_cut, n_all = int(cut.sum()), int(fam.exists.sum())
        what = f"{n_cut} of {n_all} links of {fam.name} cut"
        ax.set_xlabel("x (column)")
        ax.set_ylabel("y (row)")
    else:
        pop = fam.source
        img, label = _image(pop, field)
        off = ~fam.enabled
        extent, origin = None, "upper"
        if pop.kind == "retinotopic" or img.ndim != 2:
            ys, xs = np.nonzero(off.reshape(img.shape)) if img.ndim == 2 else \
                (np.zeros(int(off.sum())), np.flatnonzero(off))
        else:  # a parameter space: axis units, first axis up
            a0, a1 = pop.axes
            extent = (a1["range"][0], a1["range"][1], a0["range"][0], a0["range"][1])
            origin = "lower"
            c0, c1 = pop.axis_centres()
            i, j = np.nonzero(off)
            ys, xs = c0[i], c1[j]
        if img.ndim == 1:
            ax.plot(img, color="0.3")
            ax.plot(xs, img[xs.astype(int)], "x", color="red", label="disabled")
        else:
            im = ax.imshow(img, cmap="gray", interpolation="nearest", extent=extent,
                           origin=origin, aspect="auto" if extent else "equal")
            plt.colorbar(im, ax=ax, label=f"{pop.name}.{label}")
            ax.scatter(xs, ys, marker="x", s=6 if xs.size > 2000 else 14, linewidths=0.6,
                       color="red", label="disabled")
        what = f"{int(off.sum())} of {off.size} sources of {fam.name} disabled"
    ax.set_title(f"mask {mask.name}: {what}")
    return ax


def save_mask_figure(model, name: str, path: str | Path, *, field: str | None = None,
                     step: int | None = None) -> Path:
    """Write :func:`plot_mask` of mask ``name`` of a built model to ``path`` atomically.

    Examples
    --------
    >>> import tempfile
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "m", "retina": [4, 4], "populations": {
    ...     "x": {"kind": "retinotopic", "fields": ["output"]},
    ...     "y": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "norm"},
    ...           "sites": {"input": {"function": "sum"}}}},
    ...     "links": {"xy": {"kind": "one_to_one", "from": "x", "to": "y.input"},
    ...               "quiet": {"kind": "mask", "from": "x", "to": "xy"}}}))
    >>> path = save_mask_figure(model, "quiet", Path(tempfile.mkdtemp()) / "quiet.png")
    >>> path.name
    'quiet.png'
    >>> save_mask_figure(model, "quite", path)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    netsim.errors.NetsimError: --mask: no mask named 'quite'; ... (did you mean 'quiet'?)
    """
    masks = {m.name: m for m in model.masks}
    if name not in masks:
        raise NetsimError(f"no mask named '{name}'; expected one of "
                          f"{', '.join(masks) or '(none)'}" + closest(name, masks), key="--mask")
    fig, ax = plt.subplots(figsize=(6.5, 6))
    try:
        plot_mask(masks[name], field=field, ax=ax)
        if step is not None:
            ax.set_title(ax.get_title() + f" (after step {step})", fontsize=9)
        fig.tight_layout()
        atomic.save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)
    return Path(path)
