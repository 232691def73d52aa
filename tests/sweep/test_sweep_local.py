"""Sweeps on the local pool: the table's numbers, restart, failing points, interruption."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from _sweepfiles import sweep_file
from conftest import NETSIM, ROOT

import netsim
from netsim.sweep.runner import run_sweep


def _csv(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _folders(out: Path) -> list[str]:
    return sorted(p.name for p in (out / "points").iterdir())


def test_pool_table_matches_a_serial_run_and_the_seeds(tmp_path):
    path = sweep_file(tmp_path)
    res = run_sweep(path, tmp_path / "pool", workers=2, progress=False)
    assert (res["ran"], res["skipped"], res["failed"], res["n_points"]) == (12, 0, 0, 12)
    serial = run_sweep(path, tmp_path / "serial", workers=1, progress=False)
    assert serial["ran"] == 12 and os.getpid() in {p["_record"]["pid"] for p in serial["rows"]}
    pool_csv = (tmp_path / "pool" / "results.csv").read_bytes()
    assert pool_csv == (tmp_path / "serial" / "results.csv").read_bytes()
    rows = _csv(tmp_path / "pool" / "results.csv")
    assert [int(r["index"]) for r in rows] == list(range(12))
    # Seeds innermost, the grid in file order; each point's noise is its own seeded draw.
    assert [(float(r["point.scale"]), int(r["seed"])) for r in rows] == \
        [(s, k) for s in (0.5, 1.0, 2.0) for k in range(4)]
    for r in rows:
        want = float(r["point.scale"]) * np.random.default_rng(int(r["seed"])).standard_normal()
        assert float(r["noise"]) == want
    # The Horn-Schunck metrics are netsim run's own for that config.
    ref = netsim.load(ROOT / "configs" / "hs_sinusoid1.yaml",
                      ["stimulus.shape=[20, 24]", "populations.flow.unit.lambda=0.5"])
    ref.step(3)
    from netsim.experiment import flow_metrics_for

    assert {float(r["metrics.epe"]) for r in rows} == {flow_metrics_for(ref)["epe"]}
    # One complete run folder per point, nothing else.
    assert len(_folders(tmp_path / "pool")) == 12
    for name in _folders(tmp_path / "pool"):
        files = sorted(p.name for p in (tmp_path / "pool" / "points" / name).iterdir())
        assert files == ["checkpoint.npz", "config.resolved.yaml", "point.json", "probes.npz",
                         "result.json"]
    data = json.loads((tmp_path / "pool" / "results.json").read_text())
    assert data["n_points"] == 12 and data["points"][5]["metrics"]["steps"] == 3
    assert len({p["pid"] for p in data["points"]}) >= 2  # two worker processes ran
    # The summary is the median (worst) over the four seeds of each scale.
    summary = (tmp_path / "pool" / "summary.md").read_text()
    for s in (0.5, 1.0, 2.0):
        vals = [float(r["noise"]) for r in rows if float(r["point.scale"]) == s]
        assert f"| {s:g} | {np.median(vals):.3g} ({max(vals):.3g}) |" in summary
    assert (tmp_path / "pool" / "plot.png").stat().st_size > 1000


def test_rerun_skips_finished_points_and_reruns_failed_ones(tmp_path):
    path = sweep_file(tmp_path, fail_at=2.0)
    first = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    assert (first["ran"], first["failed"]) == (12, 4)
    rows = {r["point"]: r for r in first["rows"]}
    failed = sorted(n for n, r in rows.items() if r["status"] == "error")
    assert len(failed) == 4 and all(rows[n]["point.scale"] == 2.0 for n in failed)
    assert all("RuntimeError: scale 2.0 is the failing one" in rows[n]["error"] for n in failed)
    rec = json.loads((tmp_path / "out" / "points" / failed[0] / "point.json").read_text())
    assert "Traceback" in rec["traceback"]
    stamps = {n: (tmp_path / "out" / "points" / n / "point.json").stat().st_mtime_ns
              for n in rows}
    again = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    assert (again["ran"], again["skipped"], again["failed"]) == (4, 8, 4)
    for n in rows:  # finished points untouched; the failed ones ran again
        changed = (tmp_path / "out" / "points" / n / "point.json").stat().st_mtime_ns != stamps[n]
        assert changed == (n in failed)
    assert len(_folders(tmp_path / "out")) == 12


def test_an_edited_sweep_into_the_same_out_is_refused_not_mixed(tmp_path, cli):
    # The folder names hash only the grid values: the fingerprint (the resolved config,
    # network included, and the point function) is what tells the old results apart.
    path = sweep_file(tmp_path, scales=(0.5, 1.0), seeds=(0, 1))
    out = tmp_path / "out"
    assert run_sweep(path, out, workers=1, progress=False)["ran"] == 4
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    text = path.read_text()
    # the plot is not what a point computes: the same points, skipped
    path.write_text(text.replace("worst: true", "worst: false"))
    assert run_sweep(path, out, workers=1, progress=False)["skipped"] == 4
    edited = text.replace("run.steps: 3", "run.steps: 4")
    assert edited != text
    path.write_text(edited)
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}
    rc, stdout, err = cli("sweep", path, "--out", out, "--workers", "1", "--no-progress")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "--out" in err and "4 finished point(s)" in err and "another config" in err
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()} == stamps
    # a new folder runs the edited sweep; its results are 4-step runs
    res = run_sweep(path, tmp_path / "out4", workers=1, progress=False)
    assert res["ran"] == 4 and {r["steps"] for r in res["rows"]} == {4}
    # folders from before fingerprints carry none: trusted, as before
    for f in (out / "points").glob("*/point.json"):
        rec = json.loads(f.read_text())
        rec.pop("fingerprint")
        f.write_text(json.dumps(rec))
    assert run_sweep(path, out, workers=1, progress=False)["skipped"] == 4


def test_interrupted_sweep_runs_only_the_unfinished_points(tmp_path):
    path = sweep_file(tmp_path, sleep=0.3)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    proc = subprocess.Popen([*NETSIM, "sweep", str(path), "--out", str(out), "--workers", "2",
                             "--no-progress"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline:
        done = [p for p in (out / "points").glob("[0-9]*")] if (out / "points").is_dir() else []
        if len(done) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 1, stderr
    assert "interrupted" in stdout
    before = {p.name: json.loads((p / "point.json").read_text())["run_id"]
              for p in (out / "points").glob("[0-9]*")}
    assert 3 <= len(before) < 12
    assert not list((out / "points").glob(".*"))  # no temp folder left behind
    rows = _csv(out / "results.csv")
    assert sum(r["status"] == "pending" for r in rows) == 12 - len(before)
    again = run_sweep(path, out, workers=2, progress=False)
    assert (again["ran"], again["skipped"], again["failed"]) == (12 - len(before), len(before), 0)
    after = {p.name: json.loads((p / "point.json").read_text())["run_id"]
             for p in (out / "points").glob("[0-9]*")}
    assert len(after) == 12
    assert all(after[n] == before[n] for n in before)  # finished points were not run again
    assert len({after[n] for n in after if n not in before}) == 1  # the rest: the rerun
    # The same table as a sweep that was never interrupted.
    full = run_sweep(path, tmp_path / "full", workers=2, progress=False)
    assert full["ran"] == 12
    assert (out / "results.csv").read_bytes() == (tmp_path / "full" / "results.csv").read_bytes()


def test_python_api_returns_dicts_or_a_record_array(tmp_path):
    path = sweep_file(tmp_path, scales=(1.0,), seeds=(0, 1))
    rows = netsim.sweep(path, tmp_path / "out", workers=1)
    assert [(r["seed"], r["status"]) for r in rows] == [(0, "ok"), (1, "ok")]
    assert isinstance(rows[0]["noise"], float)
    arr = netsim.sweep(path, tmp_path / "out", workers=1, as_array=True)
    assert arr["noise"].tolist() == [r["noise"] for r in rows]
    assert arr.dtype["seed"] == np.int64 and arr["status"].tolist() == ["ok", "ok"]
    code = ("import sys, netsim; from netsim.sweep import results, runner; "
            "print('pandas' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, timeout=60)
    assert proc.stdout.strip() == "False", proc.stderr


def test_ctrl_c_stops_a_serial_sweep_after_the_running_point(tmp_path):
    # The second point (seed 1) sends its own process SIGINT mid-sleep, once: a Ctrl-C that lands
    # inside a point, at the same place on any machine at any load.  (A timer thread raising
    # it once the first point was done missed the point under load, and a SIGINT that lands
    # in pytest-xdist's own code breaks the worker's bookkeeping.)
    path = sweep_file(tmp_path, sleep=0.4, scales=(1.0,), seeds=(0, 1, 2, 3, 4, 5),
                      ctrl_c_once=str(tmp_path / "interrupted"))
    done = []
    res = run_sweep(path, tmp_path / "out", workers=1, progress=False,
                    on_point=lambda d: done.append(d["record"]["status"]))
    assert done == ["ok", "interrupted"]
    assert res["interrupted"] and res["ran"] == 1
    assert [r["status"] for r in res["rows"]].count("ok") == res["ran"]
    assert len(list((tmp_path / "out" / "points").iterdir())) == res["ran"]
    again = run_sweep(path, tmp_path / "out", workers=1, progress=False)
    assert (again["ran"], again["skipped"]) == (6 - res["ran"], res["ran"])


def test_a_killed_pool_worker_loses_no_point_and_duplicates_none(tmp_path):
    marker = tmp_path / "crashed"
    path = sweep_file(tmp_path, crash_once=str(marker))  # point (1.0, seed 1) kills its worker
    res = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    assert marker.is_file()  # it did, once
    assert (res["ran"], res["failed"], res["n_points"]) == (12, 0, 12)
    assert len(_folders(tmp_path / "out")) == 12
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    crashed = next(p for p in data["points"] if p["values"] == {"point.scale": 1.0,
                                                                "populations.flow.unit.lambda": 0.5,
                                                                "seed": 1})
    assert crashed["status"] == "ok" and crashed["pid"] != int(marker.read_text())
    full = run_sweep(sweep_file(tmp_path / "ref"), tmp_path / "ref" / "out", workers=2,
                     progress=False)
    assert full["ran"] == 12
    assert (tmp_path / "out" / "results.csv").read_bytes() == \
        (tmp_path / "ref" / "out" / "results.csv").read_bytes()


@pytest.mark.parametrize("env, want", [(None, "1"), ("3", "3")])
def test_a_pool_worker_runs_its_points_on_one_thread_unless_told(env, want):
    # The pool has a process per core: a worker's units and kernels on more threads would
    # only contend for the cores (run.threads 0 and the kernels follow $NETSIM_THREADS).
    code = ("import signal; from netsim.sweep.runner import _ignore_sigint; "
            "from netsim.kernels import threads; _ignore_sigint(); "
            "print(threads(), signal.getsignal(signal.SIGINT) is signal.SIG_IGN)")
    environ = {k: v for k, v in os.environ.items() if k != "NETSIM_THREADS"}
    if env is not None:
        environ["NETSIM_THREADS"] = env
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT, env=environ, timeout=60)
    assert proc.stdout.split() == [want, "True"], proc.stderr
