"""Random rigid motions: for the experiment tests (random_motion, overrides) and the rigid
maths tests (MOTIONS, unit_vector): axes, magnitudes, positions, speeds."""

from __future__ import annotations

import numpy as np


def random_motion(seed: int) -> dict:
    """A motion the experiments' bins cover: axis uniform on the sphere, |Omega| in
    [0.03, 0.09] rad/frame, v_b components in [-0.04, 0.04] per frame, the body's centre
    2.5-3.5 focal lengths in front of the retina and up to 0.5 off the optical axis."""
    rng = np.random.default_rng(1000 + seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    omega = axis * rng.uniform(0.03, 0.09)
    v_b = rng.uniform(-0.04, 0.04, 3)
    centre = [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.5, -2.5)]
    return {"angular_velocity": omega.tolist(), "v_b": v_b.tolist(), "centre": centre,
            "rng": int(seed)}


def overrides(motion: dict) -> list[str]:
    """``--set`` strings putting ``motion`` into an experiment config's stimulus."""
    return [f"stimulus.{k}={v}" for k, v in motion.items()]


def unit_vector(rng: np.random.Generator) -> np.ndarray:
    """A direction uniform on the sphere."""
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _maths_motion(rng: np.random.Generator) -> dict:
    """Random axis (uniform on the sphere), magnitude, translation, position, description."""
    return {
        "angular_velocity": tuple(unit_vector(rng) * rng.uniform(0.02, 0.3)),
        "v_b": tuple(rng.normal(size=3) * 0.05),
        "centre": (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-6, -2)),
        "x_b": str(rng.choice(["viewer", "centre"])),
        "size": float(rng.uniform(0.3, 1.5)),
    }


# Twenty motions for the rigid maths tests (tests/rigid/): wider than random_motion's range
# (|Omega| up to 0.3 rad/frame, the origin at the viewer or the body's centre).
MOTIONS = [_maths_motion(np.random.default_rng(1000 + k)) for k in range(20)]
