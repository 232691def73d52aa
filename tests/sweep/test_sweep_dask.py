"""Sweeps on a 2-worker Dask LocalCluster: the local pool's table, and a worker killed with
its point in flight."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import pytest
from _sweepfiles import sweep_file

from netsim.sweep.runner import run_sweep

distributed = pytest.importorskip("distributed")


def test_local_cluster_gives_the_pools_results_csv(tmp_path):
    path = sweep_file(tmp_path)  # 12 points, seeded metrics
    pool = run_sweep(path, tmp_path / "pool", workers=2, progress=False)
    dask = run_sweep(path, tmp_path / "dask", workers=2, scheduler="dask", progress=False)
    assert pool["ran"] == dask["ran"] == 12 and dask["failed"] == 0
    text = (tmp_path / "dask" / "results.csv").read_text()
    assert text == (tmp_path / "pool" / "results.csv").read_text()
    assert len(text.splitlines()) == 13
    data = json.loads((tmp_path / "dask" / "results.json").read_text())
    assert len({p["pid"] for p in data["points"]}) == 2  # both workers ran points
    assert os.getpid() not in {p["pid"] for p in data["points"]}


@pytest.fixture
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, scheduler_port=0) as c:
        yield c


def test_killed_worker_loses_no_point_and_duplicates_none(tmp_path, cluster):
    from distributed import Client

    path = sweep_file(tmp_path, sleep=1.0, scales=(0.5, 1.0, 2.0), seeds=(0, 1))  # 6 points
    killed: dict = {}

    def kill_one_in_flight():
        with Client(cluster.scheduler_address, timeout="20s") as c:
            deadline = time.time() + 60
            while time.time() < deadline:
                busy = {w: keys for w, keys in c.processing().items() if keys}
                if busy:
                    worker, keys = next(iter(busy.items()))
                    time.sleep(0.3)  # well inside the point's 1 s sleep
                    pid = c.run(os.getpid, workers=[worker])[worker]
                    killed.update(pid=pid, keys=list(keys))
                    os.kill(pid, signal.SIGKILL)
                    return
                time.sleep(0.02)

    killer = threading.Thread(target=kill_one_in_flight)
    killer.start()
    res = run_sweep(path, tmp_path / "out", scheduler="dask", address=cluster.scheduler_address,
                    progress=False)
    killer.join(timeout=60)
    assert killed, "no point was ever in flight"
    assert (res["ran"], res["failed"], res["n_points"]) == (6, 0, 6)
    folders = sorted(p.name for p in (tmp_path / "out" / "points").iterdir())
    assert len(folders) == 6 and not [f for f in folders if f.startswith(".")]
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    names = [p["point"] for p in data["points"]]
    assert sorted(names) == folders and all(p["status"] == "ok" for p in data["points"])
    # The killed worker finished none of its in-flight points: they were run again elsewhere.
    in_flight = {k.rsplit("-", 2)[-2] + "-" + k.rsplit("-", 1)[-1] for k in killed["keys"]}
    assert in_flight <= set(names)
    for p in data["points"]:
        if p["point"] in in_flight:
            assert p["pid"] != killed["pid"]
    # Same numbers as a sweep nobody interrupted.
    run_sweep(path, tmp_path / "ref", workers=2, progress=False)
    assert (tmp_path / "out" / "results.csv").read_text() == \
        (tmp_path / "ref" / "results.csv").read_text()
