"""``netsim animate``: the recorded steps of a population from a run's ``probes.npz``."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402

from netsim import atomic  # noqa: E402
from netsim.errors import NetsimError, closest  # noqa: E402


def probed(arrays) -> dict[str, list[str]]:
    """Population -> probed fields, from the keys of a ``probes.npz`` (``POP.FIELD`` and
    ``POP.FIELD.steps``).

    Examples
    --------
    >>> probed({"flow.u": 0, "flow.u.steps": 0, "flow.v": 0, "flow.v.steps": 0})
    {'flow': ['u', 'v']}
    """
    out: dict[str, list[str]] = {}
    for key in arrays:
        if key.endswith(".steps") or "." not in key:
            continue
        pop, field = key.split(".", 1)
        out.setdefault(pop, []).append(field)
    return out


def _describe(found: dict[str, list[str]]) -> str:
    return ", ".join(f"{p} ({', '.join(f)})" for p, f in found.items()) or "nothing"


def probe_frames(arrays, population: str, field: str | None = None
                 ) -> tuple[np.ndarray, np.ndarray, str]:
    """The recorded frames ``(n_records, *shape)``, their steps and a label.

    ``field`` None: the population's one probed field, or the speed |(u, v)| when both
    u and v were probed.  A population or field that was not probed is a one-line error
    naming what was.

    Examples
    --------
    >>> a = {"flow.u": np.ones((3, 2, 2)), "flow.u.steps": np.array([0, 5, 10]),
    ...      "flow.v": np.zeros((3, 2, 2)), "flow.v.steps": np.array([0, 5, 10])}
    >>> frames, steps, label = probe_frames(a, "flow")
    >>> frames.shape, steps.tolist(), label
    ((3, 2, 2), [0, 5, 10], 'flow |(u, v)|')
    >>> probe_frames(a, "lines")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    netsim.errors.NetsimError: --population: population 'lines' was not probed; probed: ...
    """
    found = probed(arrays)
    if population not in found:
        raise NetsimError(f"population '{population}' was not probed; probed: "
                          f"{_describe(found)}" + closest(population, found),
                          key="--population")
    fields = found[population]
    if field is None:
        if {"u", "v"} <= set(fields):
            u, v = arrays[f"{population}.u"], arrays[f"{population}.v"]
            return np.hypot(u, v), np.asarray(arrays[f"{population}.u.steps"]), \
                f"{population} |(u, v)|"
        if len(fields) != 1:
            raise NetsimError(f"population '{population}' has several probed fields "
                              f"({', '.join(fields)}); name one with --field", key="--field")
        field = fields[0]
    if field not in fields:
        raise NetsimError(f"field '{field}' of population '{population}' was not probed; "
                          f"probed: {', '.join(fields)}" + closest(field, fields),
                          key="--field")
    key = f"{population}.{field}"
    return np.asarray(arrays[key]), np.asarray(arrays[key + ".steps"]), key


def animate(frames: np.ndarray, steps, out: str | Path, *, label: str = "", axes: tuple = (),
            fps: float = 5.0) -> Path:
    """Write ``frames`` (one per record) as an animated GIF (matplotlib.animation,
    PillowWriter), atomically; one colour scale for all frames.

    Examples
    --------
    >>> import tempfile
    >>> from PIL import Image
    >>> path = Path(tempfile.mkdtemp()) / "a.gif"
    >>> _ = animate(np.random.default_rng(0).random((4, 6, 8)), [0, 1, 2, 3], path)
    >>> Image.open(path).n_frames
    4
    """
    frames = np.asarray(frames, np.float64)
    if frames.ndim > 3:
        frames = frames.reshape(frames.shape[0], frames.shape[1], -1)
    finite = frames[np.isfinite(frames)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if hi <= lo:
        hi = lo + 1.0
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    try:
        if frames.ndim == 2:  # one axis: a curve per record
            x = np.arange(frames.shape[1]) if not axes else \
                np.linspace(axes[0]["range"][0], axes[0]["range"][1], frames.shape[1])
            (art,) = ax.plot(x, frames[0])
            ax.set_ylim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
            ax.set_xlabel(axes[0]["name"] if axes else "unit")

            def draw(i):
                art.set_ydata(frames[i])
                ax.set_title(f"{label}, step {int(steps[i])}")
                return (art,)
        else:
            extent, origin = None, "upper"
            if len(axes) >= 2:
                extent = (axes[1]["range"][0], axes[1]["range"][1], axes[0]["range"][0],
                          axes[0]["range"][1])
                origin = "lower"
                ax.set_ylabel(axes[0]["name"])
                ax.set_xlabel(axes[1]["name"])
            art = ax.imshow(frames[0], vmin=lo, vmax=hi, cmap="viridis", extent=extent,
                            origin=origin, aspect="auto" if extent else "equal",
                            interpolation="nearest")
            fig.colorbar(art, ax=ax)

            def draw(i):
                art.set_data(frames[i])
                ax.set_title(f"{label}, step {int(steps[i])}")
                return (art,)
        anim = FuncAnimation(fig, draw, frames=len(frames), blit=False)
        with atomic.replacing(out, suffix=".gif") as tmp:
            anim.save(tmp, writer=PillowWriter(fps=fps), dpi=80)
    finally:
        plt.close(fig)
    return Path(out)


def animate_run(run_dir: str | Path, population: str, out: str | Path, *,
                field: str | None = None, fps: float = 5.0) -> tuple[Path, int]:
    """``netsim animate``: a GIF of ``population``'s probe records in a run directory;
    returns the path and the number of frames (= probe records).

    Examples
    --------
    >>> animate_run("no/such/run", "flow", "flow.gif")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    netsim.errors.NetsimError: no/such/run: not a run directory: no probes.npz ...
    """
    d = Path(run_dir)
    out = Path(out)
    if not (d / "probes.npz").is_file():
        raise NetsimError("not a run directory: no probes.npz (written by netsim run)",
                          file=str(d))
    if out.suffix.lower() != ".gif":
        raise NetsimError(f"expected a .gif file name, found '{out.name}'", key="--out")
    if not out.parent.is_dir():
        raise NetsimError("folder does not exist", key="--out", file=str(out.parent))
    from netsim.simulate.checkpoint import load

    arrays = load(d / "probes.npz")
    frames, steps, label = probe_frames(arrays, population, field)
    axes: tuple = ()
    cfg = d / "config.resolved.yaml"
    if cfg.is_file():
        try:
            from netsim.spec.config import load_config

            spec = load_config(cfg).network
            axes = tuple(spec.populations[population].axes)
        except (NetsimError, KeyError, AttributeError):
            axes = ()
    animate(frames, steps, out, label=label, axes=axes, fps=fps)
    return out, len(frames)
