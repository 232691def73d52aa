"""Sweep files: a base config, the values to sweep, and what to run at every point.

A sweep file is YAML validated like every other netsim file (:data:`SWEEP`, one-line
errors with ``file:line: key``; ``netsim schema sweep`` for editors).  Its points are the
product of

- ``grid``: key path -> list of values (every combination, keys in file order);
- ``sample``: ``n`` random draws of key paths (``low``/``high``, optionally ``log`` or
  ``integer``, or ``choices``) from ``numpy.random.default_rng(sample.seed)``;
- ``seeds``: a list of seeds (innermost), each written to ``seed_key`` (default the
  config's ``seed``) and given to the point function.

A key path is one of: ``config`` (the base config itself), ``point.NAME`` (a parameter of
the point function, ``point.function``'s registered schema), or any key of the config or
its network as for ``netsim run --set``.

Examples
--------
>>> import pathlib, tempfile
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> _ = (d / "s.yaml").write_text(
...     "config: hs_sinusoid1\\n"
...     "set: {stimulus.shape: [20, 24], run.steps: 3}\\n"
...     "grid:\\n  populations.flow.unit.lambda: [0.5, 2.0]\\n"
...     "seeds: [0, 1]\\n")
>>> spec = load_sweep(d / "s.yaml")
>>> [(p.index, p.values) for p in expand(spec)]  # doctest: +NORMALIZE_WHITESPACE
[(0, {'populations.flow.unit.lambda': 0.5, 'seed': 0}),
 (1, {'populations.flow.unit.lambda': 0.5, 'seed': 1}),
 (2, {'populations.flow.unit.lambda': 2.0, 'seed': 0}),
 (3, {'populations.flow.unit.lambda': 2.0, 'seed': 1})]
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from netsim.errors import NetsimError
from netsim.spec.schema import Context, List, Map, Obj, Scalar, Tagged, check, thawed
from netsim.spec.yamlio import LineMap, load_yaml

_KEY = r"^[A-Za-z0-9_.]+$"


def _optional(node):
    """A required parameter may come from the grid (``point.NAME``), so in the file's
    ``point`` mapping it is optional; each point's parameters are checked whole against the
    function's own schema when the points are prepared."""
    from dataclasses import replace

    from netsim.spec.schema import REQUIRED

    if getattr(node, "default", None) is REQUIRED:
        return replace(node, default=None, nullable=True)
    return node


def _point_variants() -> dict:
    from netsim.sweep.points import POINT_FUNCTIONS, ensure_builtins

    ensure_builtins()
    return {name: {k: _optional(v) for k, v in info.params.items()}
            for name, info in POINT_FUNCTIONS.items()}


_RANGE = Obj({
    "low": Scalar("float", default=None, nullable=True, doc="Lowest value (with high)."),
    "high": Scalar("float", default=None, nullable=True, doc="Highest value (with low)."),
    "log": Scalar("bool", default=False, doc="Draw uniformly in log(value) (low > 0)."),
    "integer": Scalar("bool", default=False, doc="Draw whole numbers in [low, high]."),
    "choices": List(Scalar("any"), default=None, nullable=True, min_items=1,
                    doc="Draw one of these instead of a range."),
}, doc="How one key is drawn: a range (low, high) or a list of choices.")

_PLOT = Obj({
    "x": Scalar("str", doc="Swept key on the horizontal axis (a grid key, or seed)."),
    "y": List(Scalar("str"), min_items=1, scalar_ok=True,
              doc="Metrics to plot (columns of results.csv), one panel each."),
    "hue": Scalar("str", default=None, nullable=True,
                  doc="Swept key with one line per value (e.g. point.method)."),
    "facet": Scalar("str", default=None, nullable=True,
                    doc="Swept key with one panel per value (then y names one metric)."),
    "aggregate": Scalar("str", default="median", choices=("median", "mean", "min", "max"),
                        doc="How the points that share x, hue and facet (seeds, the other "
                            "keys) are combined into the plotted value."),
    "worst": Scalar("bool", default=False,
                    doc="Also draw the largest value of each group, dotted."),
    "log_y": Scalar("bool", default=False, doc="Logarithmic vertical axis."),
    "x_scale": Scalar("float", default=1.0, doc="Multiply x by this before plotting."),
    "x_label": Scalar("str", default=None, nullable=True, doc="Horizontal axis label."),
    "x_format": Scalar("str", default="{:g}",
                       doc="Python format of x in summary.md's first column (of the "
                           "unscaled value, e.g. '{:g}:1' or '{:.0%}')."),
    "y_scale": Map(Scalar("float"), default={}, key_pattern=_KEY,
                   doc="Multiply a metric by this before plotting and tabulating."),
    "y_label": Map(Scalar("str"), default={}, key_pattern=_KEY,
                   doc="Axis label (and summary.md title) of a metric."),
    "number_format": Scalar("str", default="{:.3g}", doc="Format of summary.md's numbers."),
    "title": Scalar("str", default=None, nullable=True, doc="Figure title."),
    "file": Scalar("str", default="plot.png", doc="File name of the figure in the output "
                                                 "folder (a .png)."),
    "width": Scalar("float", default=None, nullable=True, exclusive_minimum=0,
                    doc="Figure width in inches (default: 4.5 per panel)."),
    "dpi": Scalar("int", default=100, minimum=10, doc="Figure resolution."),
}, default=None, nullable=True,
    doc="The plot of chosen metrics against a swept key (plot.png) and the summary tables "
        "(summary.md: the aggregate, and the worst value in brackets when worst is set).")

SWEEP = Obj(
    {
        "name": Scalar("str", default=None, nullable=True,
                       doc="Sweep name; default: the file's stem."),
        "description": Scalar("str", default="", doc="Free text."),
        "config": Scalar("str", doc="The base config: a path relative to this file, or the "
                                    "name of a shipped config (hs_sinusoid1)."),
        "set": Map(Scalar("any"), default={}, key_pattern=_KEY,
                   doc="Values every point overrides, by key path (as netsim run --set)."),
        "point": Tagged("function", _point_variants, default={"function": "run"},
                        tag_default="run",
                        doc="What runs at every point: a registered point function and "
                            "its parameters (default: run, the config as netsim run does).",
                        tag_doc="A point function from netsim.sweep.points."),
        "grid": Map(List(Scalar("any"), min_items=1), default={}, key_pattern=_KEY,
                    doc="Key path -> list of values; the points are every combination. "
                        "Keys: config (the base config), point.NAME (a point function "
                        "parameter) or a config/network key path."),
        "sample": Obj({
            "n": Scalar("int", exclusive_minimum=0, doc="Number of random draws."),
            "seed": Scalar("int", default=0, minimum=0, doc="Seed of the draws."),
            "keys": Map(_RANGE, key_pattern=_KEY, doc="Key path -> how it is drawn."),
        }, default=None, nullable=True,
            doc="Random points: n draws of the keys (times the grid and the seeds)."),
        "seeds": List(Scalar("int", minimum=0), default=None, nullable=True, min_items=1,
                      doc="Seeds, the innermost axis; each point's seed is written to "
                          "seed_key and given to the point function."),
        "seed_key": Scalar("str", default="seed", nullable=True,
                           doc="Key path each point's seed is written to (null: the seed "
                               "goes to the point function only)."),
        "imports": List(Scalar("str"), default=[],
                        doc="Modules imported in every worker before a point runs (names "
                            "or .py files relative to this file): user point functions, "
                            "unit functions, link kinds."),
        "plot": _PLOT,
    }
)


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep file (``data`` with defaults filled in)."""

    name: str
    data: Mapping[str, Any]
    file: str
    lines: LineMap | None

    @property
    def base_dir(self) -> Path:
        """The folder relative paths in the file are read from."""
        return Path(self.file).resolve().parent

    def error(self, path: tuple, message: str) -> NetsimError:
        """A located user error at key ``path`` of the file."""
        return Context(self.lines, self.file).error(tuple(path), message)


@dataclass(frozen=True)
class Point:
    """One point of a sweep: its position, swept values, and its folder name."""

    index: int
    values: Mapping[str, Any]
    name: str

    @property
    def seed(self) -> int | None:
        """The point's seed (None without a ``seeds`` axis)."""
        return self.values.get("seed")


def load_sweep(path: str | Path) -> SweepSpec:
    """Load and validate a sweep file (structure, key kinds, point parameters, sample
    ranges); the base config and every point's overrides are validated by
    :func:`netsim.sweep.runner.prepare`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "s.yaml"
    >>> _ = p.write_text("config: hs_sinusoid1\\ngird: {}\\n")
    >>> load_sweep(p)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../s.yaml:2: gird: unknown key; ... (did you mean 'grid'?)
    >>> _ = p.write_text("config: hs_sinusoid1\\ngrid:\\n  point.methd: [a]\\n")
    >>> load_sweep(p)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../s.yaml:3: grid.point.methd: point function 'run' has no \
parameter 'methd'
    """
    path = Path(path)
    data, lines = load_yaml(path)
    if not isinstance(data, dict):
        raise NetsimError("expected a mapping of sweep keys at the top", file=str(path),
                          line=1)
    ctx = Context(lines, str(path))
    imports = check(data.get("imports", []), SWEEP.fields["imports"], ("imports",), ctx)
    from netsim.sweep.points import import_module

    for i, name in enumerate(imports):  # first: they may register the point function
        try:
            import_module(name, path.resolve().parent)
        except NetsimError as exc:
            raise ctx.error(("imports", i), exc.message) from None
    cfg = check(data, SWEEP, (), ctx)
    spec = SweepSpec(cfg["name"] or path.stem, cfg, str(path), lines)
    _check_keys(spec)
    return spec


def _check_keys(spec: SweepSpec) -> None:
    cfg = spec.data
    point = cfg["point"]
    params = _point_variants()[point["function"]]
    seen: dict[str, tuple] = {}
    sample = cfg["sample"] or {"keys": {}}
    for where, keys in (("grid", cfg["grid"]), ("sample.keys", sample["keys"])):
        for key in keys:
            at = (*where.split("."), key)
            if key in seen:
                raise spec.error(at, f"swept twice (also at {'.'.join(seen[key])})")
            seen[key] = at
            if key in ("seed", "seeds") or (cfg["seed_key"] and key == cfg["seed_key"]
                                            and cfg["seeds"] is not None):
                raise spec.error(at, "seeds are swept with the seeds key")
            if key.startswith("point."):
                name = key[len("point."):]
                if name not in params or name == "function":
                    from netsim.errors import closest

                    raise spec.error(at, f"point function '{point['function']}' has no "
                                     f"parameter '{name}'" + closest(name, params))
                if where == "grid":
                    for i, v in enumerate(keys[key]):
                        check(v, params[name], (*at, i), Context(spec.lines, spec.file))
            elif key == "config" and where != "grid":
                raise spec.error(at, "the base config is swept in grid only")
            elif key == "config":
                for i, v in enumerate(keys[key]):
                    if not isinstance(v, str):
                        raise spec.error((*at, i), "expected a config path or name")
    for key, rng in sample["keys"].items():
        at = ("sample", "keys", key)
        if rng["choices"] is None:
            lo, hi = rng["low"], rng["high"]
            if lo is None or hi is None:
                raise spec.error(at, "expected low and high, or choices")
            if float(lo) > float(hi):
                raise spec.error(at, f"low {lo} is above high {hi}")
            if rng["log"] and float(lo) <= 0:
                raise spec.error((*at, "low"), "a log range needs low > 0")
    plot = cfg["plot"]
    if plot is not None:
        axes = [*cfg["grid"], *sample["keys"], "seed"]
        for k in ("x", "hue", "facet"):
            if plot[k] is not None and plot[k] not in axes:
                from netsim.errors import closest

                raise spec.error(("plot", k), f"'{plot[k]}' is not a swept key; expected "
                                 f"one of {', '.join(axes)}" + closest(plot[k], axes))
        if plot["facet"] is not None and len(plot["y"]) != 1:
            raise spec.error(("plot", "y"), "with facet, name one metric")
        if not plot["file"].endswith(".png") or "/" in plot["file"]:
            raise spec.error(("plot", "file"), "expected a .png file name")


def _draw(rng: np.random.Generator, how: Mapping[str, Any]) -> Any:
    if how["choices"] is not None:
        return thawed(how["choices"][int(rng.integers(len(how["choices"])))])
    lo, hi = float(how["low"]), float(how["high"])
    if how["integer"]:
        return int(rng.integers(int(np.ceil(lo)), int(np.floor(hi)) + 1))
    if how["log"]:
        return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))
    return float(rng.uniform(lo, hi))


def point_name(index: int, values: Mapping[str, Any]) -> str:
    """The folder name of a point: its index and a hash of its values, so a rerun of an
    edited sweep never mistakes another point's folder for this one's.

    Examples
    --------
    >>> point_name(7, {"run.steps": 3, "seed": 0})
    '0007-49d69a1726'
    """
    text = json.dumps(values, sort_keys=True, default=str)
    return f"{index:04d}-{hashlib.sha1(text.encode()).hexdigest()[:10]}"


def expand(spec: SweepSpec) -> list[Point]:
    """Every point of the sweep, in order: grid (first key outermost), then the random
    draws, then the seeds (innermost).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "s.yaml"
    >>> _ = p.write_text("config: hs_sinusoid1\\n"
    ...                  "sample: {n: 2, seed: 3, keys: {run.steps: {low: 1, high: 9, "
    ...                  "integer: true}}}\\n")
    >>> [p.values for p in expand(load_sweep(p))]
    [{'run.steps': 8}, {'run.steps': 1}]
    """
    cfg = spec.data
    grid = [[(k, thawed(v)) for v in vals] for k, vals in cfg["grid"].items()]
    combos = [dict(c) for c in itertools.product(*grid)] if grid else [{}]
    if cfg["sample"] is not None:
        rng = np.random.default_rng(cfg["sample"]["seed"])
        draws = [{k: _draw(rng, how) for k, how in cfg["sample"]["keys"].items()}
                 for _ in range(cfg["sample"]["n"])]
        combos = [{**c, **d} for c in combos for d in draws]
    seeds = list(cfg["seeds"]) if cfg["seeds"] is not None else [None]
    points = []
    for c in combos:
        for s in seeds:
            values = dict(c) if s is None else {**c, "seed": int(s)}
            i = len(points)
            points.append(Point(i, values, point_name(i, values)))
    return points
