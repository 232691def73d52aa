"""Checkpoint files: written atomically (:mod:`netsim.atomic`), read back whole."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Mapping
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


def load(path, expected: Mapping[str, tuple] | None = None) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file, read into memory; a missing or unreadable file is a
    :class:`~netsim.errors.NetsimError` naming it.

    ``expected`` maps member names to ``(shape, dtype kind)`` (a kind such as ``"f"`` or
    ``"b"``): each member present is checked against it from its ``.npy`` header, before
    any data is read, so a damaged or hostile file costs nothing.

    Examples
    --------
    >>> import tempfile
    >>> folder = Path(tempfile.mkdtemp())
    >>> save(folder / "state.npz", {"u": np.arange(3.0)})
    >>> {k: v.tolist() for k, v in load(folder / "state.npz").items()}
    {'u': [0.0, 1.0, 2.0]}
    >>> load(folder / "state.npz", {"u": ((4,), "f")})
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../state.npz: u: checkpoint member has shape (3,) and dtype \
float64, expected shape (4,) of kind 'f'...
    >>> load(folder / "missing.npz")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../missing.npz: checkpoint file not found; ...
    """
    path = Path(path)
    if not path.is_file():
        raise NetsimError("checkpoint file not found; expected a run directory holding "
                          "checkpoint.npz", file=str(path))
    if not zipfile.is_zipfile(path):
        raise NetsimError("not a readable checkpoint: not an .npz (zip) archive; it may be "
                          "truncated or damaged", file=str(path))
    if expected:
        _check_headers(path, expected)
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise NetsimError(f"not a readable checkpoint: {exc}", file=str(path)) from None


def _check_headers(path: Path, expected: Mapping[str, tuple]) -> None:
    fmt = np.lib.format
    try:
        with zipfile.ZipFile(path) as archive:
            for info in archive.infolist():
                key = info.filename.removesuffix(".npy")
                if key not in expected:
                    continue
                shape_want, kind = expected[key]
                try:
                    with archive.open(info) as fh:
                        version = fmt.read_magic(fh)
                        read = fmt.read_array_header_1_0 if version == (1, 0) else \
                            fmt.read_array_header_2_0
                        shape, _, dtype = read(fh)
                except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
                    raise NetsimError(f"checkpoint member cannot be read: {exc}",
                                      file=str(path), key=key) from None
                if tuple(shape) != tuple(shape_want) or dtype.kind not in kind:
                    raise NetsimError(
                        f"checkpoint member has shape {tuple(shape)} and dtype {dtype}, "
                        f"expected shape {tuple(shape_want)} of kind {kind!r} (a damaged "
                        f"checkpoint, or one of another network)", file=str(path), key=key)
    except (zipfile.BadZipFile, OSError) as exc:
        raise NetsimError(f"not a readable checkpoint: {exc}", file=str(path)) from None


_META = {"n_steps": int, "frame": int, "seed": int, "rng": dict, "changed": list,
         "network": str}


def read_meta(arrays: Mapping[str, np.ndarray], path, populations) -> dict:
    """The ``meta`` record of a checkpoint, checked: JSON with whole ``n_steps >= 0``,
    ``frame >= 0``, ``seed``, the generator's ``rng`` state, and ``changed`` / ``dirty``
    naming only ``populations``.

    Examples
    --------
    >>> meta = {"n_steps": 3, "frame": 0, "seed": 1, "rng": {}, "changed": ["a"],
    ...         "dirty": [], "network": "n"}
    >>> read_meta({"meta": np.array(json.dumps(meta))}, "ck.npz", ["a"])["n_steps"]
    3
    >>> read_meta({"meta": np.array("{oops")}, "ck.npz", ["a"])
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: ck.npz: meta: checkpoint record is not JSON: ...
    """
    file = str(path)
    if "meta" not in arrays:
        raise NetsimError("checkpoint record missing (not a checkpoint netsim wrote, or "
                          "damaged)", file=file, key="meta")
    m = arrays["meta"]
    if m.dtype.kind != "U" or m.shape != ():
        raise NetsimError(f"checkpoint record has dtype {m.dtype} and shape {m.shape}; "
                          "expected one string", file=file, key="meta")
    try:
        meta = json.loads(str(m))
    except ValueError as exc:
        raise NetsimError(f"checkpoint record is not JSON: {exc}", file=file,
                          key="meta") from None
    if not isinstance(meta, dict):
        raise NetsimError("checkpoint record is not a mapping", file=file, key="meta")
    for k, t in _META.items():
        v = meta.get(k)
        if not isinstance(v, t) or isinstance(v, bool):
            raise NetsimError(f"checkpoint record lacks '{k}' or it is not "
                              f"{'a whole number' if t is int else t.__name__}; found "
                              f"{v!r:.40}", file=file, key="meta")
    for k in ("n_steps", "frame"):
        if meta[k] < 0:
            raise NetsimError(f"checkpoint record has {k} = {meta[k]}; expected >= 0",
                              file=file, key="meta")
    for k in ("changed", "dirty"):
        bad = [p for p in meta.get(k, []) if p not in populations]
        if not isinstance(meta.get(k, []), list) or bad:
            raise NetsimError(f"checkpoint record's {k} names unknown populations {bad}",
                              file=file, key="meta")
    return meta
