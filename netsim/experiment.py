"""From a config file to a ready :class:`~netsim.simulate.Simulator`.

This is the glue of the three layers: load and validate (spec), make the stimulus, build
(sizes checked before allocating), and hand both to the simulator.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from netsim.builder.builder import build
from netsim.errors import NetsimError
from netsim.simulate import InputSchedule, Simulator
from netsim.spec.config import ExperimentSpec, load_config


def make_stimulus(exp: ExperimentSpec):
    """The config's stimulus, errors located at the config's ``stimulus`` keys.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> seq = make_stimulus(exp)
    >>> seq.name, seq.frames.shape, seq.flow.shape
    ('sinusoid1', (2, 20, 24), (1, 20, 24, 2))
    >>> exp = load_config("configs/hs_sinusoid1.yaml",
    ...                   ["stimulus={kind: npz, path: missing.npz}"])
    >>> make_stimulus(exp)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: --set: stimulus.path: file not found: .../configs/missing.npz (...)
    """
    from netsim.stimuli import make_stimulus as _make

    st = exp.config["stimulus"]
    if st is None:
        return None
    params = {k: _plain(v) for k, v in st.items() if k != "kind"}
    params = {k: v for k, v in params.items() if v is not None}
    if st["kind"] == "npz" and isinstance(params.get("path"), str):
        params["path"] = str((exp.base_dir / params["path"]).resolve())
        if Path(params["path"]).exists() and not Path(params["path"]).is_file():
            what = "a folder" if Path(params["path"]).is_dir() else "not a regular file"
            raise exp.error(("stimulus", "path"), f"{params['path']} is {what}; expected "
                            "an .npz file")
        if not Path(params["path"]).is_file():
            # The config line naming the file is where the mistake is.
            raise exp.error(("stimulus", "path"), f"file not found: {params['path']} "
                            "(a relative path is read from the config's folder)")
        _check_npz_size(exp, params["path"])
    else:
        _check_stimulus_size(exp, params)
    try:
        seq = _make(st["kind"], **params)
    except NetsimError as exc:
        key = exc.key or "stimulus"
        if not key.startswith("stimulus") and exc.file is None:
            key = f"stimulus.{key}"
        path = tuple(key.split("."))
        if exc.file is not None:
            raise
        raise exp.error(path, exc.message) from None
    except MemoryError as exc:
        # Generated before the network exists, so limits.max_bytes has not seen it yet.
        raise exp.error(("stimulus",), f"stimulus '{st['kind']}' does not fit in memory "
                        f"({exc}); reduce its size, shape, n_frames or n_points") from None
    except ValueError as exc:
        if "maximum possible size" not in str(exc) and "too big" not in str(exc):
            raise
        raise exp.error(("stimulus",), f"stimulus '{st['kind']}' is too large for an "
                        f"array ({exc}); reduce its size, shape, n_frames or n_points") \
            from None
    return seq


def _check_truth_frame(exp: ExperimentSpec, seq) -> None:
    m = exp.config["metrics"]
    flow = getattr(seq, "flow", None)
    if m is None or flow is None or m.get("truth_frame") is None:
        return
    n = flow.shape[0]
    if m["truth_frame"] >= n:
        raise exp.error(("metrics", "truth_frame"), f"frame {m['truth_frame']} is beyond the "
                        f"stimulus's true flow, which has {n} frame{'s' if n != 1 else ''} "
                        f"(0 to {n - 1})")


#: Bytes per pixel and frame a generated stimulus may hold: frames, depth and the two
#: flow components in float64.
_STIMULUS_BYTES_PER_PIXEL = 4 * 8


def _check_stimulus_size(exp: ExperimentSpec, params: dict) -> None:
    """Refuse a generated stimulus whose frames would exceed ``limits.max_bytes`` before
    generating it: ``shape`` (or ``size`` squared) x ``n_frames`` (and ``n_points`` x
    ``n_frames`` for tracks), parameters or their defaults."""
    import inspect
    import math

    from netsim.stimuli import STIMULI

    kind = exp.config["stimulus"]["kind"]
    fn = STIMULI.get(kind)
    if fn is None or kind == "npz":
        return
    values = {k: p.default for k, p in inspect.signature(fn).parameters.items()
              if p.default is not inspect.Parameter.empty}
    values.update(params)

    def whole(x):
        return x if isinstance(x, int) and not isinstance(x, bool) and x > 0 else None

    shape = values.get("shape")
    pixels = None
    if isinstance(shape, (list, tuple)) and shape and all(whole(n) for n in shape):
        pixels = math.prod(shape)
    elif whole(values.get("size")):
        pixels = values["size"] ** 2
    elif whole(values.get("n_points")):
        pixels = values["n_points"]
    frames = whole(values.get("n_frames")) or 2
    if pixels is None:
        return
    need = pixels * frames * _STIMULUS_BYTES_PER_PIXEL
    limit = exp.config["limits"]["max_bytes"]
    if need > limit:
        raise exp.error(("stimulus",), f"stimulus too large: {frames:,} frames of {pixels:,} "
                        f"values need about {need:,} bytes, over the limit of {int(limit):,} "
                        f"bytes (limits.max_bytes); reduce its size, shape, n_frames or "
                        f"n_points")


def _check_npz_size(exp: ExperimentSpec, path: str) -> None:
    from netsim.stimuli.npz import npz_declared_bytes

    limit = exp.config["limits"]["max_bytes"]
    for key, nbytes in npz_declared_bytes(path).items():
        if nbytes > limit:
            raise NetsimError(f"declares {nbytes:,} bytes of data, over the limit of "
                              f"{int(limit):,} bytes (limits.max_bytes); it was not read",
                              file=path, key=key)


def _plain(x):
    if isinstance(x, tuple):
        return [_plain(v) for v in x]
    return x


def load(config: str | Path, overrides: Sequence[str] = ()) -> Simulator:
    """Load a config, build its network and return a simulator at step 0.

    ``overrides`` are ``KEY=VALUE`` strings as for ``netsim run --set``.  The returned
    simulator has ``.experiment`` (the validated spec) and ``.stimulus`` attributes.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> sim.step(3)
    >>> sim["flow"].field("u").shape, sim.n_steps
    ((20, 24), 3)
    """
    exp = load_config(config, overrides)
    return simulator_for(exp)


def simulator_for(exp: ExperimentSpec) -> Simulator:
    """Make ``exp``'s stimulus, build its network and return a simulator at step 0.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> sim = simulator_for(exp)
    >>> sim["flow"].shape, sim.n_steps, sim.stimulus.name, sim.inputs.fields
    ((20, 24), 0, 'sinusoid1', ('f0', 'f1'))
    """
    cfg = exp.config
    seq = make_stimulus(exp)
    from netsim.stimuli.tracks import Tracks

    is_tracks = isinstance(seq, Tracks)  # N variable records: a retina of (1, N)
    retina = ((1, seq.n_points) if is_tracks else tuple(seq.shape)) \
        if seq is not None else None
    _check_truth_frame(exp, seq)
    # Depth before the network is sized from the data: a stimulus without depth has no
    # focal length either, and the missing depth is what the user has to fix first.
    inp0 = cfg["input"] or {}
    if inp0.get("depth_fields") and seq is not None and not is_tracks \
            and inp0.get("source", "frames") != "flow":  # those get their own message
        _check_depth(exp, seq)
    if cfg["metrics"] is not None and getattr(seq, "flow", None) is None:
        # Checked before the run: a Tracks stimulus or an npz without flow has no truth.
        what = " (it holds 3-d flow tracks, not an image sequence)" if is_tracks else ""
        raise exp.error(("metrics",), f"stimulus '{seq.name}' has no true flow to compare "
                        f"with{what}")
    exp = sized_to(exp, seq, retina)
    net = exp.network
    if net.retina is not None and retina is not None and tuple(net.retina) != retina:
        raise exp.error(("stimulus",), f"stimulus frames are {list(retina)} but the network's "
                        f"retina is {list(net.retina)}; set retina: input or match the sizes")
    inputs = None
    if cfg["input"] is not None:
        if seq is None:
            raise exp.error(("input",), "an input schedule needs a stimulus")
        inp = cfg["input"]
        pop = net.populations[inp["population"]]
        fields = tuple(inp["fields"] or pop.fields)
        stacked = inp.get("source", "frames") == "flow" or is_tracks
        if is_tracks:  # per frame, the named channels of every track (T, n, 1, N)
            from netsim.stimuli.rigid import tracks_frames

            frames = tracks_frames(seq, fields).astype(np.dtype(net.dtype))
        elif stacked:  # the true flow (T-1, H, W, 2) as records (T-1, 2, H, W) into (u, v)
            if seq.flow is None:
                raise exp.error(("input", "source"), f"stimulus '{seq.name}' has no true flow")
            if len(fields) != 2:
                raise exp.error(("input", "fields"), f"flow input goes to two fields (u, v); "
                                f"found {len(fields)}")
            frames = np.moveaxis(seq.flow, -1, 1).astype(np.dtype(net.dtype))
        else:
            if seq.frames is None:
                raise exp.error(("input", "source"), f"stimulus '{seq.name}' has flow but no "
                                f"frames; set input.source: flow, or give the npz 'frames'")
            frames = seq.frames.astype(np.dtype(net.dtype), copy=False)
        T = frames.shape[0]
        window = 1 if stacked else len(fields)
        if inp["start"] + window > T:
            raise exp.error(("input", "fields"), f"the window needs {window} frames from "
                            f"frame {inp['start']} but the stimulus has {T}")
        if inp.get("depth_fields"):
            frames, fields, stacked = _with_depth(exp, seq, frames, fields, stacked,
                                                  tuple(inp["depth_fields"]))
        inputs = InputSchedule(frames, pop.name, fields, inp["every"], inp["start"],
                               stacked=stacked)
    try:
        model = build(net, retina, cfg["limits"]["max_bytes"], cfg["run"]["kernels"])
    except NetsimError as exc:
        raise exc.located(file=exp.file) from None
    if inputs is not None:
        shape = model.populations[inputs.population].shape
        fshape = tuple(inputs.frames.shape[2 if inputs.stacked else 1:])
        if fshape != shape:
            raise exp.error(("input", "population"), f"frames are {list(fshape)}"
                            f" but population '{inputs.population}' is {list(shape)}")
    probes = [(p["population"], p["fields"], p["every"]) for p in cfg["probes"]]
    sim = Simulator(model, seed=cfg["seed"], inputs=inputs, probes=probes,
                    threads=cfg["run"]["threads"])
    sim.experiment = exp
    sim.stimulus = seq
    return sim


def _with_depth(exp: ExperimentSpec, seq, frames: np.ndarray, fields: tuple[str, ...],
                stacked: bool, depth_fields: tuple[str, ...]):
    """Frames and depth of each window as one stacked record per window start:
    ``(T - w + 1, 2 w, H, W)`` into ``fields + depth_fields`` (``input.depth_fields``).
    That ``seq`` has depth :func:`simulator_for` checked before sizing the network."""
    if stacked:
        raise exp.error(("input", "depth_fields"), "depth goes with a window of frames "
                        "(input.source: frames), not with flow or tracks")
    w = len(fields)
    if len(depth_fields) != w:
        raise exp.error(("input", "depth_fields"), f"{len(depth_fields)} depth fields for a "
                        f"window of {w} frames; give as many as input.fields")
    depth = seq.depth.astype(frames.dtype, copy=False)
    n = frames.shape[0] - w + 1
    both = np.stack([np.concatenate([frames[t:t + w], depth[t:t + w]]) for t in range(n)])
    return both, fields + depth_fields, True


def _check_depth(exp: ExperimentSpec, seq) -> None:
    if getattr(seq, "depth", None) is None:
        raise exp.error(("input", "depth_fields"), f"stimulus '{seq.name}' has no depth")


def sized_experiment(exp: ExperimentSpec) -> ExperimentSpec:
    """``exp`` sized for its own stimulus (:func:`sized_to`): what a run of it resolves its
    axis ranges to, and writes to ``config.resolved.yaml``.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/foe_plane.yaml", ["stimulus.size=64"])
    >>> sized_experiment(exp).network.sized_from_data
    []
    """
    if not (exp.network.sized_from_data or exp.network.params_from_data):
        return exp
    seq = make_stimulus(exp)
    from netsim.stimuli.tracks import Tracks

    retina = None if seq is None else (
        (1, seq.n_points) if isinstance(seq, Tracks) else tuple(seq.shape))
    return sized_to(exp, seq, retina)


def sized_to(exp: ExperimentSpec, stimulus, retina: tuple[int, int] | None
             ) -> ExperimentSpec:
    """``exp`` with the axis ranges that name stimulus quantities resolved for
    ``stimulus`` (:func:`netsim.spec.network.resolve_network`); ``exp`` when none do.

    Examples
    --------
    >>> from netsim.spec.config import load_config
    >>> exp = load_config("configs/foe_plane.yaml", ["stimulus.size=64"])
    >>> exp.network.populations["lines"].axes[0]["range"]
    ('-diagonal', 'diagonal')
    >>> sized = sized_to(exp, make_stimulus(exp), (64, 64))
    >>> [round(v, 2) for v in sized.network.populations["lines"].axes[0]["range"]]
    [-90.51, 90.51]
    """
    import dataclasses

    from netsim.spec.network import resolve_network
    from netsim.stimuli.quantities import stimulus_quantities

    if not (exp.network.sized_from_data or exp.network.params_from_data):
        return exp
    if exp.network.sized_from_data and stimulus is None and retina is None \
            and exp.network.retina is None:
        raise exp.error(("network",), "the network sizes axes from the data "
                        f"({exp.network.sized_from_data[0][0]}) but the config has no "
                        "stimulus")
    declared = (exp.config.get("measurement") or {}).get("velocity_noise")
    net = resolve_network(exp.network, stimulus_quantities(
        stimulus, retina or exp.network.retina, velocity_noise=declared))
    return dataclasses.replace(exp, network=net)


def truth_frame(sim: Simulator) -> int:
    """Frame of the stimulus's true flow that the metrics and the run's figures compare
    with: ``metrics.truth_frame``, else the input window's centre (its first frame for 2).

    Examples
    --------
    >>> import netsim
    >>> small = ["stimulus.size=32", "stimulus.n_frames=3", "input.every=2"]
    >>> sim = netsim.load("configs/hs_camera_translate.yaml", small)
    >>> truth_frame(sim)  # the window (f0, f1) starts at frame 0
    0
    >>> sim.step(2)       # the input moves on to frames (1, 2)
    >>> truth_frame(sim)
    1
    >>> truth_frame(netsim.load("configs/hs_camera_translate.yaml",
    ...                         small + ["metrics.truth_frame=1"]))
    1
    """
    m = sim.experiment.config["metrics"] or {}
    t = m.get("truth_frame")
    if t is None:
        window = len(sim.inputs.fields) if sim.inputs else 2
        t = sim.frame + (window - 1) // 2
    return min(t, sim.stimulus.flow.shape[0] - 1)


def flow_metrics_for(sim: Simulator) -> dict:
    """``metrics`` of result.json: AAE, EPE and density against the stimulus's true flow.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> sim.step(101)
    >>> m = flow_metrics_for(sim)  # the README's 7.72 deg was measured on 100 x 100
    >>> round(m["aae_deg"], 1), m["n_pixels"], m["border"], m["truth_frame"]
    (7.7, 140, 5, 0)
    >>> flow_metrics_for(netsim.load("configs/foe_plane.yaml", ["stimulus.size=32"]))
    {}
    """
    from netsim.analysis.metrics import flow_metrics, gradient_mask

    exp = sim.experiment
    m = exp.config["metrics"]
    seq = sim.stimulus
    if m is None or seq is None:
        return {}
    t = truth_frame(sim)
    pop = sim[m["population"]]
    est = np.stack([pop.field(m["fields"][0]), pop.field(m["fields"][1])], axis=-1)
    truth = seq.flow[t]
    out = {"truth_frame": int(t), "border": int(m["border"])}
    all_px = flow_metrics(est, truth, border=m["border"])
    if m["gradient_threshold"] is not None and seq.frames is not None:
        mask = gradient_mask(seq.frames[t], threshold=m["gradient_threshold"])
        sel = flow_metrics(est, truth, border=m["border"], mask=mask)
        out.update(sel)
        out["gradient_threshold"] = float(m["gradient_threshold"])
        out["all_pixels"] = all_px
    else:
        out.update(all_px)
    return out
