"""How the network's heavy loops are executed: the kernels, separate from the model.

As Brian2's code-generation targets, the choice of kernels changes how a step is
computed, never what it computes: every compiled kernel has a numpy reference that gives
the same numbers bit for bit (``tests/kernels/test_kernels.py``).

* ``numpy``: the reference, always available.
* ``numba``: compiled loops (``pip install 'netsim[fast]'``); today the constraint
  family's quantise-and-scatter (:mod:`netsim.kernels.scatter`).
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

import os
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


def threads() -> int:
    """How many threads the compiled kernels may use: ``$NETSIM_THREADS`` when set (1
    turns threading off), else the cores this process may run on.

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


__all__ = ["KERNELS", "numba_available", "resolve", "threads"]
