"""How the network's heavy loops are executed: the kernels, separate from the model.

As Brian2's code-generation targets, the choice of kernels changes how a step is
computed, never what it computes: every compiled kernel has a numpy reference that gives
the same numbers bit for bit (``tests/kernels/test_kernels.py``).

* ``numpy``: the reference, always available.
* ``numba``: compiled loops (``pip install 'netsim[fast]'``); today the constraint
  family's quantise-and-scatter (:mod:`netsim.kernels.scatter`), the fused Horn-Schunck
  relaxation (:mod:`netsim.kernels.relax`) and the velocity-difference pairs of the spin
  relation (:mod:`netsim.kernels.pairs`).
* ``auto`` (default): the environment variable ``NETSIM_KERNELS`` when it is set (e.g.
  to run a whole test suite on the reference path), else ``numba`` when it can be
  imported, else ``numpy``.

Choose them in a config (``run: {kernels: numpy}``), on the command line
(``--set run.kernels=numpy``) or in Python (``netsim.builder.builder.build(spec,
kernels="numpy")``).

Examples
--------
>>> from netsim.kernels import resolve
>>> resolve("numpy")
'numpy'
>>> resolve("auto") in ("numpy", "numba")
True
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import threading
from collections.abc import Iterator
from functools import lru_cache

from netsim.errors import NetsimError

KERNELS = ("auto", "numpy", "numba")


@lru_cache(maxsize=1)
def numba_available() -> bool:
    """Whether numba can be imported (the ``fast`` extra)."""
    try:
        import numba  # noqa: F401
    except Exception:  # noqa: BLE001 - a broken numba install is treated as absent
        return False
    return True


def resolve(kernels: str) -> str:
    """The kernels to use for the choice ``kernels`` (``auto``, ``numpy`` or ``numba``).

    Raises :class:`~netsim.errors.NetsimError` for an unknown name, or for ``numba``
    when numba is not installed.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> from netsim.kernels import resolve
    >>> resolve("numpy")
    'numpy'
    >>> with mock.patch.dict(os.environ, {"NETSIM_KERNELS": "numpy"}):
    ...     print(resolve("auto"))  # auto follows $NETSIM_KERNELS when it is set
    numpy
    >>> resolve("cuda")
    Traceback (most recent call last):
        ...
    netsim.errors.NetsimError: run.kernels: unknown kernels 'cuda'; expected one of ...
    """
    if kernels not in KERNELS:
        raise NetsimError(f"unknown kernels '{kernels}'; expected one of "
                          f"{', '.join(KERNELS)}", key="run.kernels")
    if kernels == "auto":
        env = os.environ.get("NETSIM_KERNELS", "").strip()
        if env:
            if env not in KERNELS:
                raise NetsimError(f"unknown kernels '{env}'; expected one of "
                                  f"{', '.join(KERNELS)}", key="NETSIM_KERNELS")
            if env != "auto":
                return resolve(env)
        return "numba" if numba_available() else "numpy"
    if kernels == "numba" and not numba_available():
        raise NetsimError("kernels 'numba' need numba, which is not installed; "
                          "pip install 'netsim[fast]' or use kernels: numpy",
                          key="run.kernels")
    return kernels


#: True while every thread is taken by work split at a higher level (the populations of
#: one step on several threads): the kernels inside then run on their caller's thread.
_TAKEN: contextvars.ContextVar = contextvars.ContextVar("netsim_threads_taken", default=False)


def threads() -> int:
    """How many threads the compiled kernels may use: ``$NETSIM_THREADS`` when set (1
    turns threading off), else the cores this process may run on; 1 inside
    :func:`threads_taken`.

    Threads split only work whose result does not depend on the split (votes that each
    add exactly 1, whose sums in float64 are exact in any order), so the numbers are the
    same for every thread count.

    Examples
    --------
    >>> import os
    >>> from unittest import mock
    >>> with mock.patch.dict(os.environ, {"NETSIM_THREADS": "1"}):
    ...     print(threads())
    1
    >>> threads() >= 1
    True
    """
    return 1 if _TAKEN.get() else _cores()


def _cores() -> int:
    """``$NETSIM_THREADS`` when set, else the cores this process may run on."""
    env = os.environ.get("NETSIM_THREADS", "").strip()
    if env:
        try:
            return max(1, int(env))
        except ValueError:
            raise NetsimError(f"NETSIM_THREADS must be a whole number, found '{env}'",
                              key="NETSIM_THREADS") from None
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def threads_taken() -> Iterator[None]:
    """Within this block (and in threads started with a copy of its context),
    :func:`threads` is 1: the caller has already put every core to work, and a kernel
    splitting its own work as well would only add threads that contend for them.

    Examples
    --------
    >>> with threads_taken():
    ...     print(threads())
    1
    """
    token = _TAKEN.set(True)
    try:
        yield
    finally:
        _TAKEN.reset(token)


#: The :class:`~netsim.kernels.board.Board` of the step whose populations are spread over
#: the threads (:func:`sharing`), on which a kernel posts parts that idle threads take.
_BOARD: contextvars.ContextVar = contextvars.ContextVar("netsim_board", default=None)


def current_board():
    """The :class:`~netsim.kernels.board.Board` of the running step (inside
    :func:`sharing`), else None.

    Examples
    --------
    >>> from netsim.kernels.board import Board
    >>> current_board() is None
    True
    >>> with sharing(Board()):
    ...     print(type(current_board()).__name__, threads())
    Board 1
    """
    return _BOARD.get()


def sharers() -> int:
    """How many threads may share one kernel's parts: :func:`threads`, or, inside
    :func:`sharing`, every core (the threads that run out of populations help).

    Examples
    --------
    >>> from netsim.kernels.board import Board
    >>> with sharing(Board()):
    ...     print(sharers() == _cores())
    True
    """
    return _cores() if _BOARD.get() is not None else threads()


@contextlib.contextmanager
def sharing(b) -> Iterator[None]:
    """Within this block (and in threads started with a copy of its context), every
    thread is taken (:func:`threads_taken`) and kernels post their parts on the board
    ``b`` for the threads that run out of work.

    Examples
    --------
    >>> from netsim.kernels.board import Board
    >>> b = Board()
    >>> with sharing(b):
    ...     print(current_board() is b, threads())
    True 1
    >>> current_board() is None
    True
    """
    token = _BOARD.set(b)
    try:
        with threads_taken():
            yield
    finally:
        _BOARD.reset(token)


def map_threads(fn, items) -> list:
    """``[fn(x) for x in items]``, the items taken in turn by this thread and, when
    :func:`threads` is more than 1, the pool's; the results in order, so the numbers are
    those of one after another.  It pays when ``fn`` releases the GIL (numpy on large
    arrays, the compiled kernels).  This thread never waits for a pool thread that has
    not started.

    Examples
    --------
    >>> map_threads(lambda x: x * x, [1, 2, 3, 4])
    [1, 4, 9, 16]
    """
    import itertools

    items = list(items)
    n = min(threads(), len(items))
    if n <= 1:
        return [fn(x) for x in items]
    out: list = [None] * len(items)
    nxt = itertools.count()  # next() of a count is atomic under the GIL

    def work() -> None:
        while (j := next(nxt)) < len(items):
            out[j] = fn(items[j])

    futures = [pool().submit(contextvars.copy_context().run, work) for _ in range(n - 1)]
    work()
    for f in futures:  # a thread that had not started when the items ran out took none
        if f.running() or f.done():
            f.result()
    return out


#: The kernels of the family whose relation is running (:func:`using`): ``numpy`` unless
#: a family compiled with ``numba`` set it.
_ACTIVE: contextvars.ContextVar = contextvars.ContextVar("netsim_kernels", default="numpy")


def active() -> str:
    """The kernels (``numpy`` or ``numba``) of the link family whose relation is running:
    a relation with a compiled twin of a loop of its own asks this (the numpy path stays
    the reference; the twin gives its bits).  ``numpy`` outside :func:`using`.

    Examples
    --------
    >>> active()
    'numpy'
    >>> with using("numba"):
    ...     print(active())
    numba
    """
    return _ACTIVE.get()


@contextlib.contextmanager
def using(kernels: str) -> Iterator[None]:
    """Within this block (and in threads started with a copy of its context),
    :func:`active` is ``kernels``: set by a family around its relation's call.

    Examples
    --------
    >>> with using("numba"):
    ...     with using("numpy"):
    ...         print(active())
    ...     print(active())
    numpy
    numba
    >>> active()
    'numpy'
    """
    token = _ACTIVE.set(kernels)
    try:
        yield
    finally:
        _ACTIVE.reset(token)


_POOL: list = []  # (workers, ThreadPoolExecutor), created on first use
_POOL_LOCK = threading.Lock()


def pool():
    """The process's one pool of ``threads() - 1`` helper threads, shared by everything
    that splits work between threads (the populations of one step,
    :mod:`netsim.simulate.simulator`; a constraint family's votes,
    :mod:`netsim.builder.links.constraint`).

    One pool keeps the threads at one per core: a helper that finishes its populations
    takes the next queued task (part of another family's votes, say), and the thread that
    queued a task never waits for one that has not started (it does the work itself), so
    no task waits on a task behind it.

    Examples
    --------
    >>> pool() is pool(), pool().submit(sum, [1, 2]).result()
    (True, 3)
    """
    from concurrent.futures import ThreadPoolExecutor

    n = max(1, _cores() - 1)
    with _POOL_LOCK:
        if not _POOL or _POOL[0][0] != n:
            executor = ThreadPoolExecutor(max_workers=n, thread_name_prefix="netsim")
            _start_all(executor, n)
            _POOL[:] = [(n, executor)]
        return _POOL[0][1]


def _forget_pool() -> None:
    # A forked child has none of the parent's threads: its first pool() makes its own
    # (the parent's executor there would queue work no thread ever takes).
    global _POOL_LOCK
    _POOL.clear()
    _POOL_LOCK = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool)


def _start_all(executor, n: int) -> None:
    """Start all ``n`` threads of ``executor`` now, with Ctrl-C held back meanwhile.

    A ThreadPoolExecutor starts a thread inside ``submit`` when none is idle; a
    KeyboardInterrupt there can leave a started thread the executor never registered,
    which nothing wakes at exit and the interpreter then waits for forever.  Started here,
    all at once with SIGINT blocked in this thread (its threads inherit the mask, so the
    signal always goes to the main thread), no later ``submit`` starts one."""
    import signal

    blocking = threading.current_thread() is threading.main_thread() and \
        hasattr(signal, "pthread_sigmask")
    if blocking:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        gate = threading.Barrier(n + 1)
        started = [executor.submit(gate.wait) for _ in range(n)]
        gate.wait()  # every thread is up and waiting at the barrier
        for f in started:
            f.result()
    finally:
        if blocking:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)  # a held Ctrl-C is raised now


__all__ = ["KERNELS", "active", "numba_available", "pool", "resolve", "threads",
           "threads_taken", "using", "current_board", "sharers", "sharing", "map_threads"]
