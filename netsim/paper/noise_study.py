"""The noise study of ``docs/rigid-body.md``: Hough networks against least squares and RANSAC.

For each condition (noise-vector ratio 0 to 4:1; Gaussian velocity noise 0 to 2 % of the
RMS point speed) and each of five random motions (three for the image scene;
``tests/_rigid_motions.py``'s recipe) one set of tracks is generated and given to five
methods:

- ``pair``: the network ``networks/rigid_motion.yaml`` (the paper's pair method (4.4));
- ``great_circle``: ``networks/rigid_motion_great_circle.yaml`` (a . omega = 0);
- ``velocity_pairs``: ``networks/rigid_motion_velocity_pairs.yaml`` (beyond the paper:
  (v_i - v_j) . omega = 0 for two records of one frame);
- ``lstsq``: :func:`netsim.rigid.baselines.least_squares_motion`, (4.6) with six unknowns
  by ``numpy.linalg.lstsq`` over the last frame's records;
- ``ransac``: :func:`netsim.rigid.baselines.ransac_motion` over the same records, with the
  residual threshold ``max(0.01 * RMS speed, 3.5 sigma)`` (sigma the generator's velocity
  noise: an oracle threshold, the most favourable choice for RANSAC).

Errors at the last frame: the axis (degrees, a wrong sign counts as 180 - angle),
``|Omega|`` (relative) and the velocity of the body point at the viewer's origin (as a
fraction of the RMS point speed), the quantity all four methods estimate directly.

The study is four sweep files (``configs/sweeps/noise_ratio.yaml``, ``velocity_noise.yaml``
and their ``_images`` twins), whose point function ``rigid_noise``
(:mod:`netsim.sweep.studies`) runs one method on one condition with the helpers here:
``netsim sweep noise_ratio --out out/noise_ratio --plot-dir docs/figures/rigid`` writes
``noise_ratio.png`` and ``noise_ratio.md`` (``docs/sweeps.md``).
"""

from __future__ import annotations

import numpy as np

METHODS = ("pair", "great_circle", "velocity_pairs", "lstsq", "ransac")


def _motion(seed: int) -> dict:
    rng = np.random.default_rng(1000 + seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return {"angular_velocity": (axis * rng.uniform(0.03, 0.09)).tolist(),
            "v_b": rng.uniform(-0.04, 0.04, 3).tolist(),
            "centre": [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                       rng.uniform(-3.5, -2.5)], "rng": int(seed)}


def _errors(omega, magnitude, v0, W, v0_true, rms) -> dict:
    from netsim.rigid.rotation import directed_axis_angle

    if omega is None or magnitude is None or v0 is None:
        return {"omega_deg": np.nan, "magnitude_rel": np.nan, "v_T_rel": np.nan}
    return {"omega_deg": directed_axis_angle(np.asarray(omega, float), W),
            "magnitude_rel": float(abs(magnitude / np.linalg.norm(W) - 1.0)),
            "v_T_rel": float(np.linalg.norm(np.asarray(v0) - v0_true) / rms)}


T_LINKS = ("Tx_votes", "Ty_votes", "Tz_votes", "Tx_fine_votes", "Ty_fine_votes",
           "Tz_fine_votes", "Tx_frames_votes", "Ty_frames_votes", "Tz_frames_votes",
           "member_votes")
#: The rigid_estimate links holding the estimate (their origin0 is a key of their own:
#: ``links.<name>.origin0``), which must agree with T_LINKS' (checked when loading).
ESTIMATE_LINKS = ("motion_hold", "motion_frames_hold")


def _image_motion(seed: int) -> dict:
    rng = np.random.default_rng(2000 + seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return {"angular_velocity": (axis * rng.uniform(0.03, 0.09)).tolist(),
            "v_b": rng.uniform(-0.01, 0.01, 3).tolist()}


def scene_tracks(scene: str, ratio: float, sigma: float, seed: int):
    """The tracks of one condition and the fixed point ``p`` the velocities are read at:
    ``tracks`` (the paper's description, p = the viewer's origin) or ``images`` (a
    textured sphere spinning about its centre, rendered 64 x 64 with depth and exact
    flow, :func:`netsim.paper.image_tracks.image_tracks`; p = its centre at t = 0).

    Examples
    --------
    >>> tracks, p = scene_tracks("tracks", ratio=1.0, sigma=0.0, seed=0)
    >>> tracks.n_points, tracks.meta["n_noise"], tracks.n_frames, p.tolist()  # 200 + 200
    (400, 200, 9, [0.0, 0.0, 0.0])
    >>> tracks, p = scene_tracks("images", ratio=0.0, sigma=0.0, seed=0)
    >>> tracks.n_points, tracks.meta["n_noise"], p.tolist()
    (303, 0, [0.0, 0.0, -3.0])
    """
    from netsim.paper.image_tracks import add_noise, image_tracks
    from netsim.stimuli.rigid import rigid_images, rigid_tracks

    if scene == "tracks":
        m = _motion(seed)
        tr = rigid_tracks(n_points=200, centre=m["centre"], v_b=m["v_b"],
                          angular_velocity=m["angular_velocity"], noise_ratio=ratio,
                          velocity_noise=sigma, rng=m["rng"])
        return tr, np.zeros(3)
    m = _image_motion(seed)
    seq = rigid_images(image_size=(64, 64), focal_length=64.0, n_frames=10, rng=seed,
                       x_b="centre", **m)
    return add_noise(image_tracks(seq), ratio, sigma, rng=seed), np.array([0.0, 0.0, -3.0])
