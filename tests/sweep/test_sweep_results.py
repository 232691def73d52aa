"""The results table, the summary tables and the plot, against numbers computed here."""

from __future__ import annotations

import csv
import io
import json

import matplotlib.pyplot as plt
import numpy as np
import pytest
from conftest import ROOT, write

from netsim.sweep.results import as_records, csv_text, groups, summary
from netsim.sweep.runner import run_sweep

PLOT = {"x": "r", "y": ["e"], "hue": "m", "facet": None, "aggregate": "median",
        "worst": True, "x_format": "{:g}", "y_scale": {}, "y_label": {},
        "number_format": "{:.4g}", "x_label": None}


def _rows(rng, n=40):
    rows = []
    for i in range(n):
        rows.append({"point": f"{i:04d}", "index": i, "r": float(i % 4), "m": "ab"[i % 2],
                     "status": "ok" if i % 7 else "error", "error": None if i % 7 else "x",
                     "e": float(rng.lognormal()) if i % 5 else None})
    return rows


def test_groups_and_summary_are_the_median_and_worst_of_the_finished_points(rng):
    rows = _rows(rng)
    g = groups({**PLOT, "y_scale": {"e": 10.0}}, rows, "e")
    for (f, m, r), vals in g.items():
        want = [10 * row["e"] if row["e"] is not None else np.nan for row in rows
                if row["status"] == "ok" and row["m"] == m and row["r"] == r]
        assert f is None and np.array_equal(vals, np.array(want), equal_nan=True)
    text = summary({**PLOT, "aggregate": "mean"}, rows)
    lines = [ln for ln in text.splitlines() if ln.startswith("| ") and ln[2].isdigit()]
    assert len(lines) == 4
    head = text.splitlines()[2]
    assert head == "| r | b | a |"  # hues in order of first appearance (point 0 failed)
    for ln in lines:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        r = float(cells[0])
        for m, cell in zip("ba", cells[1:]):
            group = [row["e"] for row in rows if row["status"] == "ok" and row["m"] == m
                     and row["r"] == r]
            vals = [v for v in group if v is not None]
            if not group:  # r and m never meet (m = a exactly for even r)
                assert cell == "" and (r in (0.0, 2.0)) == (m == "b")
            else:
                assert cell == f"{np.mean(vals):.4g} ({np.max(vals):.4g})"


def test_facet_table_has_a_column_per_facet_value():
    rows = [{"s": s, "r": r, "m": m, "e": 1.0 + k, "status": "ok"}
            for k, (s, r, m) in enumerate([("p", 0.25, "a"), ("p", 0.25, "b"), ("q", 0.5, "a")])]
    text = summary({**PLOT, "x": "r", "facet": "s", "x_format": "{:.0%}", "worst": False},
                   rows)
    assert "| s | r | a | b |" in text
    assert "| p | 25% | 1 | 2 |" in text and "| q | 50% | 3 |  |" in text


def test_csv_round_trips_floats_exactly_and_record_array_has_types(rng):
    rows = _rows(rng)
    text = csv_text(rows)
    back = list(csv.DictReader(io.StringIO(text)))
    assert list(back[0]) == ["point", "index", "r", "m", "status", "error", "e"]
    for row, b in zip(rows, back):
        assert (float(b["e"]) if b["e"] else None) == row["e"]  # repr: exact
    arr = as_records(rows)
    assert arr.dtype["index"] == np.int64 and arr.dtype["m"].kind == "U"
    assert np.isnan(arr["e"][0]) and arr["e"][1] == rows[1]["e"]


def test_sample_sweep_with_a_plot_dir(tmp_path, cli):
    path = write(tmp_path / "smp.yaml", f"""
        config: {ROOT / 'configs' / 'hs_sinusoid1.yaml'}
        set: {{stimulus.shape: [20, 24], figures: []}}
        sample:
          n: 3
          seed: 4
          keys: {{run.steps: {{low: 2, high: 6, integer: true}}}}
        plot: {{x: run.steps, y: [metrics.epe, steps], file: steps.png, dpi: 40}}
        """)
    docs = tmp_path / "docs"
    rc, out, err = cli("sweep", path, "--out", tmp_path / "out", "--plot-dir", docs,
                       "--workers", "1", "--no-progress")
    assert rc == 2 and "--plot-dir" in err and not (tmp_path / "out").exists()
    docs.mkdir()
    rc, out, err = cli("sweep", path, "--out", tmp_path / "out", "--plot-dir", docs,
                       "--workers", "1", "--no-progress")
    assert rc == 0, err
    rng = np.random.default_rng(4)
    steps = [int(rng.integers(2, 7)) for _ in range(3)]
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    assert [p["values"]["run.steps"] for p in data["points"]] == steps
    assert [p["metrics"]["steps"] for p in data["points"]] == steps
    assert (docs / "steps.md").read_text().endswith(
        (tmp_path / "out" / "summary.md").read_text())
    img = plt.imread(docs / "steps.png")
    assert img.shape == (160, 360, 4)  # two panels: 9 x 4 inches at 40 dpi


@pytest.mark.parametrize("bad,message", [
    ("plot: {x: run.steps, y: [a], file: p.svg}", "plot.file: expected a .png file name"),
    ("plot: {x: run.steps, y: [a, b], facet: config}", "'config' is not a swept key"),
])
def test_bad_plot_is_a_user_error(tmp_path, cli, bad, message):
    path = write(tmp_path / "p.yaml", f"config: {ROOT / 'configs' / 'hs_sinusoid1.yaml'}\n"
                 f"grid: {{run.steps: [1]}}\n{bad}\n")
    rc, out, err = cli("sweep", path, "--out", tmp_path / "out")
    assert rc == 2 and message in err and not (tmp_path / "out").exists()


def test_no_points_run_twice_when_the_folder_is_shared(tmp_path):
    """Two sweeps into one folder, one after the other: the second only reads."""
    path = write(tmp_path / "s.yaml", f"config: {ROOT / 'configs' / 'hs_sinusoid1.yaml'}\n"
                 "set: {stimulus.shape: [20, 24], run.steps: 2, figures: []}\n"
                 "seeds: [0, 1, 2]\n")
    a = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    b = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    assert (a["ran"], b["ran"], b["skipped"]) == (3, 0, 3)
    assert [r["_record"]["run_id"] for r in a["rows"]] == \
        [r["_record"]["run_id"] for r in b["rows"]]


def test_a_flag_metric_is_counted_as_one_and_zero():
    # count_ok (combined_count): the mean over the points is the share of scenes counted
    # right, as a number, not NaN
    from netsim.sweep.results import _agg, groups

    plot = {"x": "n", "hue": None, "facet": None}
    rows = [{"n": 1, "ok": v, "status": "ok"} for v in (True, True, False, True)]
    vals = groups(plot, rows, "ok")[(None, None, 1)]
    assert vals.tolist() == [1.0, 1.0, 0.0, 1.0]
    assert _agg(vals, "mean") == 0.75


@pytest.mark.parametrize("values, integer_ticks", [([1, 2, 3], True), ([0.5, 1.0, 2.5], False)])
def test_a_count_on_x_has_only_whole_ticks(tmp_path, monkeypatch, values, integer_ticks):
    """x values that are all whole numbers (bodies in a scene) get no tick between two of
    them; fractional x values keep matplotlib's ticks."""
    from netsim.sweep import results

    figures = []
    monkeypatch.setattr(results.atomic, "save_figure",
                        lambda fig, path, dpi=100: figures.append(fig))
    monkeypatch.setattr(plt, "close", lambda fig: None)
    rows = [{"r": v, "e": float(v), "status": "ok"} for v in values]
    plot = {**PLOT, "hue": None, "log_y": False, "x_scale": 1.0, "dpi": 50}
    results.plot_figure(plot, rows, tmp_path / "p.png")
    ax = figures[0].axes[0]
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    assert all(float(t).is_integer() for t in ticks) == integer_ticks
    plt.close("all")
