"""The :class:`ImageSequence` every stimulus generator returns."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from netsim.errors import NetsimError
from netsim.stimuli._checks import shape_message


def _as_float_array(value: Any, key: str) -> np.ndarray:
    # asarray: no copy when the caller already hands us float64, so inputs are shared, not
    # duplicated; they are never written to.
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise NetsimError(f"key '{key}' is not a numeric array ({exc})", key=key) from None


@dataclass(frozen=True, eq=False)
class ImageSequence:
    """A motion stimulus: frames plus whatever ground truth is known.

    Images are ``(T, H, W)`` float64 with row index = y (down) and column index = x
    (right); pixel centres sit at integer coordinates.  ``flow[t, y, x] = (u, v)`` is the
    displacement, in pixels, of the point at pixel ``(x, y)`` of frame ``t`` into frame
    ``t + 1`` (forward flow; ``u`` along x/columns, ``v`` along y/rows).

    The arrays are converted to float64 (without a copy when they already are) and the
    whole object is checked by :meth:`validate` on construction.  ``eq=False``: two
    sequences compare by identity, because element-wise array equality has no single
    truth value.

    Parameters
    ----------
    frames : ndarray, shape (T, H, W)
        Intensities, T >= 2.
    flow : ndarray, shape (T-1, H, W, 2), optional
        True forward flow, ``[..., 0] = u``, ``[..., 1] = v``.
    depth : ndarray, shape (T, H, W), optional
        True depth along the optical axis (same units as ``focal_length``'s world).
    focal_length : float, optional
        Focal length in pixels, when depth is meaningful.
    name : str
        Short identifier, e.g. ``"sinusoid1"``.
    meta : dict
        The parameters that made the sequence.

    Examples
    --------
    >>> seq = ImageSequence(np.zeros((2, 4, 5)), flow=np.zeros((1, 4, 5, 2)), name="blank")
    >>> seq.n_frames, seq.shape
    (2, (4, 5))
    """

    frames: np.ndarray
    flow: np.ndarray | None = None
    depth: np.ndarray | None = None
    focal_length: float | None = None
    name: str = ""
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        # frozen=True forbids normal assignment; object.__setattr__ is the documented way
        # to normalise fields of a frozen dataclass during construction.
        if self.frames is not None:
            object.__setattr__(self, "frames", _as_float_array(self.frames, "frames"))
        elif self.flow is None:
            raise NetsimError("an image sequence needs frames (T, H, W), or at least flow "
                              "(T-1, H, W, 2) for a network that reads flow", key="frames")
        for key in ("flow", "depth"):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, _as_float_array(value, key))
        if self.depth is not None and self.depth.ndim == 2:  # a static depth map
            t = self.n_frames if self.frames is not None or self.flow is None \
                else self.flow.shape[0] + 1
            object.__setattr__(self, "depth", np.broadcast_to(self.depth, (t, *self.depth.shape)))
        if self.focal_length is not None:
            focal = np.asarray(self.focal_length)
            if focal.shape != () or not np.issubdtype(focal.dtype, np.number):
                raise NetsimError(
                    f"key 'focal_length' must be a scalar number, got {self.focal_length!r}",
                    key="focal_length",
                )
            object.__setattr__(self, "focal_length", float(focal))
        self.validate()

    @property
    def n_frames(self) -> int:
        """Number of frames T (of the flow plus one, when there are no frames)."""
        if self.frames is None:
            return self.flow.shape[0] + 1 if self.flow.ndim == 4 else 0
        return self.frames.shape[0]

    @property
    def shape(self) -> tuple[int, int]:
        """Image shape ``(H, W)``."""
        if self.frames is None:
            return self.flow.shape[1], self.flow.shape[2]
        return self.frames.shape[1], self.frames.shape[2]

    def validate(self) -> None:
        """Check shapes and finiteness; raise NetsimError naming the offending key.

        Raises
        ------
        NetsimError
            ``key`` is the field name; the message gives the shape found and expected.

        Examples
        --------
        >>> ImageSequence(np.zeros((2, 3, 3)), flow=np.zeros((2, 3, 3, 2)))
        Traceback (most recent call last):
        ...
        netsim.errors.NetsimError: flow: key 'flow' has shape (2, 3, 3, 2) but expected \
(T-1, H, W, 2) = (1, 3, 3, 2)
        """
        frames = self.frames
        if frames is None:
            if self.flow.ndim != 4 or self.flow.shape[-1] != 2 or self.flow.shape[0] < 1:
                raise NetsimError(shape_message("flow", self.flow.shape,
                                                "(T-1, H, W, 2) with T >= 2"), key="flow")
            t, h, w = self.flow.shape[0] + 1, *self.flow.shape[1:3]
        else:
            if frames.ndim != 3 or frames.shape[0] < 2:
                raise NetsimError(
                    shape_message("frames", frames.shape, "(T, H, W) with T >= 2"),
                    key="frames")
            t, h, w = frames.shape
        expected = {"flow": (t - 1, h, w, 2), "depth": (t, h, w)}
        patterns = {"flow": "(T-1, H, W, 2)", "depth": "(T, H, W) or (H, W)"}
        for key in ("frames", "flow", "depth"):
            value = getattr(self, key)
            if value is None:
                continue
            if key != "frames" and value.shape != expected[key]:
                raise NetsimError(
                    shape_message(key, value.shape, patterns[key], expected[key]), key=key
                )
            # NaN in flow or depth means "not known there" (a hole in a disparity map):
            # no record and no vote there.  Frames, and infinities anywhere, must be finite.
            bad_values = ~np.isfinite(value) if key == "frames" else np.isinf(value)
            if bad_values.any():
                what = "non-finite values (NaN or inf)" if key == "frames" \
                    else "infinite values (NaN marks unknown values; inf is refused)"
                raise NetsimError(f"key '{key}' has {int(bad_values.sum())} {what}", key=key)
            if key != "frames" and np.isnan(value).all():
                raise NetsimError(f"key '{key}' is NaN (unknown) everywhere", key=key)
        if self.focal_length is not None and not (
            math.isfinite(self.focal_length) and self.focal_length > 0
        ):
            raise NetsimError(
                f"key 'focal_length' must be finite and > 0, got {self.focal_length!r}",
                key="focal_length",
            )
