"""Atomic .npz files: a run interrupted mid-write never leaves a torn file."""

from __future__ import annotations

import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from netsim.errors import NetsimError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _mkstemp(path: Path) -> tuple[int, str]:
    # mkstemp makes 0600 files; give them the mode a plain open() would.
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.fchmod(fd, 0o666 & ~_umask())
    return fd, tmp


def save(path, arrays: dict[str, np.ndarray]) -> None:
    """``numpy.savez`` to a temp file in the same folder, then ``os.replace``.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "state.npz"
    >>> save(path, {"u": np.arange(3.0), "n": np.array(7)})
    >>> with np.load(path) as z:
    ...     z["u"].tolist(), int(z["n"])
    ([0.0, 1.0, 2.0], 7)
    >>> [p.name for p in path.parent.iterdir()]  # no temp file left beside it
    ['state.npz']
    """
    path = Path(path)
    fd, tmp = _mkstemp(path)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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


def write_text_atomic(path, text: str) -> None:
    """Write ``text`` (UTF-8) to a temp file in the same folder, then ``os.replace``.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "result.json"
    >>> write_text_atomic(path, '{"steps": 3}')
    >>> write_text_atomic(path, '{"steps": 5}')  # replaces the whole file
    >>> path.read_text(encoding="utf-8"), [p.name for p in path.parent.iterdir()]
    ('{"steps": 5}', ['result.json'])
    """
    path = Path(path)
    fd, tmp = _mkstemp(path)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
