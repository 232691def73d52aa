"""Work sharing within one step: parts of a kernel that idle threads may take.

When the populations of one step are spread over the threads
(:func:`netsim.simulate.simulator._evaluate`), every thread runs its populations' kernels
on its own (:func:`netsim.kernels.threads_taken`).  A step with fewer heavy populations
than a multiple of the threads then ends with threads idle while the last ones run: the
rigid network's three (|Omega|, v_Tk) spaces on two cores, say, are two rounds of work.
A :class:`Board` lets the thread running a kernel whose parts give the same numbers in
any split (votes of weight 1 into whole-number sums, :func:`netsim.builder.links.
constraint._shared`) post them, and a thread that has run out of populations take parts
until none is left: the last round is shared.

Each helper works into an accumulator of its own, which the poster adds to its result
once every helper that joined is done, so the sums are exact whoever takes which part.
The poster never waits for a helper that has not joined: it takes the parts itself.

Examples
--------
>>> import threading
>>> import numpy as np
>>> board = Board()
>>> job = Job(lambda acc, j: acc.__setitem__(j, 1.0) or 1, n_parts=4, size=4)
>>> finished = threading.Event()
>>> helper = threading.Thread(target=board.help_until, args=(finished.is_set,))
>>> helper.start()
>>> target = np.zeros(4)
>>> count, extra = board.share(job, target)
>>> finished.set(); board.wake(); helper.join()
>>> count, (target + sum(extra)).tolist()
(4, [1.0, 1.0, 1.0, 1.0])
"""

from __future__ import annotations

import itertools
import threading
from collections.abc import Callable

import numpy as np


class Job:
    """``run(accumulator, j)`` for the parts ``j`` of one kernel call, each returning its
    count; taken by the poster and by helpers, each part once."""

    def __init__(self, run: Callable[[np.ndarray, int], int], n_parts: int, size: int
                 ) -> None:
        self.run, self.n_parts, self.size = run, n_parts, size
        self._next = itertools.count()  # next() of a count is atomic under the GIL
        self._lock = threading.Condition()
        self._closed = False
        self._exhausted = False
        self._active = 0
        self._done: list[tuple[np.ndarray, int]] = []
        self._errors: list[BaseException] = []

    def _work(self, acc: np.ndarray, count: int = 0) -> int:
        while (j := next(self._next)) < self.n_parts:
            count += self.run(acc, j)
        self._exhausted = True
        return count

    def open(self) -> bool:
        """Whether a helper may still find a part to take."""
        return not (self._closed or self._exhausted)

    def help(self) -> None:
        """Take parts into an accumulator of this thread's own, unless the job is closed
        (its poster has taken the last part) or every part is taken."""
        with self._lock:
            if not self.open():
                return
            self._active += 1
        try:
            if (j := next(self._next)) >= self.n_parts:
                self._exhausted = True
                acc, count = None, 0
            else:
                acc = np.zeros(self.size, np.float64)
                count = self._work(acc, self.run(acc, j))
        except BaseException as exc:  # noqa: BLE001 - re-raised by the poster
            with self._lock:
                self._errors.append(exc)
                self._active -= 1
                self._lock.notify_all()
            return
        with self._lock:
            if acc is not None:
                self._done.append((acc, count))
            self._active -= 1
            self._lock.notify_all()

    def finish(self, target: np.ndarray) -> tuple[int, list[np.ndarray]]:
        """Take parts into ``target`` until none is left, then wait for the helpers that
        joined; ``(the count of every part, the helpers' accumulators)``."""
        count = self._work(target)
        with self._lock:
            self._closed = True
            while self._active:
                self._lock.wait()
        if self._errors:
            raise self._errors[0]
        return count + sum(c for _, c in self._done), [a for a, _ in self._done]


class Board:
    """The jobs posted during one step, and the threads waiting to help with them."""

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._jobs: list[Job] = []

    def share(self, job: Job, target: np.ndarray) -> tuple[int, list[np.ndarray]]:
        """Post ``job``, do it with whoever joins, withdraw it: :meth:`Job.finish`."""
        with self._cond:
            self._jobs.append(job)
            self._cond.notify_all()
        try:
            return job.finish(target)
        finally:
            with self._cond:
                self._jobs.remove(job)
                self._cond.notify_all()

    def help_until(self, finished: Callable[[], bool]) -> None:
        """Help with posted jobs that have parts left, oldest first, until ``finished()``
        (checked whenever :meth:`wake` is called or a job is posted or withdrawn)."""
        while True:
            with self._cond:
                while not finished() and not (jobs := [j for j in self._jobs if j.open()]):
                    self._cond.wait()
                if finished():
                    return
            jobs[0].help()

    def wake(self) -> None:
        """Have the waiting helpers look at ``finished()`` again."""
        with self._cond:
            self._cond.notify_all()
