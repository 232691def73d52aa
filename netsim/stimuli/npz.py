"""Reading and writing image sequences and 3-D tracks as ``.npz`` archives.

Image sequences: ``frames (T, H, W)`` (T >= 2; optional when the network reads flow),
``flow (T-1, H, W, 2)``, ``depth (T, H, W)`` or a static ``(H, W)``, and scalar
``focal_length``; NaN in flow or depth marks where they are unknown (a hole in a disparity
map: no vote there).  Tracks: ``positions (T, N, 3)``,
``velocities (T, N, 3)``, optional integer ``labels (N,)`` and scalar ``velocity_noise``
(the declared measurement noise of the velocities, a fraction of their RMS speed: the
stimulus quantity the rigid networks' votes carry).  Any other key is an error, so
that a misspelt ``dpeth`` is reported rather than silently ignored.  ``name`` and ``meta``
are not stored: a loaded object is named after the file's stem.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path

import numpy as np

from netsim import atomic
from netsim.errors import NetsimError, closest
from netsim.stimuli.sequence import ImageSequence
from netsim.stimuli.tracks import Tracks

SEQUENCE_KEYS = ("frames", "flow", "depth", "focal_length")
TRACK_KEYS = ("positions", "velocities", "labels", "velocity_noise")

PathLike = str | os.PathLike


def _read_npz(path: PathLike, allowed: tuple[str, ...], required: tuple[str, ...]) -> dict:
    """The arrays of an ``.npz`` file, checked against the allowed and required keys."""
    file = os.fspath(path)
    if not os.path.exists(file):
        raise NetsimError("file not found", file=file)
    if os.path.isdir(file):
        raise NetsimError("is a directory, expected an .npz file", file=file)
    # np.load would also accept .npy and (with allow_pickle) pickles; insist on the archive.
    if not zipfile.is_zipfile(file):
        raise NetsimError("not an .npz archive (expected a zip file from numpy.savez)", file=file)
    arrays = {}
    try:
        with np.load(file, allow_pickle=False) as data:
            for key in data.files:
                if key not in allowed:
                    raise NetsimError(
                        f"unknown key '{key}'{closest(key, allowed)}; allowed keys: "
                        + ", ".join(allowed),
                        file=file,
                        key=key,
                    )
            for key in required:
                if key not in data.files:
                    raise NetsimError(
                        f"missing required key '{key}'; the file has: "
                        + (", ".join(data.files) or "no arrays"),
                        file=file,
                        key=key,
                    )
            for key in data.files:
                try:
                    arrays[key] = data[key]
                except ValueError as exc:  # object arrays need pickle, which we refuse
                    raise NetsimError(
                        f"key '{key}' cannot be read: {exc}", file=file, key=key
                    ) from None
                if not isinstance(arrays[key], np.ndarray):  # a member without .npy header
                    raise NetsimError(
                        f"key '{key}' is not a numpy array (a corrupt member; expected a file "
                        "written by numpy.savez)", file=file, key=key)
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise NetsimError(f"cannot read the .npz archive: {exc}", file=file) from None
    for key, value in arrays.items():
        if value.dtype.kind not in "biuf":
            raise NetsimError(
                f"key '{key}' has dtype {value.dtype} but expected a real numeric array",
                file=file,
                key=key,
            )
    return arrays


def npz_declared_bytes(path: PathLike) -> dict[str, int]:
    """Bytes each member of an ``.npz`` archive declares in its ``.npy`` header, read
    without inflating the data (a zip bomb or a header claiming petabytes costs nothing).

    Members that are not ``.npy`` files, or whose header cannot be read, are left out
    (:func:`load_npz` reports them).

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "s.npz")
    >>> np.savez_compressed(path, frames=np.zeros((2, 100, 100)))
    >>> npz_declared_bytes(path), os.path.getsize(path) < 2_000
    ({'frames': 160000}, True)
    """
    import math

    out: dict[str, int] = {}
    file = os.fspath(path)
    try:
        with zipfile.ZipFile(file) as archive:
            for info in archive.infolist():
                if not info.filename.endswith(".npy"):
                    continue
                try:
                    with archive.open(info) as fh:
                        fmt = np.lib.format
                        version = fmt.read_magic(fh)
                        read = fmt.read_array_header_1_0 if version == (1, 0) else \
                            fmt.read_array_header_2_0
                        shape, _, dtype = read(fh)
                except Exception:  # noqa: BLE001 - any damage: load_npz names it
                    continue
                out[info.filename.removesuffix(".npy")] = \
                    math.prod(int(n) for n in shape) * dtype.itemsize
    except (zipfile.BadZipFile, OSError):
        pass
    return out


def load_image_sequence(path: PathLike) -> ImageSequence:
    """Read an :class:`ImageSequence` from an ``.npz`` file.

    Parameters
    ----------
    path : str or path-like
        The archive; see the module docstring for its keys.

    Returns
    -------
    ImageSequence
        Named after the file's stem; ``meta = {"path": path}``.

    Raises
    ------
    NetsimError
        With ``file=path`` and ``key`` the offending array: missing file, not an archive,
        missing ``frames``, unknown keys, wrong shapes, non-numeric or non-finite values.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "blank.npz")
    >>> np.savez(path, frames=np.zeros((2, 4, 4)))
    >>> load_image_sequence(path).frames.shape
    (2, 4, 4)
    """
    file = os.fspath(path)
    arrays = _read_npz(file, SEQUENCE_KEYS, ())
    if "frames" not in arrays and "flow" not in arrays:
        raise NetsimError("missing required key 'frames' (or 'flow', for a network that "
                          "reads flow); the file has: " + (", ".join(arrays) or "no arrays"),
                          file=file, key="frames")
    try:
        return ImageSequence(
            arrays.get("frames"),
            flow=arrays.get("flow"),
            depth=arrays.get("depth"),
            focal_length=arrays.get("focal_length"),
            name=Path(file).stem,
            meta={"path": file},
        )
    except NetsimError as exc:
        raise exc.located(file=file) from None


def load_npz(path: PathLike) -> ImageSequence | Tracks:
    """An ``.npz`` file as the stimulus its keys describe: :class:`Tracks` when it holds
    ``positions`` or ``velocities`` (:func:`load_tracks`), else an
    :class:`ImageSequence` (:func:`load_image_sequence`).  This is ``stimulus: {kind:
    npz, path: ...}`` in a config.

    Examples
    --------
    >>> import tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> np.savez(os.path.join(folder, "t.npz"), positions=np.zeros((3, 2, 3)),
    ...          velocities=np.zeros((3, 2, 3)))
    >>> np.savez(os.path.join(folder, "s.npz"), frames=np.zeros((2, 4, 5)))
    >>> type(load_npz(os.path.join(folder, "t.npz"))).__name__
    'Tracks'
    >>> load_npz(os.path.join(folder, "s.npz")).frames.shape
    (2, 4, 5)
    """
    file = os.fspath(path)
    keys: set[str] = set()
    if os.path.isfile(file) and zipfile.is_zipfile(file):
        try:
            with zipfile.ZipFile(file) as archive:
                keys = {n.removesuffix(".npy") for n in archive.namelist()}
        except (zipfile.BadZipFile, OSError):
            pass  # load_image_sequence reports it
        tracks, sequence = keys & set(TRACK_KEYS), keys & set(SEQUENCE_KEYS)
        if tracks and sequence:
            raise NetsimError(
                f"mixes keys of 3-d flow tracks ({', '.join(sorted(tracks))}) and of an image "
                f"sequence ({', '.join(sorted(sequence))}); expected one kind", file=file)
        if not keys:
            raise NetsimError(
                "holds no arrays; expected frames (an image sequence) or positions and "
                "velocities (3-d flow tracks)", file=file)
        if tracks:
            return load_tracks(file)
    return load_image_sequence(file)


def load_tracks(path: PathLike) -> Tracks:
    """Read :class:`Tracks` from an ``.npz`` file with ``positions``, ``velocities``, ``labels``.

    Raises
    ------
    NetsimError
        With ``file=path`` and ``key`` the offending array, as :func:`load_image_sequence`.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "t.npz")
    >>> np.savez(path, positions=np.zeros((3, 2, 3)), velocities=np.zeros((3, 2, 3)))
    >>> load_tracks(path).n_points
    2
    """
    file = os.fspath(path)
    arrays = _read_npz(file, TRACK_KEYS, ("positions", "velocities"))
    noise = arrays.get("velocity_noise")
    if noise is not None and noise.shape != ():
        raise NetsimError(f"key 'velocity_noise' has shape {noise.shape}; expected a scalar "
                          "(numpy.savez(..., velocity_noise=0.01))", file=file,
                          key="velocity_noise")
    try:
        return Tracks(
            arrays["positions"],
            arrays["velocities"],
            labels=arrays.get("labels"),
            name=Path(file).stem,
            meta={"path": file},
            velocity_noise=0.0 if noise is None else float(noise),
        )
    except NetsimError as exc:
        raise exc.located(file=file) from None


def save_image_sequence(seq: ImageSequence, path: PathLike) -> None:
    """Write ``seq`` to ``path`` (used as given; no suffix added), atomically.

    Only ``frames`` and whichever of ``flow``, ``depth``, ``focal_length`` are set are
    stored; :func:`load_image_sequence` reads it back.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "s.npz")
    >>> save_image_sequence(ImageSequence(np.ones((2, 3, 3)), focal_length=100.0), path)
    >>> load_image_sequence(path).focal_length
    100.0
    """
    seq.validate()
    arrays = {} if seq.frames is None else {"frames": seq.frames}
    for key in ("flow", "depth", "focal_length"):
        value = getattr(seq, key)
        if value is not None:
            arrays[key] = np.asarray(value)
    atomic.save_npz(path, arrays)


def save_tracks(tracks: Tracks, path: PathLike) -> None:
    """Write ``tracks`` to ``path`` (used as given), atomically.

    Examples
    --------
    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "t.npz")
    >>> save_tracks(Tracks(np.zeros((1, 2, 3)), np.zeros((1, 2, 3)), labels=[0, -1]), path)
    >>> load_tracks(path).labels.tolist()
    [0, -1]
    """
    tracks.validate()
    arrays = {"positions": tracks.positions, "velocities": tracks.velocities}
    if tracks.labels is not None:
        arrays["labels"] = tracks.labels
    if tracks.velocity_noise:
        arrays["velocity_noise"] = np.float64(tracks.velocity_noise)
    atomic.save_npz(path, arrays)
