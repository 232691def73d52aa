"""A local sweep's workers run each point straight into a temp folder beside its final
place, which is renamed into place: the run's files are written once, never read back,
pickled or written a second time; a point that failed keeps only its point.json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from _sweepfiles import sweep_file

import netsim.sweep.points as points
from netsim.sweep.runner import run_sweep


def _no_copy(monkeypatch):
    """Reading a run's files back (to send them as bytes) fails the sweep's points."""
    def refuse(folder):
        raise AssertionError(f"the run in {folder} was read back to be copied")

    monkeypatch.setattr(points, "_read_files", refuse)


@pytest.mark.parametrize("workers", [1, 2])
def test_local_points_are_renamed_into_place_not_copied(tmp_path, monkeypatch, workers):
    _no_copy(monkeypatch)  # the forked pool workers inherit the patch
    path = sweep_file(tmp_path, scales=(0.5, 1.0), seeds=(0, 1))
    res = run_sweep(path, tmp_path / "out", workers=workers, progress=False)
    assert (res["ran"], res["failed"]) == (4, 0), [r.get("error") for r in res["rows"]]
    folder = tmp_path / "out" / "points"
    assert sorted(p.name for p in folder.iterdir() if p.name.startswith(".")) == []
    for d in folder.iterdir():
        assert sorted(p.name for p in d.iterdir()) == [
            "checkpoint.npz", "config.resolved.yaml", "point.json", "probes.npz",
            "result.json"]
        rec = json.loads((d / "point.json").read_text())
        assert rec["status"] == "ok" and rec["metrics"]["steps"] == 3


def test_the_table_equals_a_run_whose_files_travel_as_bytes(tmp_path, monkeypatch):
    """The Dask path (files back as bytes, written by the driver) and the direct path give
    the same table and the same run files, byte for byte."""
    path = sweep_file(tmp_path, scales=(0.5, 2.0), seeds=(0, 3))
    run_sweep(path, tmp_path / "direct", workers=1, progress=False)
    real = points.execute
    monkeypatch.setattr(points, "execute", lambda task, into=None: real(task))  # as bytes
    run_sweep(path, tmp_path / "bytes", workers=1, progress=False)
    a, b = tmp_path / "direct", tmp_path / "bytes"
    assert (a / "results.csv").read_bytes() == (b / "results.csv").read_bytes()
    for d in (a / "points").iterdir():
        for f in ("result.json", "config.resolved.yaml", "probes.npz"):
            if f == "result.json":  # its run time differs
                ra = json.loads((d / f).read_text())
                rb = json.loads((b / "points" / d.name / f).read_text())
                ra.pop("seconds")
                rb.pop("seconds")
                assert ra == rb
            elif f == "config.resolved.yaml":  # its comment names the folder it ran in
                def body(p):
                    return [ln for ln in p.read_text().splitlines() if not ln.startswith("#")]

                assert body(d / f) == body(b / "points" / d.name / f)
            else:
                assert (d / f).read_bytes() == (b / "points" / d.name / f).read_bytes(), f


def test_a_failed_point_keeps_only_its_record(tmp_path, monkeypatch):
    _no_copy(monkeypatch)
    path = sweep_file(tmp_path, scales=(0.5, 1.0), seeds=(0,), fail_at=1.0)
    res = run_sweep(path, tmp_path / "out", workers=2, progress=False)
    assert (res["ran"], res["failed"]) == (2, 1)
    folder = tmp_path / "out" / "points"
    kinds = {}
    for d in folder.iterdir():
        rec = json.loads((d / "point.json").read_text())
        kinds[rec["status"]] = sorted(p.name for p in d.iterdir())
    assert kinds["error"] == ["point.json"]
    assert "probes.npz" in kinds["ok"]
    assert not [p for p in folder.iterdir() if p.name.startswith(".")]


def test_a_point_run_twice_is_kept_once_and_its_second_folder_removed(tmp_path):
    from netsim.sweep.runner import materialise

    out = tmp_path / "out"
    (out / "points").mkdir(parents=True)
    task = {"name": "0000-x", "index": 0, "values": {}}
    folders = []
    for run in ("a", "b"):
        tmp = out / "points" / f".tmp-0000-x-{run}"
        tmp.mkdir()
        (tmp / "result.json").write_text(run)
        folders.append(tmp)
        kept = materialise(out, task, {"record": {"status": "ok", "metrics": {}},
                                       "files": {}, "folder": str(tmp)}, run)
        assert kept == (run == "a")
    assert (out / "points" / "0000-x" / "result.json").read_text() == "a"
    assert not any(Path(f).exists() for f in folders)
