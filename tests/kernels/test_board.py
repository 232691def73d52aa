"""The work-sharing board (netsim.kernels.board) and map_threads: every part taken once,
the helpers' sums joining the poster's exactly, errors reaching the poster, the order of
results kept."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from netsim.kernels import map_threads, threads_taken
from netsim.kernels.board import Board, Job


def _parts_job(n_parts: int, size: int, seen: list, delay: float = 0.0) -> Job:
    rng = np.random.default_rng(n_parts)
    flat = rng.integers(0, size, (n_parts, 500))

    def run(acc, j):
        seen.append((j, threading.get_ident()))
        if delay:
            time.sleep(delay)
        np.add.at(acc, flat[j], 1.0)
        return flat[j].size

    return Job(run, n_parts, size), flat


@pytest.mark.parametrize("helpers", [0, 1, 3])
def test_every_part_is_taken_once_and_the_sums_are_the_serial_ones(helpers):
    board, seen = Board(), []
    job, flat = _parts_job(12, 64, seen, delay=0.002)
    done = threading.Event()
    threads = [threading.Thread(target=board.help_until, args=(done.is_set,))
               for _ in range(helpers)]
    for t in threads:
        t.start()
    target = np.zeros(64)
    count, extra = board.share(job, target)
    done.set()
    board.wake()
    for t in threads:
        t.join(5)
        assert not t.is_alive()
    assert sorted(j for j, _ in seen) == list(range(12))  # each part once
    assert count == flat.size
    total = target + sum(extra, np.zeros(64))
    assert np.array_equal(total, np.bincount(flat.ravel(), minlength=64).astype(float))
    if helpers:  # a helper waiting on the board took part (the parts sleep 2 ms each)
        assert len({tid for _, tid in seen}) > 1


def test_a_helper_error_is_raised_by_the_poster():
    board = Board()

    def run(acc, j):
        if threading.current_thread() is not threading.main_thread():
            raise ValueError("part failed")
        time.sleep(0.01)
        return 1

    done = threading.Event()
    helper = threading.Thread(target=board.help_until, args=(done.is_set,))
    helper.start()
    try:
        with pytest.raises(ValueError, match="part failed"):
            board.share(Job(run, 50, 4), np.zeros(4))
    finally:
        done.set()
        board.wake()
        helper.join(5)
    assert not helper.is_alive()


def test_a_closed_job_takes_no_helper():
    job = Job(lambda acc, j: 1, 3, 2)
    assert job.finish(np.zeros(2)) == (3, [])
    assert not job.open()
    job.help()  # nothing left: no accumulator is added
    assert job._done == []


def test_map_threads_keeps_the_order_and_the_values():
    items = [np.random.default_rng(i).standard_normal(200_000) for i in range(6)]
    serial = [np.sort(x) for x in items]
    got = map_threads(np.sort, items)
    assert all(np.array_equal(a, b) for a, b in zip(got, serial))
    with threads_taken():  # every thread taken: one after another, the same values
        assert all(np.array_equal(a, b) for a, b in zip(map_threads(np.sort, items), serial))


def test_map_threads_raises_the_items_error():
    def f(x):
        if x == 3:
            raise KeyError(x)
        return x

    with pytest.raises(KeyError):
        map_threads(f, range(6))
