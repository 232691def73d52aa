"""What a real camera and a real depth sensor add to a rendered sequence: noise on the
frames and holes in the depth.

Every image stimulus takes the keys of :data:`DEGRADE_PARAMS` besides its own
(``stimulus: {kind: three_bodies, noise: 2.0, depth_holes: 0.05}`` in a config,
``--set stimulus.noise=2`` on the command line): :func:`netsim.stimuli.make_stimulus`
makes the sequence, then :func:`degrade` changes a copy of it.  The truth (flow, labels,
the bodies' motions) is the clean scene's, so a run's errors say what the noise and the
holes cost.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from scipy import ndimage

from netsim.errors import NetsimError
from netsim.stimuli.sequence import ImageSequence

__all__ = ["DEGRADE_PARAMS", "degrade"]

#: The keys every image stimulus takes, with their defaults (nothing changed).
DEGRADE_PARAMS = {"noise": 0.0, "depth_holes": 0.0, "hole_size": 3.0, "degrade_seed": 0}

#: What each key means (the config schema's doc strings).
DEGRADE_DOCS = {
    "noise": "Standard deviation of Gaussian noise added to every frame, grey levels "
             "(independent per pixel and frame; the frames are 0..255).  Default 0.",
    "depth_holes": "Fraction of the pixels whose depth is unknown (NaN) in every frame: "
                   "blobs, as a stereo matcher leaves where it fails.  Default 0.",
    "hole_size": "The holes' scale, px: the Gaussian sigma of the smoothed white noise "
                 "whose top depth_holes quantile they are.  Default 3.",
    "degrade_seed": "Seed of the noise and the holes.  Default 0.",
}


def degrade(seq: ImageSequence, *, noise: float = 0.0, depth_holes: float = 0.0,
            hole_size: float = 3.0, degrade_seed: int = 0) -> ImageSequence:
    """``seq`` with Gaussian noise of ``noise`` grey levels on its frames and a fraction
    ``depth_holes`` of its depth set to NaN (the same pixels in every frame: blobs of
    scale ``hole_size`` px); ``seq`` itself is not changed.  ``meta["degrade"]`` records
    the values and ``meta["depth_holes"]`` the holes (H, W).  With nothing to do it
    returns ``seq``.

    Examples
    --------
    >>> from netsim.stimuli import make_stimulus
    >>> seq = make_stimulus("one_body", image_size=(32, 32), focal_length=32.0)
    >>> d = degrade(seq, noise=2.0, depth_holes=0.1)
    >>> round(float(np.std(d.frames - seq.frames)), 1)
    2.0
    >>> round(float(np.isnan(d.depth[0]).mean()), 2), bool(np.isnan(seq.depth).any())
    (0.1, False)
    >>> degrade(seq, noise=-1.0)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: noise: expected a number >= 0, got -1.0
    """
    values = {"noise": noise, "depth_holes": depth_holes, "hole_size": hole_size}
    for key, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) \
                or v < 0:
            raise NetsimError(f"expected a number >= 0, got {v!r}", key=key)
    if depth_holes >= 1:
        raise NetsimError(f"expected a fraction below 1, got {depth_holes!r}",
                          key="depth_holes")
    if isinstance(degrade_seed, bool) or not isinstance(degrade_seed, int) or degrade_seed < 0:
        raise NetsimError(f"expected an integer >= 0, got {degrade_seed!r}", key="degrade_seed")
    if noise == 0 and depth_holes == 0:
        return seq
    rng = np.random.default_rng([int(degrade_seed), 7])
    frames = np.asarray(seq.frames, float)
    if noise:
        frames = frames + rng.normal(0.0, float(noise), frames.shape)
    depth = seq.depth
    meta = dict(seq.meta, degrade={"noise": float(noise), "depth_holes": float(depth_holes),
                                   "hole_size": float(hole_size),
                                   "degrade_seed": int(degrade_seed)})
    if depth_holes:
        if depth is None:
            raise NetsimError(f"stimulus '{seq.name}' has no depth to make holes in",
                              key="depth_holes")
        depth = np.array(depth, float)
        field = rng.normal(size=depth.shape[-2:])
        if hole_size > 0:
            field = ndimage.gaussian_filter(field, float(hole_size), mode="wrap")
        holes = field > np.quantile(field, 1.0 - float(depth_holes))
        depth[..., holes] = np.nan
        meta["depth_holes"] = holes
    return dataclasses.replace(seq, frames=frames, depth=depth, meta=meta)
