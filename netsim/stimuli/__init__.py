"""Motion stimuli with ground truth, and a registry to make them by name.

Every generator returns an :class:`ImageSequence` (see its docstring for the image and
flow conventions), except the 3-d flow tracks of ``rigid_tracks``, a :class:`Tracks`.

Examples
--------
>>> seq = make_stimulus("square", n_frames=3)
>>> seq.frames.shape, seq.flow.shape
((3, 64, 64), (2, 64, 64, 2))
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from netsim.errors import NetsimError, closest
from netsim.stimuli.bodies import rigid_bodies
from netsim.stimuli.degrade import DEGRADE_PARAMS, degrade
from netsim.stimuli.npz import (
    load_image_sequence,
    load_npz,
    load_tracks,
    save_image_sequence,
    save_tracks,
)
from netsim.stimuli.rigid import rigid_images, rigid_tracks
from netsim.stimuli.scenes import motorcycle, plane_approach, random_points
from netsim.stimuli.scenes3d import (
    motorcycle_camera_scene,
    motorcycle_scene,
    one_body,
    render_scene,
    three_bodies,
    two_bodies,
)
from netsim.stimuli.sequence import ImageSequence
from netsim.stimuli.sinusoid import pattern_velocity, sinusoid, sinusoid1, sinusoid2
from netsim.stimuli.square import interval_coverage, square
from netsim.stimuli.texture import camera_rotate, camera_texture, camera_translate, camera_zoom
from netsim.stimuli.tracks import Tracks

STIMULI: dict[str, Callable[..., ImageSequence | Tracks]] = {
    "sinusoid1": sinusoid1,
    "sinusoid2": sinusoid2,
    "square": square,
    "camera_translate": camera_translate,
    "camera_rotate": camera_rotate,
    "camera_zoom": camera_zoom,
    "plane_approach": plane_approach,
    "random_points": random_points,
    "motorcycle": motorcycle,
    "npz": load_npz,
    "rigid_tracks": rigid_tracks,
    "rigid_bodies": rigid_bodies,
    "rigid_images": rigid_images,
    "scene3d": render_scene,
    "one_body": one_body,
    "two_bodies": two_bodies,
    "three_bodies": three_bodies,
    "motorcycle_object": motorcycle_scene,
    "motorcycle_object_camera": motorcycle_camera_scene,
}


def make_stimulus(kind: str, **params: Any) -> ImageSequence | Tracks:
    """Make the registered stimulus ``kind`` with keyword ``params``.

    Parameter names are checked against the generator's signature before it is called, so
    a misspelt name is reported as such rather than as a TypeError.

    Parameters
    ----------
    kind : str
        A key of :data:`STIMULI`.
    **params
        Keyword arguments of that generator.

    Returns
    -------
    ImageSequence

    Raises
    ------
    NetsimError
        ``key="stimulus.kind"`` for an unknown kind; ``key="stimulus.<param>"`` for an
        unknown, missing or invalid parameter.

    Examples
    --------
    >>> make_stimulus("sinusoid1").name
    'sinusoid1'
    >>> make_stimulus("sqare")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: stimulus.kind: unknown stimulus 'sqare' (did you mean \
'square'?); known: sinusoid1, sinusoid2, square, camera_translate, camera_rotate, \
camera_zoom, plane_approach, random_points, motorcycle, npz, rigid_tracks, rigid_bodies, \
rigid_images, scene3d, one_body, two_bodies, three_bodies, motorcycle_object, \
motorcycle_object_camera
    """
    if kind not in STIMULI:
        raise NetsimError(
            f"unknown stimulus {kind!r}{closest(kind, STIMULI)}; known: " + ", ".join(STIMULI),
            key="stimulus.kind",
        )
    function = STIMULI[kind]
    signature = inspect.signature(function)
    names = [
        p.name
        for p in signature.parameters.values()
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    ]
    # every image stimulus also takes the noise and depth-hole keys (netsim.stimuli.degrade)
    extra = {k: params.pop(k) for k in list(params) if k in DEGRADE_PARAMS
             and takes_degrade(kind)}
    extra = {k: v for k, v in extra.items() if v is not None and v != DEGRADE_PARAMS[k]}
    for name in params:
        if name not in names:
            raise NetsimError(
                f"unknown parameter {name!r} for stimulus {kind!r}{closest(name, names)}; "
                "allowed: " + (", ".join(names) or "none"),
                key=f"stimulus.{name}",
            )
    try:
        signature.bind(**params)
    except TypeError as exc:  # a required parameter (npz's path) is missing
        missing = [
            p.name
            for p in signature.parameters.values()
            if p.default is p.empty and p.name not in params
        ]
        key = f"stimulus.{missing[0]}" if missing else "stimulus"
        raise NetsimError(f"stimulus {kind!r}: {exc}", key=key) from None
    try:
        seq = function(**params)
        if extra and not isinstance(seq, ImageSequence):
            raise NetsimError(f"stimulus {kind!r} gave 3-d tracks, not images: "
                              f"{', '.join(extra)} apply to frames and depth only",
                              key=next(iter(extra)))
        return degrade(seq, **extra) if extra else seq
    except NetsimError as exc:
        # Generators name their own argument; prefix it so the key is a config path.
        if exc.key in names or exc.key in extra:
            raise NetsimError(
                exc.message, file=exc.file, line=exc.line, key=f"stimulus.{exc.key}"
            ) from None
        raise


def takes_degrade(kind: str) -> bool:
    """Whether stimulus ``kind`` makes images, and so takes :data:`DEGRADE_PARAMS`.

    Examples
    --------
    >>> takes_degrade("three_bodies"), takes_degrade("rigid_tracks")
    (True, False)
    """
    ret = inspect.signature(STIMULI[kind]).return_annotation
    return "ImageSequence" in str(getattr(ret, "__name__", ret))


__all__ = [
    "DEGRADE_PARAMS",
    "STIMULI",
    "ImageSequence",
    "Tracks",
    "camera_rotate",
    "camera_texture",
    "camera_translate",
    "camera_zoom",
    "degrade",
    "interval_coverage",
    "load_npz",
    "load_image_sequence",
    "load_tracks",
    "make_stimulus",
    "motorcycle",
    "motorcycle_camera_scene",
    "motorcycle_scene",
    "one_body",
    "pattern_velocity",
    "plane_approach",
    "random_points",
    "render_scene",
    "rigid_bodies",
    "rigid_images",
    "rigid_tracks",
    "save_image_sequence",
    "save_tracks",
    "sinusoid",
    "sinusoid1",
    "sinusoid2",
    "square",
    "takes_degrade",
    "three_bodies",
    "two_bodies",
]
