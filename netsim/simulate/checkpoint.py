"""Checkpoint files: written atomically (:mod:`netsim.atomic`), read back whole."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from netsim import atomic
from netsim.errors import NetsimError


def save(path, arrays: dict[str, np.ndarray]) -> None:
    """Write a checkpoint's arrays atomically (:func:`netsim.atomic.save_npz`).

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "state.npz"
    >>> save(path, {"u": np.arange(3.0), "n": np.array(7)})
    >>> with np.load(path) as z:
    ...     z["u"].tolist(), int(z["n"])
    ([0.0, 1.0, 2.0], 7)
    """
    atomic.save_npz(path, arrays)


def load(path) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file, read into memory; a missing or unreadable file is a
    :class:`~netsim.errors.NetsimError` naming it.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> save(folder / "state.npz", {"u": np.arange(3.0)})
    >>> {k: v.tolist() for k, v in load(folder / "state.npz").items()}
    {'u': [0.0, 1.0, 2.0]}
    >>> load(folder / "missing.npz")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../missing.npz: checkpoint file not found; ...
    """
    path = Path(path)
    if not path.is_file():
        raise NetsimError("checkpoint file not found; expected a run directory holding "
                          "checkpoint.npz", file=str(path))
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise NetsimError(f"not a readable checkpoint: {exc}", file=str(path)) from None
