"""The stimulus quantities that axis ranges may name (:mod:`netsim.spec.quantities`).

Computed once per stimulus when its network is built, so a space declared as
``range: [-diagonal, diagonal]`` fits whatever image or tracks the user brings.
"""

from __future__ import annotations

import math

import numpy as np

from netsim.stimuli.sequence import ImageSequence
from netsim.stimuli.tracks import Tracks


def stimulus_quantities(stimulus: ImageSequence | Tracks | None,
                        retina: tuple[int, int] | None,
                        velocity_noise: float | None = None) -> dict[str, float | None]:
    """Every quantity of :data:`netsim.spec.quantities.QUANTITIES` this stimulus has
    (``None`` for those it lacks).  ``retina`` is the network's ``(H, W)``.

    Record speeds and distances ignore non-finite entries (a NaN track is no record).
    ``velocity_noise`` is the declared measurement noise (config
    ``measurement.velocity_noise``); ``None``: the stimulus's own declaration (a Tracks's
    ``velocity_noise``, from an npz archive's key), else 0.

    >>> stimulus_quantities(None, None)["velocity_noise"]
    0.0
    >>> stimulus_quantities(None, None, velocity_noise=0.01)["velocity_noise"]
    0.01

    Examples
    --------
    >>> seq = ImageSequence(np.zeros((2, 500, 741)), focal_length=3740.0)
    >>> q = stimulus_quantities(seq, (500, 741))
    >>> q["width"], q["height"], round(q["diagonal"], 1), q["focal_length"], q["n_frames"]
    (741.0, 500.0, 893.9, 3740.0, 2.0)
    >>> tr = Tracks(np.array([[[3.0, 4.0, 0.0]]]), np.array([[[0.0, 0.5, 0.0]]]))
    >>> q = stimulus_quantities(tr, (1, 1))
    >>> q["n_records"], q["speed_max"], q["distance_max"]
    (1.0, 0.5, 5.0)
    """
    q: dict[str, float | None] = {name: None for name in (
        "width", "height", "diagonal", "focal_length", "n_frames", "n_records", "speed_max",
        "distance_max")}
    if velocity_noise is None:
        velocity_noise = getattr(stimulus, "velocity_noise", None)
    q["velocity_noise"] = float(velocity_noise or 0.0)
    if retina is not None:
        h, w = retina
        q.update(width=float(w), height=float(h), diagonal=math.hypot(w, h))
    if isinstance(stimulus, ImageSequence):
        q["n_frames"] = float(stimulus.n_frames)
        if stimulus.focal_length is not None:
            q["focal_length"] = float(stimulus.focal_length)
    elif isinstance(stimulus, Tracks):
        q["n_frames"] = float(stimulus.n_frames)
        q["n_records"] = float(stimulus.n_points)
        q["speed_max"] = _nanmax(np.linalg.norm(stimulus.velocities, axis=-1))
        q["distance_max"] = _nanmax(np.linalg.norm(stimulus.positions, axis=-1))
    return q


def _nanmax(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else None
