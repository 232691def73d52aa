"""Atomic file writes for every layer: a temp file beside the target, then ``os.replace``.

``os.replace`` within one folder is atomic, so a reader sees the old file or the new one,
never a torn file, even when the writer is killed mid-write.  Every temp file is named
``.NAME.<random>.tmp[SUFFIX]`` beside its target (:data:`TEMP_GLOB`), so a folder's stale temp
files can be recognised by name, and two writers never share one.

Examples
--------
>>> import tempfile
>>> path = Path(tempfile.mkdtemp()) / "result.json"
>>> write_text(path, '{"steps": 3}')
>>> path.read_text(encoding="utf-8"), [p.name for p in path.parent.iterdir()]
('{"steps": 3}', ['result.json'])
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from netsim.errors import NetsimError

#: What every temp file of this module looks like (``Path.glob`` pattern).
TEMP_GLOB = ".*.tmp*"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def replacing(path: str | os.PathLike, suffix: str = "") -> Iterator[Path]:
    """Yield a fresh temp path beside ``path``; on success it replaces ``path`` whole.

    The temp file has the mode a plain ``open()`` would give (``mkstemp`` makes 0600
    files).  ``suffix`` ends the temp name, for writers that choose a format by suffix
    (``matplotlib``'s ``savefig``).  On any exception, ``KeyboardInterrupt`` included, the
    temp file is removed and ``path`` is left as it was.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "plot.png"
    >>> with replacing(path, suffix=".png") as tmp:
    ...     _ = tmp.write_bytes(b"png bytes")
    >>> path.read_bytes(), sorted(p.name for p in path.parent.iterdir())
    (b'png bytes', ['plot.png'])
    """
    path = Path(path)
    if not path.parent.is_dir():
        raise NetsimError(f"folder {str(path.parent)!r} does not exist", file=str(path))
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=f".tmp{suffix}")
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        os.chmod(tmp_path, 0o666 & ~_umask())
        yield tmp_path
        os.replace(tmp_path, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "result.json"
    >>> write_text(path, '{"steps": 3}')
    >>> write_text(path, '{"steps": 5}')  # replaces the whole file
    >>> path.read_text(encoding="utf-8"), [p.name for p in path.parent.iterdir()]
    ('{"steps": 5}', ['result.json'])
    """
    with replacing(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def save_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> None:
    """``numpy.savez`` to ``path`` (used as given; no suffix added) atomically.

    Examples
    --------
    >>> import tempfile
    >>> path = Path(tempfile.mkdtemp()) / "state.npz"
    >>> save_npz(path, {"u": np.arange(3.0), "n": np.array(7)})
    >>> with np.load(path) as z:
    ...     z["u"].tolist(), int(z["n"])
    ([0.0, 1.0, 2.0], 7)
    >>> [p.name for p in path.parent.iterdir()]  # no temp file left beside it
    ['state.npz']
    """
    with replacing(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)


def save_figure(fig, path: str | os.PathLike, **kwargs) -> Path:
    """``fig.savefig(path, **kwargs)`` atomically; the format follows ``path``'s suffix.

    Examples
    --------
    >>> import tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> path = save_figure(fig, Path(tempfile.mkdtemp()) / "a.png", dpi=50)
    >>> plt.close(fig)
    >>> path.read_bytes()[:4], [p.name for p in path.parent.iterdir()]
    (b'\\x89PNG', ['a.png'])
    """
    path = Path(path)
    with replacing(path, suffix=path.suffix) as tmp:
        fig.savefig(tmp, **kwargs)
    return path
