"""Experiment configs: which network, the stimulus, the schedule, probes and metrics.

A config names its network file (relative to the config) and may override any network
value by key path, in its ``overrides`` mapping or on the command line
(``--set populations.flow.unit.lambda=0.5``).  ``--set`` keys whose first part is a
network key (``dtype``, ``retina``, ``populations``, ``links``) go to the network; all
others go to the config itself (``--set run.steps=10``).
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from netsim.errors import NetsimError, closest
from netsim.spec.expand import expand_network
from netsim.spec.network import DEFAULT_MAX_BYTES, NetworkSpec, check_size, network_from_data
from netsim.spec.schema import Context, List, Map, Obj, Scalar, Tagged, check, frozen
from netsim.spec.yamlio import (
    KeyPath,
    LineMap,
    Loader,
    check_bounds,
    copy_data,
    format_path,
    load_yaml,
    parse_path,
)

NETWORK_KEYS = ("dtype", "retina", "populations", "links")


def _stimulus_variants() -> dict:
    from netsim.stimuli import DEGRADE_PARAMS, STIMULI, takes_degrade
    from netsim.stimuli.degrade import DEGRADE_DOCS

    out = {}
    for name, fn in STIMULI.items():
        params = {}
        for pname, p in inspect.signature(fn).parameters.items():
            if p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
                continue
            default = p.default if p.default is not inspect.Parameter.empty else None
            if isinstance(default, tuple):
                default = _listify(default)
            params[pname] = Scalar("any", default=default,
                                   doc=f"Parameter '{pname}' of netsim.stimuli.{fn.__name__}.")
        if takes_degrade(name):  # noise and depth holes on any image stimulus
            for pname in DEGRADE_PARAMS:
                params[pname] = Scalar("any", default=None, nullable=True,
                                       doc=DEGRADE_DOCS[pname] + " (netsim.stimuli.degrade)")
        out[name] = params
    return out


def _listify(x: Any) -> Any:
    return [_listify(v) for v in x] if isinstance(x, (tuple, list)) else x


CONFIG = Obj(
    {
        "name": Scalar("str", default=None, nullable=True,
                       doc="Experiment name; default: the file's stem."),
        "description": Scalar("str", default="", doc="Free text."),
        "paper_figure": Scalar("str", default="", doc="The paper figure this reproduces."),
        "network": Scalar("any", elsewhere=True,
                          doc="Path of the network file, relative to this config (or the "
                              "network itself, inline, as in config.resolved.yaml)."),
        "seed": Scalar("int", default=0, minimum=0,
                       doc="Seed of the simulator's random generator: same seed, same bits."),
        "overrides": Map(Scalar("any", elsewhere=True), default={}, key_pattern=r"^[A-Za-z0-9_.]+$",
                         doc="Network values to replace, by dotted key path."),
        "stimulus": Tagged("kind", _stimulus_variants, default=None, nullable=True,
                           doc="The input sequence and its parameters.",
                           tag_doc="A stimulus generator from netsim.stimuli."),
        "measurement": Obj(
            {
                "velocity_noise": Scalar(
                    "float", default=None, nullable=True, minimum=0.0,
                    doc="The measurement noise of the records' velocities, declared once: "
                        "the per-component Gaussian standard deviation as a fraction of "
                        "the records' RMS speed (noise vectors included).  It is the "
                        "stimulus quantity velocity_noise, which the shipped rigid "
                        "networks give to every link whose votes carry it (bands instead "
                        "of exact lines, docs/rigid-body.md); null: the npz archive's "
                        "velocity_noise, else 0 (the paper's exact votes)."),
            },
            default={}, doc="What is known about the data's measurement noise "
                            "(docs/your-data.md).",
        ),
        "input": Obj(
            {
                "population": Scalar("str", doc="Population whose fields receive frames."),
                "fields": List(Scalar("str"), default=None, nullable=True, min_items=1,
                               doc="Fields that receive consecutive frames (a window); "
                                   "default: all of the population's fields."),
                "every": Scalar("int", default=0, minimum=0,
                                doc="Advance the window one frame every n steps; 0: never."),
                "start": Scalar("int", default=0, minimum=0, doc="First frame of the window."),
                "source": Scalar("str", default="frames", choices=("frames", "flow"),
                                 doc="frames: the stimulus images, a window of consecutive "
                                     "frames; flow: its true flow, (u, v) of one frame pair "
                                     "into the two fields named (e.g. [u, v])."),
                "depth_fields": List(Scalar("str"), default=None, nullable=True, min_items=1,
                                     doc="Fields of the same population that receive the "
                                         "stimulus's depth maps of the same window (as many "
                                         "as fields; source: frames, a stimulus with "
                                         "depth): frames and depth given together, as the "
                                         "paper assumes (networks/combined.yaml)."),
            },
            default=None, nullable=True, doc="How the stimulus frames feed the network.",
        ),
        "run": Obj(
            {
                "steps": Scalar("int", default=100, minimum=0, doc="Synchronous steps to run."),
                "settle_tol": Scalar("float", default=None, nullable=True, exclusive_minimum=0,
                                     doc="Stop early once no state value changes by more "
                                         "than this in one step."),
                "checkpoint_every": Scalar("int", default=0, minimum=0,
                                           doc="Write checkpoint.npz (then result.json) "
                                               "every n steps, besides step 0 and the end "
                                               "(0: those only)."),
                "progress": Scalar("bool", default=True, doc="Show a progress bar."),
                "kernels": Scalar("str", default="auto", choices=("auto", "numpy", "numba"),
                                  doc="How heavy loops run (netsim.kernels): numpy (the "
                                      "reference), numba (compiled; pip install "
                                      "'netsim[fast]') or auto (numba when installed). "
                                      "The numbers are the same."),
                "threads": Scalar("int", default=0, minimum=0,
                                  doc="Threads evaluating the populations of one step "
                                      "together (each reads only the previous state, so "
                                      "they are independent), at most one per core "
                                      "($NETSIM_THREADS when set): 0, as many as that; 1, "
                                      "one after another. "
                                      "Only steps with two or more populations reading "
                                      "votes or a rigid estimate of at least 10,000 "
                                      "sources are spread. The numbers are the same."),
            },
            default={}, doc="The schedule.",
        ),
        "probes": List(
            Obj(
                {
                    "population": Scalar("str", doc="Population to record."),
                    "fields": List(Scalar("str"), default=None, nullable=True,
                                   doc="Fields to record; default: all."),
                    "every": Scalar("int", default=1, exclusive_minimum=0,
                                    doc="Record every k steps."),
                }
            ),
            default=[], doc="Fields recorded during the run into probes.npz.",
        ),
        "metrics": Obj(
            {
                "kind": Scalar("str", default="flow", choices=("flow",),
                               doc="flow: compare a (u, v) population with the stimulus's "
                                   "true flow."),
                "population": Scalar("str", doc="Population holding the estimate."),
                "fields": List(Scalar("str"), default=["u", "v"], min_items=2, max_items=2,
                               doc="Fields holding u and v."),
                "border": Scalar("int", default=5, minimum=0,
                                 doc="Pixels left out at each image edge."),
                "gradient_threshold": Scalar(
                    "float", default=None, nullable=True, minimum=0,
                    doc="Count only pixels with spatial gradient magnitude >= this "
                        "(Barron et al. use 5 on 0..255 images); all-pixel figures are "
                        "reported beside."),
                "truth_frame": Scalar("int", default=None, nullable=True, minimum=0,
                                      doc="Frame of the true flow to compare with; default: "
                                          "the window's centre (its first frame for 2)."),
            },
            default=None, nullable=True, doc="Metrics written to result.json.",
        ),
        "figures": List(
            Obj(
                {
                    "population": Scalar("str", doc="Population to draw."),
                    "field": Scalar("str", default=None, nullable=True,
                                    doc="Field to draw; default: its output, or arrows for "
                                        "a (u, v) population."),
                    "file": Scalar("str", default=None, nullable=True,
                                   doc="PNG name; default: <population>[_<field>].png."),
                }
            ),
            default=[], doc="Figures written at the end of a run.",
        ),
        "limits": Obj(
            {
                "max_bytes": Scalar("float", default=float(DEFAULT_MAX_BYTES),
                                    exclusive_minimum=0,
                                    doc="Refuse networks whose state would need more bytes."),
            },
            default={}, doc="Resource limits checked before anything is allocated.",
        ),
    },
    doc="A netsim experiment config.",
)


@dataclass(frozen=True)
class ExperimentSpec:
    """A validated config with its validated network."""

    name: str
    config: Mapping[str, Any]
    network: NetworkSpec
    file: str | None
    base_dir: Path
    config_lines: LineMap | None

    def error(self, path: KeyPath, message: str) -> NetsimError:
        return Context(self.config_lines, self.file).error(tuple(path), message)


def parse_set(item: str) -> tuple[KeyPath, Any]:
    """Parse one ``KEY=VALUE`` of ``--set``; the value is read as YAML.

    Examples
    --------
    >>> parse_set("links.avg.weights=[0.5, 0.5]")
    (('links', 'avg', 'weights'), [0.5, 0.5])
    """
    if "=" not in item:
        raise NetsimError(f"expected KEY=VALUE, found '{item}'", key="--set")
    key, _, text = item.partition("=")
    try:
        path = parse_path(key.strip())
    except ValueError as exc:
        raise NetsimError(str(exc), key="--set") from None
    try:
        check_bounds(text, "--set")
        value = yaml.load(text, Loader=Loader) if text.strip() else None
    except NetsimError as exc:
        raise exc.located(key=key.strip()) from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise NetsimError(f"value of {key} is not valid YAML: {problem}: {text!r}",
                          key="--set") from None
    return path, value


def set_path(data: Any, path: KeyPath, value: Any, origin: tuple[str, int | None],
             lines: LineMap | None) -> None:
    """Set ``data[path] = value`` in place; the parent of the last key must exist.

    ``origin`` is the ``(file, line)`` the value came from: it locates errors and, with a
    line map, is recorded in ``lines.origins`` so later errors at ``path`` name it.

    Examples
    --------
    >>> data = {"run": {"steps": 100}, "probes": [{"every": 1}]}
    >>> lines = LineMap("a.yaml")
    >>> set_path(data, ("probes", 0, "every"), 5, ("b.yaml", 3), lines)
    >>> data, lines.where(("probes", 0, "every"))
    ({'run': {'steps': 100}, 'probes': [{'every': 5}]}, ('b.yaml', 3))
    >>> set_path(data, ("rnu", "steps"), 10, ("--set", None), None)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: --set: rnu.steps: cannot set: no key 'rnu' at '(top)' \
(did you mean 'run'?)
    """
    node = data
    for i, part in enumerate(path[:-1]):
        ok = (isinstance(node, dict) and part in node) or (
            isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node))
        if not ok:
            hint = closest(str(part), node) if isinstance(node, dict) else ""
            raise NetsimError(f"cannot set: no key '{part}' at "
                              f"'{format_path(path[:i]) or '(top)'}'{hint}", file=origin[0],
                              line=origin[1], key=format_path(path))
        node = node[part]
    last = path[-1]
    if isinstance(node, list):
        if not (isinstance(last, int) and 0 <= last < len(node)):
            raise NetsimError(f"cannot set: index {last} is outside the list of "
                              f"{len(node)}", file=origin[0], line=origin[1],
                              key=format_path(path))
    elif not isinstance(node, dict):
        raise NetsimError(f"cannot set: '{format_path(path[:-1])}' is not a mapping",
                          file=origin[0], line=origin[1], key=format_path(path))
    node[last] = value
    if lines is not None:
        lines.origins[tuple(path)] = origin


def load_network(path: str | Path, overrides: Sequence[tuple[KeyPath, Any, tuple]] = ()
                 ) -> NetworkSpec:
    """Load and validate a network file, applying ``(path, value, origin)`` overrides.

    Examples
    --------
    >>> spec = load_network("networks/horn_schunck.yaml",
    ...                     [(("retina",), [8, 8], ("--set", None))])
    >>> spec.name, list(spec.populations), spec.shape_of("flow")
    ('horn_schunck', ['image', 'gradient', 'flow'], (8, 8))
    """
    data, lines = load_yaml(path)
    if not isinstance(data, dict):
        raise NetsimError("expected a mapping of network keys at the top", file=str(path),
                          line=1)
    data, lines = expand_network(data, lines, str(path))
    for kp, value, origin in overrides:
        set_path(data, kp, value, origin, lines)
    return network_from_data(data, lines, str(path))


def load_config(path: str | Path, overrides: Sequence[str] = ()) -> ExperimentSpec:
    """Load a config and its network, with ``--set`` style overrides, all validated.

    Examples
    --------
    A ``--set`` key under a network key goes to the network, any other to the config:

    >>> exp = load_config("configs/hs_sinusoid1.yaml",
    ...                   ["run.steps=10", "populations.flow.unit.lambda=2"])
    >>> exp.name, exp.config["run"]["steps"], exp.network.name
    ('hs_sinusoid1', 10, 'horn_schunck')
    >>> exp.network.populations["flow"].unit.params["lambda"]
    2.0
    """
    path = Path(path)
    data, lines = load_yaml(path)
    if not isinstance(data, dict):
        raise NetsimError("expected a mapping of config keys at the top", file=str(path),
                          line=1)
    data = copy_data(data)
    net_overrides: list = []
    cli = [parse_set(item) for item in overrides]
    for kp, value in cli:
        if kp[0] not in NETWORK_KEYS:
            set_path(data, kp, value, ("--set", None), lines)
    ctx = Context(lines, str(path))
    cfg = check(data, CONFIG, (), ctx)
    for key, value in cfg["overrides"].items():
        try:
            kp = parse_path(key)
        except ValueError as exc:
            raise ctx.error(("overrides", key), str(exc)) from None
        net_overrides.append((kp, value, (str(path), lines.line(("overrides", key)))))
    for kp, value in cli:
        if kp[0] in NETWORK_KEYS:
            net_overrides.append((kp, value, ("--set", None)))
    if isinstance(cfg["network"], dict):
        net_data = copy_data(cfg["network"])
        sub = LineMap(str(path), {k[1:]: v for k, v in lines.lines.items()
                                  if k[:1] == ("network",)})
        net_data, sub = expand_network(net_data, sub, str(path))
        for kp, value, origin in net_overrides:
            set_path(net_data, kp, value, origin, sub)
        network = network_from_data(net_data, sub, str(path))
    elif isinstance(cfg["network"], str):
        net_path = _network_path(cfg["network"], path.parent)
        if net_path is None:
            from netsim.shipped import shipped_names

            raise ctx.error(("network",), f"network file '{cfg['network']}' not found "
                            f"(looked for {(path.parent / cfg['network']).resolve()}); a bare "
                            f"name may name a shipped network: "
                            f"{', '.join(shipped_names('networks'))}"
                            + closest(Path(cfg["network"]).stem, shipped_names("networks")))
        network = load_network(net_path, net_overrides)
    else:
        raise ctx.error(("network",), "expected the path of a network file")
    _check_references(cfg, network, ctx)
    name = cfg["name"] or path.stem
    return ExperimentSpec(name, frozen(cfg), network, str(path), path.parent, lines)


def _network_path(name: str, folder: Path) -> Path | None:
    """A config's ``network``: a file relative to the config's folder, or else, for a bare
    name (``rigid_motion_great_circle``, with or without ``.yaml``), the shipped network
    of that name; None when neither exists."""
    candidate = (folder / name).resolve()
    if candidate.is_file():
        return candidate
    bare = Path(name)
    if len(bare.parts) == 1 and bare.suffix in ("", ".yaml"):
        if (folder / f"{bare.stem}.yaml").is_file():
            return (folder / f"{bare.stem}.yaml").resolve()
        from netsim.shipped import shipped_dir

        shipped = shipped_dir() / "networks" / f"{bare.stem}.yaml"
        if shipped.is_file():
            return shipped.resolve()
    return None


FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def _check_figure_files(cfg: dict, ctx: Context) -> None:
    """A figure's ``file`` is one plain file name: it is written inside the run folder and
    nowhere else (no folders, no ``..``, not absolute, not hidden)."""
    import re

    seen: dict[str, int] = {}
    for i, fig in enumerate(cfg["figures"]):
        name = fig["file"]
        if name is None:
            continue
        if not re.match(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$", name) or \
                not name.lower().endswith(FIGURE_SUFFIXES):
            raise ctx.error(("figures", i, "file"), f"expected a plain file name ending in "
                            f"{', '.join(FIGURE_SUFFIXES)} (letters, digits, _, - and .; it is "
                            f"written inside the run folder), found {name!r}")
        if name in seen:
            raise ctx.error(("figures", i, "file"), f"figure {seen[name]} writes {name!r} too")
        seen[name] = i


def _check_references(cfg: dict, net: NetworkSpec, ctx: Context) -> None:
    pops = net.populations

    def pop(path, name):
        if name not in pops:
            raise ctx.error(path, f"no population named '{name}' in network '{net.name}'; "
                            f"expected one of {', '.join(pops)}" + closest(name, pops))
        return pops[name]

    def fields(path, p, names):
        for i, f in enumerate(names or ()):
            if f not in p.fields:
                raise ctx.error(path + (i,), f"population '{p.name}' has no field '{f}'; "
                                f"expected one of {', '.join(p.fields)}" + closest(f, p.fields))

    if cfg["input"] is not None:
        p = pop(("input", "population"), cfg["input"]["population"])
        fields(("input", "fields"), p, cfg["input"]["fields"])
        fields(("input", "depth_fields"), p, cfg["input"]["depth_fields"])
        if p.unit is not None:
            raise ctx.error(("input", "population"), f"population '{p.name}' has a unit "
                            f"function; input frames must go to a population without one")
    for i, pr in enumerate(cfg["probes"]):
        p = pop(("probes", i, "population"), pr["population"])
        fields(("probes", i, "fields"), p, pr["fields"])
    if cfg["metrics"] is not None:
        p = pop(("metrics", "population"), cfg["metrics"]["population"])
        fields(("metrics", "fields"), p, cfg["metrics"]["fields"])
        if cfg["stimulus"] is None:
            raise ctx.error(("metrics",), "flow metrics need a stimulus with true flow")
    for i, fig in enumerate(cfg["figures"]):
        p = pop(("figures", i, "population"), fig["population"])
        if fig["field"] is not None:
            fields(("figures", i), p, [fig["field"]])
    _check_figure_files(cfg, ctx)
    if net.retina is not None:
        check_size(net, None, cfg["limits"]["max_bytes"])
