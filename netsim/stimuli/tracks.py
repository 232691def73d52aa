"""The :class:`Tracks` container for 3-D flow tracks (points with positions and velocities)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from netsim.errors import NetsimError
from netsim.stimuli._checks import shape_message


def _as_array(value: Any, key: str, dtype: type) -> np.ndarray:
    try:
        return np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise NetsimError(f"key '{key}' is not a numeric array ({exc})", key=key) from None


@dataclass(frozen=True, eq=False)
class Tracks:
    """``N`` tracked 3-D points over ``T`` frames, optionally labelled by object.

    Parameters
    ----------
    positions : ndarray, shape (T, N, 3)
        Point ``n``'s ``(X, Y, Z)`` at frame ``t``, in world units.
    velocities : ndarray, shape (T, N, 3)
        Its velocity at frame ``t``, world units per frame.
    labels : ndarray of int, shape (N,), optional
        Object index per point, ``-1`` = noise / no object.
    name : str
        Short identifier.
    meta : dict
        Free-form provenance.
    velocity_noise : float
        The declared measurement noise of the velocities: the per-component Gaussian
        standard deviation as a fraction of the records' RMS speed (0: exact).  The
        stimulus quantity ``velocity_noise`` (docs/your-data.md) unless the config's
        ``measurement.velocity_noise`` says otherwise.

    Arrays become float64 (labels int64) without a copy when they already are, and are
    checked by :meth:`validate` on construction.

    Examples
    --------
    >>> tr = Tracks(np.zeros((2, 5, 3)), np.ones((2, 5, 3)), labels=[0, 0, 1, 1, -1])
    >>> tr.n_frames, tr.n_points, tr.labels.tolist()
    (2, 5, [0, 0, 1, 1, -1])
    """

    positions: np.ndarray
    velocities: np.ndarray
    labels: np.ndarray | None = None
    name: str = ""
    meta: dict = field(default_factory=dict)
    velocity_noise: float = 0.0

    def __post_init__(self) -> None:
        # frozen dataclass: object.__setattr__ is the sanctioned way to normalise fields.
        object.__setattr__(self, "positions", _as_array(self.positions, "positions", np.float64))
        object.__setattr__(self, "velocities", _as_array(self.velocities, "velocities", np.float64))
        if self.labels is not None:
            labels = np.asarray(self.labels)
            # Reject floats instead of truncating them: 0.5 as a label is a data error.
            if labels.size and labels.dtype.kind not in "iu":
                raise NetsimError(
                    f"key 'labels' has dtype {labels.dtype} but expected an integer array",
                    key="labels",
                )
            object.__setattr__(self, "labels", labels.astype(np.int64, copy=False))
        self.validate()

    @property
    def n_frames(self) -> int:
        """Number of frames T."""
        return self.positions.shape[0]

    @property
    def n_points(self) -> int:
        """Number of points N."""
        return self.positions.shape[1]

    def validate(self) -> None:
        """Check shapes, finiteness and labels; raise NetsimError naming the key.

        Examples
        --------
        >>> Tracks(np.zeros((2, 5, 3)), np.zeros((2, 4, 3)))
        Traceback (most recent call last):
        ...
        netsim.errors.NetsimError: velocities: key 'velocities' has shape (2, 4, 3) but \
expected (T, N, 3) = (2, 5, 3)
        """
        pos = self.positions
        if pos.ndim != 3 or pos.shape[2] != 3 or pos.shape[0] < 1 or pos.shape[1] < 1:
            raise NetsimError(
                shape_message("positions", pos.shape, "(T, N, 3) with T, N >= 1"),
                key="positions",
            )
        if self.velocities.shape != pos.shape:
            raise NetsimError(
                shape_message("velocities", self.velocities.shape, "(T, N, 3)", pos.shape),
                key="velocities",
            )
        for key in ("positions", "velocities"):
            value = getattr(self, key)
            if not np.isfinite(value).all():
                bad = int(value.size - np.count_nonzero(np.isfinite(value)))
                raise NetsimError(f"key '{key}' has {bad} non-finite values (NaN or inf)", key=key)
        noise = self.velocity_noise
        if isinstance(noise, bool) or not isinstance(noise, (int, float, np.number)) \
                or not np.isfinite(noise) or noise < 0:
            raise NetsimError(f"key 'velocity_noise' is {noise!r}; expected a finite number "
                              ">= 0 (a fraction of the records' RMS speed)",
                              key="velocity_noise")
        if self.labels is not None:
            if self.labels.shape != (pos.shape[1],):
                raise NetsimError(
                    shape_message("labels", self.labels.shape, "(N,)", (pos.shape[1],)),
                    key="labels",
                )
            if (self.labels < -1).any():
                raise NetsimError(
                    f"key 'labels' has values < -1 (min {int(self.labels.min())}); "
                    "expected object indices >= 0, or -1 for noise",
                    key="labels",
                )
