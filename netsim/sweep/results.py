"""A sweep's results: the table (``results.csv``, ``results.json``), the plot and the summary
tables, all built from the point folders on disk (so they do not depend on which worker
ran what, or in which order).

Examples
--------
>>> flatten({"metrics": {"epe": 0.5, "all_pixels": {"aae_deg": 7.7}}, "steps": 3})
{'metrics.epe': 0.5, 'metrics.all_pixels.aae_deg': 7.7, 'steps': 3}
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from netsim import atomic

FIXED = ("point", "index")


def flatten(x: Mapping[str, Any], prefix: str = "") -> dict:
    """Nested mappings as one level of dotted keys (lists stay values).

    Examples
    --------
    >>> flatten({"a": {"b": 1, "c": [1, 2]}})
    {'a.b': 1, 'a.c': [1, 2]}
    """
    out = {}
    for k, v in x.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def collect(out: Path, tasks: Sequence[dict]) -> list[dict]:
    """One row per point, in sweep order: ``point``, ``index``, the swept values,
    ``status`` (``ok``, ``error``, or ``pending`` for a point not run yet), ``error`` and
    the flattened metrics.

    Examples
    --------
    >>> import tempfile
    >>> collect(Path(tempfile.mkdtemp()), [{"name": "0000-a", "index": 0,
    ...                                     "values": {"seed": 3}}])
    [{'point': '0000-a', 'index': 0, 'seed': 3, 'status': 'pending', 'error': None}]
    """
    rows = []
    for t in tasks:
        row = {"point": t["name"], "index": t["index"], **t["values"], "status": "pending",
               "error": None}
        pj = Path(out) / "points" / t["name"] / "point.json"
        if pj.is_file():
            rec = json.loads(pj.read_text(encoding="utf-8"))
            row["status"] = rec["status"]
            row["error"] = rec.get("error")
            row.update(flatten(rec.get("metrics") or {}))
            row["_record"] = rec
        rows.append(row)
    return rows


def _columns(rows: Sequence[dict]) -> list[str]:
    """point, index, the swept keys (in order), status, error, then the metrics sorted."""
    head: list[str] = []
    metric: set[str] = set()
    for r in rows:
        before = True
        for k in r:
            if k.startswith("_"):
                continue
            if k == "status":
                before = False
            if before and k not in head:
                head.append(k)
            elif not before and k not in ("status", "error"):
                metric.add(k)
    head += ["status", "error"]
    return head + sorted(metric - set(head))


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return str(v)


def csv_text(rows: Sequence[dict]) -> str:
    """``results.csv``: a header and one line per point; floats in full precision (so two
    runs of the same sweep give the same bytes), lists as JSON, missing values empty.

    Examples
    --------
    >>> print(csv_text([{"point": "0000-a", "index": 0, "seed": 1, "status": "ok",
    ...                  "error": None, "epe": 0.1, "n": [1, 2]}]), end="")
    point,index,seed,status,error,epe,n
    0000-a,0,1,ok,,0.1,"[1, 2]"
    """
    cols = _columns(rows)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in cols])
    return buf.getvalue()


def as_records(rows: Sequence[dict]) -> np.ndarray:
    """The table as a numpy record array: numeric columns float64 (NaN where missing) or
    int64, others strings.

    Examples
    --------
    >>> a = as_records([{"point": "p0", "seed": 1, "epe": 0.5}, {"point": "p1", "seed": 2}])
    >>> a["seed"].tolist(), a["epe"].tolist(), a.dtype["point"]
    ([1, 2], [0.5, nan], dtype('<U2'))
    """
    cols = _columns(rows)
    arrays, names = [], []
    for c in cols:
        vals = [r.get(c) for r in rows]
        real = [v for v in vals if v is not None]
        if real and all(isinstance(v, bool) for v in real):
            arr = np.array([bool(v) for v in vals])
        elif real and all(isinstance(v, int) and not isinstance(v, bool) for v in real) \
                and len(real) == len(vals):
            arr = np.array(vals, dtype=np.int64)
        elif real and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                          for v in real):
            arr = np.array([np.nan if v is None else float(v) for v in vals])
        else:
            arr = np.array([_cell(v) for v in vals], dtype=str)
        arrays.append(arr)
        names.append(c)
    return np.rec.fromarrays(arrays, names=names)


def json_data(spec, rows: Sequence[dict]) -> dict:
    """``results.json``: the sweep, and per point its values, status, error, full metrics
    and where and how long it ran.

    Examples
    --------
    >>> class S:
    ...     name, file, data = "s", "s.yaml", {"description": "", "config": "c"}
    >>> json_data(S(), [{"point": "0000-a", "index": 0, "status": "pending",
    ...                  "error": None}])["points"][0]["status"]
    'pending'
    """
    points = []
    for r in rows:
        rec = r.get("_record") or {}
        points.append({"point": r["point"], "index": r["index"],
                       "values": rec.get("values") or {k: v for k, v in r.items()
                                                       if k not in ("point", "index")
                                                       and not k.startswith("_")
                                                       and k not in ("status", "error")},
                       "status": r["status"], "error": r.get("error"),
                       "metrics": rec.get("metrics"), "seconds": rec.get("seconds"),
                       "cpu_seconds": rec.get("cpu_seconds"),
                       "host": rec.get("host"), "pid": rec.get("pid"),
                       "run_id": rec.get("run_id")})
    return {"sweep": spec.name, "file": str(spec.file),
            "description": spec.data.get("description", ""), "config": spec.data["config"],
            "n_points": len(rows), "points": points}


def write_results(spec, out: Path, rows: Sequence[dict], plot_dir: Path | None = None
                  ) -> list[Path]:
    """Write results.csv, results.json and, if the sweep has a plot, the figure and
    summary.md into ``out`` (and, with ``plot_dir``, the figure and the summary as
    ``NAME.png`` and ``NAME.md`` there, NAME the plot's file stem); returns the paths
    written.

    Examples
    --------
    >>> import tempfile
    >>> class S:
    ...     name, file = "s", "s.yaml"
    ...     data = {"description": "", "config": "c", "plot": None}
    >>> out = Path(tempfile.mkdtemp())
    >>> [p.name for p in write_results(S(), out, [])]
    ['results.csv', 'results.json']
    """
    out = Path(out)
    atomic.write_text(out / "results.csv", csv_text(rows))
    atomic.write_text(out / "results.json",
                      json.dumps(json_data(spec, rows), indent=1) + "\n")
    paths = [out / "results.csv", out / "results.json"]
    plot = spec.data.get("plot")
    if plot is not None and any(r["status"] == "ok" for r in rows):
        paths.append(plot_figure(plot, rows, out / plot["file"]))
        text = summary(plot, rows)
        atomic.write_text(out / "summary.md", text)
        paths.append(out / "summary.md")
        if plot_dir is not None:
            paths.append(plot_figure(plot, rows, Path(plot_dir) / plot["file"]))
            md = Path(plot_dir) / (Path(plot["file"]).stem + ".md")
            atomic.write_text(md, f"<!-- netsim sweep {spec.name}: written from the sweep's "
                              "points; do not edit -->\n\n" + text)
            paths.append(md)
    return paths


def _show(key: str | None, v: Any) -> str:
    """How a swept value is shown in a legend, a panel title or a table: a config path as
    its file stem.

    Examples
    --------
    >>> _show("config", "../foe_plane.yaml"), _show("point.method", "pair")
    ('foe_plane', 'pair')
    """
    if key == "config" and isinstance(v, str):
        return Path(v).stem
    return str(v)


def _order(values: Sequence[Any]) -> list[Any]:
    seen: list[Any] = []
    for v in values:
        if v not in seen:
            seen.append(v)
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in seen):
        return sorted(seen)
    return seen


def _num(v: Any) -> float:
    # a flag (True / False) is 1 / 0, so its mean over the points is the share that hold
    return float(v) if isinstance(v, (int, float)) else np.nan


def groups(plot: Mapping[str, Any], rows: Sequence[dict], metric: str
           ) -> dict[tuple, np.ndarray]:
    """``{(facet, hue, x): values of metric}`` over the finished points (scaled by
    ``y_scale``; missing values NaN).

    Examples
    --------
    >>> plot = {"x": "r", "hue": "m", "facet": None, "y_scale": {"e": 100.0}}
    >>> rows = [{"r": 0, "m": "a", "e": 0.01, "status": "ok"},
    ...         {"r": 0, "m": "a", "e": 0.03, "status": "ok"},
    ...         {"r": 1, "m": "a", "e": None, "status": "ok"}]
    >>> {k: v.tolist() for k, v in groups(plot, rows, "e").items()}
    {(None, 'a', 0): [1.0, 3.0], (None, 'a', 1): [nan]}
    """
    scale = float((plot.get("y_scale") or {}).get(metric, 1.0))
    out: dict[tuple, list] = {}
    for r in rows:
        if r["status"] != "ok":
            continue
        key = (r.get(plot["facet"]) if plot.get("facet") else None,
               r.get(plot["hue"]) if plot.get("hue") else None, r.get(plot["x"]))
        out.setdefault(key, []).append(scale * _num(r.get(metric)))
    return {k: np.array(v, float) for k, v in out.items()}


def _agg(vals: np.ndarray, how: str) -> float:
    if vals.size == 0 or np.isnan(vals).all():
        return np.nan
    return float({"median": np.nanmedian, "mean": np.nanmean, "min": np.nanmin,
                  "max": np.nanmax}[how](vals))


def _worst(vals: np.ndarray) -> float:
    return _agg(vals, "max")


def _label(plot, metric: str) -> str:
    return (plot.get("y_label") or {}).get(metric, metric)


def _panels(plot, rows):
    if plot.get("facet"):
        return [(f, plot["y"][0], _show(plot["facet"], f)) for f in
                _order([r.get(plot["facet"]) for r in rows if r["status"] == "ok"])]
    return [(None, m, _label(plot, m)) for m in plot["y"]]


def plot_figure(plot: Mapping[str, Any], rows: Sequence[dict], path: Path) -> Path:
    """The sweep's figure: one panel per metric (or per facet value), one line per hue
    value, the aggregate against x (dotted: the worst value, with ``worst``).

    Examples
    --------
    >>> import tempfile
    >>> import matplotlib.pyplot as plt
    >>> plot = {"x": "r", "y": ["e"], "hue": None, "facet": None, "aggregate": "median",
    ...         "worst": True, "log_y": True, "x_scale": 1.0, "x_label": None,
    ...         "y_scale": {}, "y_label": {}, "title": "demo", "width": None, "dpi": 50}
    >>> rows = [{"r": r, "e": 0.1 * (r + 1), "status": "ok"} for r in range(3)]
    >>> p = plot_figure(plot, rows, Path(tempfile.mkdtemp()) / "plot.png")
    >>> plt.imread(p).shape  # 4.5 x 4 inches at 50 dpi
    (200, 225, 4)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    panels = _panels(plot, rows)
    width = plot.get("width") or 4.5 * len(panels)
    fig, axs = plt.subplots(1, len(panels), figsize=(width, 4), squeeze=False,
                            sharey=bool(plot.get("facet")))
    xs_all = _order([r.get(plot["x"]) for r in rows if r["status"] == "ok"])
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs_all)
    integers = numeric and float(plot.get("x_scale", 1.0)) == 1.0 and all(
        float(v).is_integer() for v in xs_all)
    pos = {v: (float(v) * float(plot.get("x_scale", 1.0)) if numeric else i)
           for i, v in enumerate(xs_all)}
    hues = _order([r.get(plot["hue"]) for r in rows if r["status"] == "ok"]) \
        if plot.get("hue") else [None]
    markers = "os^vDP*X"
    for ax, (facet, metric, title) in zip(axs[0], panels):
        g = groups(plot, rows, metric)
        for j, h in enumerate(hues):
            xs = [x for x in xs_all if (facet, h, x) in g]
            med = [_agg(g[facet, h, x], plot["aggregate"]) for x in xs]
            line, = ax.plot([pos[x] for x in xs], med, marker=markers[j % len(markers)],
                            label=_show(plot["hue"], h) if h is not None else plot["aggregate"])
            if plot.get("worst"):
                ax.plot([pos[x] for x in xs], [_worst(g[facet, h, x]) for x in xs], ls=":",
                        color=line.get_color())
        if plot.get("log_y"):
            ax.set_yscale("log")
        if not numeric:
            ax.set_xticks(range(len(xs_all)), [_show(plot["x"], v) for v in xs_all])
        elif integers:  # a count (bodies, steps): no tick between two of them
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_xlabel(plot.get("x_label") or plot["x"])
        if plot.get("facet"):
            ax.set_title(title)
        ax.set_ylabel(f"{_label(plot, metric)}, {plot['aggregate']}"
                      + (" (dotted: worst)" if plot.get("worst") else ""))
        ax.grid(True, which="both", alpha=0.3)
    if plot.get("hue"):
        axs[0][0].legend()
    if plot.get("title"):
        fig.suptitle(plot["title"])
    fig.tight_layout()
    atomic.save_figure(fig, path, dpi=plot.get("dpi", 100))
    plt.close(fig)
    return Path(path)


def summary(plot: Mapping[str, Any], rows: Sequence[dict]) -> str:
    """summary.md: per metric (or one table with a facet column), rows x, columns the hue
    values, cells the aggregate and, with ``worst``, the worst value in brackets.

    Examples
    --------
    >>> plot = {"x": "r", "y": ["e"], "hue": "m", "facet": None, "aggregate": "median",
    ...         "worst": True, "x_format": "{:g}:1", "y_scale": {}, "y_label": {},
    ...         "number_format": "{:.3g}", "x_label": "noise"}
    >>> rows = [{"r": 1.0, "m": m, "e": e, "status": "ok"}
    ...         for m, e in (("a", 0.5), ("a", 0.7), ("a", 1.5), ("b", 2.0))]
    >>> print(summary(plot, rows))
    **e against noise**, median (worst) of 1-3 points per cell:
    <BLANKLINE>
    | noise | a | b |
    |---|---|---|
    | 1:1 | 0.7 (1.5) | 2 (2) |
    <BLANKLINE>
    """
    fmt, xfmt = plot.get("number_format", "{:.3g}"), plot.get("x_format", "{:g}")
    ok = [r for r in rows if r["status"] == "ok"]
    xs = _order([r.get(plot["x"]) for r in ok])
    hues = _order([r.get(plot["hue"]) for r in ok]) if plot.get("hue") else [None]
    xlabel = plot.get("x_label") or plot["x"]

    def fx(v):
        try:
            return xfmt.format(v)
        except (ValueError, TypeError):
            return _show(plot["x"], v)

    def cell(vals):
        a = _agg(vals, plot["aggregate"])
        text = fmt.format(a)
        if plot.get("worst"):
            text += f" ({fmt.format(_worst(vals))})"
        return text

    texts = []
    facets = _order([r.get(plot["facet"]) for r in ok]) if plot.get("facet") else [None]
    metrics = plot["y"][:1] if plot.get("facet") else plot["y"]
    for metric in metrics:
        g = groups(plot, rows, metric)
        sizes = sorted({len(v) for v in g.values()})
        n = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
        head = ([plot["facet"]] if plot.get("facet") else []) + [xlabel] + \
            [_show(plot["hue"], h) if h is not None else plot["aggregate"] for h in hues]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for f in facets:
            for x in xs:
                if not any((f, h, x) in g for h in hues):
                    continue
                cells = ([_show(plot["facet"], f)] if plot.get("facet") else []) + [fx(x)]
                cells += [cell(g[f, h, x]) if (f, h, x) in g else "" for h in hues]
                lines.append("| " + " | ".join(cells) + " |")
        what = f"{plot['aggregate']}" + (" (worst)" if plot.get("worst") else "")
        texts.append(f"**{_label(plot, metric)} against {xlabel}**, {what} of {n} points "
                     "per cell:\n\n" + "\n".join(lines) + "\n")
    return "\n".join(texts)
