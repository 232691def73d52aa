"""3-d flow tracks of several rigid bodies, each with its own motion, labelled per record.

:func:`rigid_bodies` puts the tracks of one to several bodies (each made by
:func:`netsim.stimuli.rigid.rigid_tracks`, so the same shapes, descriptions and sampling)
into one :class:`Tracks`, body ``j``'s records labelled ``j`` (``-1`` for noise records,
drawn as Experiment 2's in the bounding boxes of all bodies' points and velocities).
The truth of body ``j`` is ``meta["bodies"][j]`` (``x_b, v_b, Omega`` per frame,
``rms_speed``, ``n_points``).

Without ``bodies`` it draws ``n_bodies`` random motions (:func:`random_motions`) with
the documented texture :data:`TEXTURE`:

* each body a sphere of radius uniform in [0.6, 1.0] with 150 points, its centre uniform
  in x, y in [-1.2, 1.2], z in [-4.5, -2.5] (the paper's convention: in front of the
  viewer at 2.5 to 4.5 focal lengths), its origin at the viewer at t = 0 (the paper's
  description, (4.2));
* its axis uniform on the sphere, |Omega| uniform in [0.03, 0.1] rad/frame (1.7 to 5.7
  degrees per frame), v_b per component uniform in [-0.04, 0.04] per frame;
* any two bodies' axes at least 20 degrees apart as lines (bodies whose motions agree are
  one rigid motion, which no method can split: such draws are redrawn).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from netsim.errors import NetsimError
from netsim.stimuli._checks import finite_float, int_at_least
from netsim.stimuli._checks import generator as random_generator
from netsim.stimuli.rigid import rigid_tracks
from netsim.stimuli.tracks import Tracks

__all__ = ["TEXTURE", "random_motions", "rigid_bodies"]

#: The random bodies' texture (module docstring).
TEXTURE = {
    "radius": (0.6, 1.0), "n_points": 150, "centre_xy": (-1.2, 1.2),
    "centre_z": (-4.5, -2.5), "magnitude": (0.03, 0.1), "v_b": 0.04,
    "min_axis_angle_deg": 20.0,
}
_BODY_KEYS = ("shape", "size", "n_points", "centre", "x_b", "v_b", "angular_velocity",
              "a_b", "angular_acceleration")


def random_motions(n_bodies: int, rng: np.random.Generator | int | None = None,
                   texture: Mapping | None = None) -> list[dict]:
    """``n_bodies`` random bodies of :data:`TEXTURE` (or ``texture``), as keyword dicts of
    :func:`netsim.stimuli.rigid.rigid_tracks` (shape, size, n_points, centre, x_b, v_b,
    angular_velocity).

    Examples
    --------
    >>> ms = random_motions(3, rng=0)
    >>> len(ms), sorted(ms[0])
    (3, ['angular_velocity', 'centre', 'n_points', 'shape', 'size', 'v_b', 'x_b'])
    >>> w = [np.array(m["angular_velocity"]) / np.linalg.norm(m["angular_velocity"]) for m in ms]
    >>> bool(min(np.degrees(np.arccos(abs(w[i] @ w[j]))) for i in range(3)
    ...          for j in range(i)) >= 20.0)
    True
    """
    tex = dict(TEXTURE, **(texture or {}))
    gen = random_generator(rng, "rng")
    n = int_at_least(n_bodies, "n_bodies", 1)
    min_cos = np.cos(np.radians(tex["min_axis_angle_deg"]))
    out: list[dict] = []
    axes: list[np.ndarray] = []
    while len(out) < n:
        w = gen.normal(size=3)
        w /= np.linalg.norm(w)
        mag = gen.uniform(*tex["magnitude"])
        radius = gen.uniform(*tex["radius"])
        centre = [gen.uniform(*tex["centre_xy"]), gen.uniform(*tex["centre_xy"]),
                  gen.uniform(*tex["centre_z"])]
        v_b = gen.uniform(-tex["v_b"], tex["v_b"], size=3)
        if any(abs(w @ a) > min_cos for a in axes):
            continue  # too close to another body's axis: redraw
        axes.append(w)
        out.append({"shape": "sphere", "size": float(radius),
                    "n_points": int(tex["n_points"]), "centre": [float(c) for c in centre],
                    "x_b": "viewer", "v_b": v_b.tolist(),
                    "angular_velocity": (mag * w).tolist()})
    return out


def rigid_bodies(
    *,
    bodies: Sequence[Mapping] | None = None,
    n_bodies: int = 2,
    n_frames: int = 3,
    dt: float = 1.0,
    sampling: str = "exact",
    noise_ratio: float = 0.0,
    rng: np.random.Generator | int | None = None,
) -> Tracks:
    """3-d flow tracks of several rigid bodies (labels 0, 1, ...), optionally with noise.

    Parameters
    ----------
    bodies : list of dicts, optional
        One dict per body of :func:`netsim.stimuli.rigid.rigid_tracks`'s body and motion
        keywords (shape, size, n_points, centre, x_b, v_b, angular_velocity, a_b,
        angular_acceleration); missing keys take its defaults.  Default: ``n_bodies``
        random bodies (:func:`random_motions`, the module's texture).
    n_bodies : int
        Number of random bodies when ``bodies`` is not given.
    n_frames, dt, sampling
        As :func:`~netsim.stimuli.rigid.rigid_tracks`, for every body.
    noise_ratio : float
        Noise records (label -1) per body record, drawn afresh in every frame in the
        bounding boxes of all bodies' positions and velocities of that frame.
    rng : numpy Generator or int, optional
        Seeds the random bodies, every body's points and the noise.

    Returns
    -------
    Tracks
        Body ``j``'s records labelled ``j`` (bodies in order, noise last);
        ``meta["bodies"]`` holds each body's truth (``x_b``, ``v_b``, ``Omega`` per frame
        (T, 3), ``times``, ``origin``) with its ``rms_speed``, ``n_points`` and the keywords
        it was made with; ``meta["truth"]["n_bodies"]`` the number of bodies.

    Examples
    --------
    >>> tr = rigid_bodies(n_bodies=2, rng=0)
    >>> tr.positions.shape, np.bincount(tr.labels).tolist(), tr.meta["truth"]["n_bodies"]
    ((3, 300, 3), [150, 150], 2)
    >>> from netsim.rigid.motion import rigid_velocity
    >>> b = tr.meta["bodies"][1]
    >>> v = rigid_velocity(tr.positions[2, 150:], b["x_b"][2], b["v_b"][2], b["Omega"][2])
    >>> bool(np.allclose(v, tr.velocities[2, 150:]))
    True
    """
    gen = random_generator(rng, "rng")
    if bodies is None:
        bodies = random_motions(n_bodies, gen)
    if isinstance(bodies, (str, bytes)) or not isinstance(bodies, Sequence) or not bodies:
        raise NetsimError(f"expected a list of bodies, got {bodies!r}", key="bodies")
    noise_ratio = finite_float(noise_ratio, "noise_ratio")
    if noise_ratio < 0:
        raise NetsimError("expected a number >= 0", key="noise_ratio")
    pos, vel, labels, truth = [], [], [], []
    for j, body in enumerate(bodies):
        if not isinstance(body, Mapping):
            raise NetsimError(f"expected a mapping of body keywords, got {body!r}",
                              key=f"bodies.{j}")
        unknown = [k for k in body if k not in _BODY_KEYS]
        if unknown:
            raise NetsimError(f"unknown body key {unknown[0]!r}; expected one of "
                              f"{', '.join(_BODY_KEYS)}", key=f"bodies.{j}.{unknown[0]}")
        tr = rigid_tracks(**dict(body), n_frames=n_frames, dt=dt, sampling=sampling,
                          rng=gen)
        pos.append(tr.positions)
        vel.append(tr.velocities)
        labels.append(np.full(tr.n_points, j, np.int64))
        t = dict(tr.meta["truth"])
        t.update(rms_speed=tr.meta["rms_speed"], n_points=tr.n_points, params=dict(body))
        truth.append(t)
    positions, velocities = np.concatenate(pos, axis=1), np.concatenate(vel, axis=1)
    n_noise = int(round(noise_ratio * positions.shape[1]))
    if n_noise:
        lo_x, hi_x = positions.min(axis=1), positions.max(axis=1)
        lo_v, hi_v = velocities.min(axis=1), velocities.max(axis=1)
        u = gen.random((2, positions.shape[0], n_noise, 3))
        positions = np.concatenate([positions, lo_x[:, None] + u[0] * (hi_x - lo_x)[:, None]],
                                   axis=1)
        velocities = np.concatenate([velocities,
                                     lo_v[:, None] + u[1] * (hi_v - lo_v)[:, None]], axis=1)
        labels.append(np.full(n_noise, -1, np.int64))
    meta = {"dt": float(dt), "bodies": truth, "n_noise": n_noise,
            "truth": {"n_bodies": len(truth)}}
    return Tracks(positions, velocities, labels=np.concatenate(labels),
                  name="rigid_bodies", meta=meta)
