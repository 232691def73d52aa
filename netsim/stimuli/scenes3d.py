"""Textured 3-d scenes with truth: z-buffered depth, exact flow and per-pixel labels.

Convention
----------
The paper's perspective (2.1): the retina is the plane ``z = 0``, the centre of
projection is ``(0, 0, f)`` and ``z`` grows *toward the viewer*, so visible points have
``z < f`` and project to ``x' = x f / (f - z)``, ``y' = y f / (f - z)``.  Here ``f = 1``
world unit and a retinal pixel is ``1 / focal_length`` world units, so pixel
``(col, row) = (cx + focal_length x / (f - z), cy + focal_length y / (f - z))``, the
principal point ``(cx, cy)`` at the image centre unless given.  ``depth`` is the ``z``
coordinate of the surface point seen at each pixel (negative in front of the retina), as
:func:`netsim.stimuli.rigid.rigid_images` and :mod:`netsim.rigid.flow3d` use it; the
distance along the optical axis is ``f - depth``.

Surfaces
--------
A static background (a textured plane facing the camera at ``distance``, or the
Middlebury motorcycle: ``skimage.data.stereo_motorcycle``'s grey image on the surface
given by its disparity, :func:`netsim.stimuli.scenes.motorcycle_depth`) and rigid bodies
(``sphere``, ``ellipsoid``, ``box``), each spinning with constant angular velocity
``Omega`` about its own centre, which moves with constant velocity ``v_b``: body point
``c(t) + R(t) rho``, ``R(t) = exp(t [Omega]_x)``.  The camera may translate with
``camera_velocity`` per frame (no rotation, so every relative motion keeps constant
parameters).  Each pixel's ray is intersected analytically with every body, the nearest
surface wins (z-buffer) and gives the pixel's ``label`` (0 background, k for body k).

Texture and frames
------------------
A body carries a grey scikit-image picture (``brick``, ``gravel``, ``grass``, ``camera``,
``moon``, ...; Gaussian-smoothed by ``texture_sigma`` texture pixels) mapped by a fixed
oblique planar projection of its body-frame coordinates, ``(e1 . rho, e2 . rho)`` times
``texture_scale`` texture pixels per world unit: a continuous function of the material
point, so every point keeps its brightness as it moves.  Each frame samples the texture
bilinearly at the back-projected surface point of every pixel, so sub-pixel motion is
real.  The background plane is textured by its world (x, y) the same way; the
motorcycle's surface by its own image at the reference pixel of each point.

Flow and truth
--------------
``flow[t]`` at a pixel is the projection at ``t + 1`` of the true 3-d position of the
surface point seen there at ``t``, less the pixel (exact, not image differencing;
occlusion at ``t + 1`` is ignored).  ``meta["labels"]`` is ``(T, H, W)``;
``meta["bodies"]`` lists each body's true motion relative to the camera: ``omega`` (unit
axis), ``Omega_norm`` (``|Omega|``, rad/frame), ``Omega``, ``v_T`` (the velocity of the
reference point ``x_b``, the body centre), ``x_b`` ``(T, 3)``, the screw axis point and the
translation along it, and the body's ``shape``, ``size``, ``rotations`` ``(T, 3, 3)``;
``meta["background"]`` the background's (``v_T = -camera_velocity``).
``meta["truth"]`` is body 1's in :func:`netsim.stimuli.rigid.rigid_images`' format.

For the motorcycle seen by a moving camera, the background is resampled by a fixed-point
inversion of the camera's motion (``p <- p + (q - pixel_t(X(p)))``, 30 iterations); where
the background hides part of itself (depth discontinuities) that inversion may pick the
hidden sheet: ``meta["unresolved"]`` marks the pixels whose residual exceeds 1e-6 px.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import lru_cache

import numpy as np
import skimage.data
from scipy import ndimage
from scipy.spatial.transform import Rotation
from skimage.color import rgb2gray

from netsim.errors import NetsimError
from netsim.stimuli._checks import finite_float, image_shape, int_at_least, positive_float
from netsim.stimuli._checks import generator as random_generator
from netsim.stimuli.sequence import ImageSequence

__all__ = ["BODY_SHAPES", "TEXTURES", "bounding_radius", "motorcycle_camera_scene",
           "motorcycle_scene", "one_body", "random_bodies", "render_scene", "three_bodies",
           "two_bodies"]

BODY_SHAPES = ("sphere", "ellipsoid", "box")
TEXTURES = ("brick", "gravel", "grass", "camera", "moon", "coins", "text")
F_WORLD = 1.0
_E1 = np.array([1.0, 0.25, 0.45]) / np.linalg.norm([1.0, 0.25, 0.45])
_E2 = np.array([-0.3, 1.0, 0.35])
_E2 = _E2 - (_E2 @ _E1) * _E1
_E2 /= np.linalg.norm(_E2)


@lru_cache(maxsize=16)
def texture_image(name: str, sigma: float = 1.0) -> np.ndarray:
    """A grey scikit-image picture in 0..255, Gaussian-smoothed by ``sigma`` pixels.

    Examples
    --------
    >>> t = texture_image("brick")
    >>> t.shape, bool(0 <= t.min() and t.max() <= 255)
    ((512, 512), True)
    """
    if name not in TEXTURES:
        from netsim.errors import closest

        raise NetsimError(f"unknown texture {name!r}{closest(name, TEXTURES)}; known: "
                          + ", ".join(TEXTURES), key="texture")
    img = np.asarray(getattr(skimage.data, name)(), np.float64)
    if img.ndim == 3:
        img = rgb2gray(img[..., :3]) * 255.0
    elif img.max() <= 1.0:
        img = img * 255.0
    if sigma > 0:
        img = ndimage.gaussian_filter(img, sigma, mode="mirror")
    img.setflags(write=False)
    return img


def _sample(img: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Bilinear samples of ``img`` at fractional (row, col), mirrored outside."""
    return ndimage.map_coordinates(img, [rows, cols], order=1, mode="mirror")


def _points(world: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Bilinear samples ``(H, W, 3)`` of a point map at fractional (col, row) ``p``; the
    edge value outside (a fixed point iterated there does not run away)."""
    return np.stack([ndimage.map_coordinates(world[..., k], [p[..., 1], p[..., 0]], order=1,
                                             mode="nearest") for k in range(3)], -1)


def _vec3(value, key: str) -> np.ndarray:
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)) or \
            len(value) != 3:
        raise NetsimError(f"expected three numbers, got {value!r}", key=key)
    return np.array([finite_float(v, key) for v in value])


BODY_KEYS = ("shape", "size", "centre", "orientation", "v_b", "angular_velocity", "texture",
             "texture_scale", "texture_sigma")


def _body(spec: Mapping, key: str) -> dict:
    """A body description with defaults filled and every value checked."""
    if not isinstance(spec, Mapping):
        raise NetsimError(f"expected a mapping with keys {', '.join(BODY_KEYS)}, got "
                          f"{spec!r}", key=key)
    for k in spec:
        if k not in BODY_KEYS:
            from netsim.errors import closest

            raise NetsimError(f"unknown body key {k!r}{closest(k, BODY_KEYS)}; allowed: "
                              + ", ".join(BODY_KEYS), key=f"{key}.{k}")
    shape = spec.get("shape", "sphere")
    if shape not in BODY_SHAPES:
        raise NetsimError(f"unknown body shape {shape!r}; known: " + ", ".join(BODY_SHAPES),
                          key=f"{key}.shape")
    size = spec.get("size", 1.0)
    if isinstance(size, (int, float)) and not isinstance(size, bool):
        size = [size] * 3
    size = _vec3(size, f"{key}.size")
    if np.any(size <= 0):
        raise NetsimError(f"sizes must be > 0, got {size.tolist()}", key=f"{key}.size")
    if shape == "sphere" and not np.all(size == size[0]):
        raise NetsimError("a sphere has one radius; use shape: ellipsoid for three",
                          key=f"{key}.size")
    texture = spec.get("texture", "brick")
    texture_image(texture)  # an unknown name: a one-line error naming the known ones
    return {
        "shape": shape, "size": size,
        "centre": _vec3(spec.get("centre", (0.0, 0.0, F_WORLD - 4.0)), f"{key}.centre"),
        "orientation": _vec3(spec.get("orientation", (0.0, 0.0, 0.0)), f"{key}.orientation"),
        "v_b": _vec3(spec.get("v_b", (0.0, 0.0, 0.0)), f"{key}.v_b"),
        "angular_velocity": _vec3(spec.get("angular_velocity", (0.0, 0.0, 0.0)),
                                  f"{key}.angular_velocity"),
        "texture": texture,
        "texture_scale": positive_float(spec.get("texture_scale", 40.0),
                                        f"{key}.texture_scale"),
        "texture_sigma": finite_float(spec.get("texture_sigma", 1.5), f"{key}.texture_sigma"),
    }


def _rays(h: int, w: int, focal: float, principal) -> np.ndarray:
    """Ray directions ``(H, W, 3)`` from the centre of projection: the point at axial
    distance s is ``(0, 0, f) + s d`` (``d_z = -1``)."""
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    return np.stack([(cols - principal[0]) / focal, (rows - principal[1]) / focal,
                     -np.ones((h, w))], -1)


def pixel_of(points: np.ndarray, focal: float, principal) -> np.ndarray:
    """(col, row) of points ``(..., 3)`` by (2.1) with f = 1: ``c + focal x / (f - z)``.

    Examples
    --------
    >>> pixel_of(np.array([0.5, -0.25, -1.0]), 100.0, (50.0, 40.0))  # f - z = 2
    array([75. , 27.5])
    """
    d = F_WORLD - points[..., 2]
    return np.stack([principal[0] + focal * points[..., 0] / d,
                     principal[1] + focal * points[..., 1] / d], -1)


def _hit(body: dict, centre: np.ndarray, R: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Axial distance to the nearest front intersection of every ray with ``body`` at
    centre ``centre``, orientation ``R`` (inf where the ray misses)."""
    o = R.T @ (np.array([0.0, 0.0, F_WORLD]) - centre)
    d = dirs @ R  # rows: R^T d
    size = body["size"]
    if body["shape"] in ("sphere", "ellipsoid"):
        o2, d2 = o / size, d / size
        a = np.sum(d2 * d2, -1)
        b = d2 @ o2
        c = o2 @ o2 - 1.0
        disc = b * b - a * c
        with np.errstate(invalid="ignore"):
            s = (-b - np.sqrt(disc)) / a
        return np.where((disc >= 0) & (s > 0), s, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-size - o) / d
        t2 = (size - o) / d
    near = np.nanmax(np.minimum(t1, t2), axis=-1)
    far = np.nanmin(np.maximum(t1, t2), axis=-1)
    return np.where((near <= far) & (near > 0), near, np.inf)


def _planar(img: np.ndarray, u: np.ndarray, v: np.ndarray, scale: float) -> np.ndarray:
    h, w = img.shape
    return _sample(img, (h - 1) / 2.0 + scale * v, (w - 1) / 2.0 + scale * u)


def _motion_truth(centres: np.ndarray, v: np.ndarray, Omega: np.ndarray, label: int,
                  shape: str) -> dict:
    norm = float(np.linalg.norm(Omega))
    omega = Omega / norm if norm > 0 else np.zeros(3)
    if norm > 0:
        screw_point = centres + np.cross(Omega, v) / norm ** 2
        along = float(Omega @ v) / norm
    else:
        screw_point, along = np.full_like(centres, np.nan), float(np.linalg.norm(v))
    return {"label": label, "shape": shape, "omega": omega, "Omega_norm": norm,
            "Omega": Omega.copy(), "v_T": v.copy(), "x_b": centres,
            "screw_point": screw_point, "screw_translation": along}


DEFAULT_BODIES = ({"shape": "sphere", "size": 1.0, "texture": "gravel",
                   "angular_velocity": [0.0, 0.05, 0.02], "v_b": [0.01, 0.0, 0.0]},)


def render_scene(bodies: Sequence[Mapping] | None = None, *, background: Mapping | None = None,
                 camera_velocity: Sequence[float] = (0.0, 0.0, 0.0), n_frames: int = 3,
                 image_size: Sequence[int] = (128, 128), focal_length: float = 128.0,
                 principal: Sequence[float] | None = None, name: str = "scene3d"
                 ) -> ImageSequence:
    """Frames, depth, exact flow and labels of textured rigid bodies before a background.

    Parameters
    ----------
    bodies : sequence of mappings, optional
        Default: :data:`DEFAULT_BODIES`, one spinning gravel sphere.  Each with
        ``shape`` (sphere, ellipsoid, box), ``size`` (radius, semi-axes or half-sides,
        world units), ``centre`` at t = 0 (paper coordinates; default
        ``(0, 0, -3)``, 4 units in front of the centre of projection), ``orientation`` at
        t = 0 (a rotation vector, radians; default none), ``v_b`` (per frame),
        ``angular_velocity`` (rad/frame, about the centre), ``texture`` (a name of
        :data:`TEXTURES`), ``texture_scale`` (texture pixels per world unit, 40: about 1.25 per
        image pixel 4 units away at the default focal length) and
        ``texture_sigma`` (1.5 texture pixels).  Labels 1, 2, ... in this order.
    background : mapping, optional
        ``{kind: plane, distance: 8, texture: camera, texture_scale: 12}`` (the default),
        or ``{kind: depth_map, image: (H, W), distance: (H, W)}``: the surface at axial
        distance ``distance`` of every pixel of the frame-0 camera, showing ``image``.
    camera_velocity : three floats
        The camera's translation per frame (world units; ``-z`` is forward).
    n_frames, image_size, focal_length
        Frames T >= 2; (H, W); pixels.
    principal : (cx, cy), optional
        Default: the image centre.

    Returns
    -------
    ImageSequence
        ``frames``, ``depth`` (z, paper convention), ``flow``, ``focal_length``;
        ``meta``: ``labels`` (T, H, W), ``bodies``, ``background``, ``truth``,
        ``unresolved``, ``convention`` ("paper"), ``pixel_size`` (1 / focal).

    Examples
    --------
    >>> seq = render_scene([{"size": 1.0, "angular_velocity": [0, 0.05, 0]}],
    ...                    image_size=(49, 65), focal_length=64.0)
    >>> seq.frames.shape, seq.flow.shape, seq.meta["labels"].shape
    ((3, 49, 65), (2, 49, 65, 2), (3, 49, 65))
    >>> int(seq.meta["labels"][0, 24, 32]), float(seq.depth[0, 24, 32])  # the sphere's front
    (1, -2.0)
    >>> int(seq.meta["labels"][0, 0, 0]), float(seq.depth[0, 0, 0])  # the wall at distance 8
    (0, -7.0)
    """
    n_frames = int_at_least(n_frames, "n_frames", 2)
    h, w = image_shape(image_size, "image_size")
    focal = positive_float(focal_length, "focal_length")
    c = ((w - 1) / 2.0, (h - 1) / 2.0) if principal is None else \
        tuple(finite_float(v, "principal") for v in principal)
    v_c = _vec3(camera_velocity, "camera_velocity")
    bodies = DEFAULT_BODIES if bodies is None else bodies
    if isinstance(bodies, (str, bytes, Mapping)) or not isinstance(bodies, Sequence):
        raise NetsimError(f"expected a list of bodies, got {bodies!r}", key="bodies")
    parsed = [_body(b, f"bodies.{i}") for i, b in enumerate(bodies)]
    bg = dict(background or {"kind": "plane"})
    kind = bg.get("kind", "plane")
    if kind == "plane":
        bg_dist = positive_float(bg.get("distance", 8.0), "background.distance")
        bg_tex = texture_image(bg.get("texture", "camera"),
                               float(bg.get("texture_sigma", 1.0)))
        bg_scale = positive_float(bg.get("texture_scale", 12.0), "background.texture_scale")
    elif kind == "depth_map":
        bg_img = np.asarray(bg["image"], np.float64)
        bg_d = np.asarray(bg["distance"], np.float64)
        if bg_img.shape != (h, w) or bg_d.shape != (h, w):
            raise NetsimError(f"background image and distance must be {(h, w)}",
                              key="background")
    else:
        raise NetsimError(f"unknown background kind {kind!r}; known: plane, depth_map",
                          key="background.kind")
    dirs = _rays(h, w, focal, c)
    cop = np.array([0.0, 0.0, F_WORLD])
    q = np.stack(np.meshgrid(np.arange(w, dtype=float), np.arange(h, dtype=float)), -1)
    frames = np.empty((n_frames, h, w))
    depth = np.empty((n_frames, h, w))
    flow = np.zeros((n_frames - 1, h, w, 2))
    labels = np.zeros((n_frames, h, w), np.int16)
    unresolved = np.zeros((n_frames, h, w), bool)
    rots = [Rotation.from_rotvec(np.outer(np.arange(n_frames + 1), b["angular_velocity"]))
            .as_matrix() @ Rotation.from_rotvec(b["orientation"]).as_matrix() for b in parsed]
    textures = [texture_image(b["texture"], b["texture_sigma"]) for b in parsed]
    if kind == "depth_map":
        world0 = cop + bg_d[..., None] * dirs  # the background's points (frame-0 camera)
    for t in range(n_frames):
        C, C1 = t * v_c, (t + 1) * v_c
        # Background: axial distance, intensity, and its world point per pixel.
        if kind == "plane":
            s_bg = np.full((h, w), bg_dist + C[2])
            world = cop + C + s_bg[..., None] * dirs
            inten = _planar(bg_tex, world[..., 0], world[..., 1], bg_scale)
        else:
            p = q.copy()
            for _ in range(30 if C.any() else 0):
                X = _points(world0, p)
                p = p + (q - pixel_of(X - C, focal, c))
            X = _points(world0, p)
            unresolved[t] = np.hypot(*np.moveaxis(q - pixel_of(X - C, focal, c), -1, 0)) > 1e-6
            # A point from outside the frame-0 view is not known either.
            unresolved[t] |= (p[..., 0] < 0) | (p[..., 0] > w - 1) | (p[..., 1] < 0) | \
                (p[..., 1] > h - 1)
            world = X
            s_bg = F_WORLD - (X - C)[..., 2]
            inten = _sample(bg_img, p[..., 1], p[..., 0])
        best = s_bg
        frames[t] = inten
        moved = world - C1  # camera coordinates at t + 1 of the static points
        for k, body in enumerate(parsed):
            R, R1 = rots[k][t], rots[k][t + 1]
            centre = body["centre"] + t * body["v_b"] - C
            s = _hit(body, centre, R, dirs)
            near = s < best
            if not near.any():
                continue
            P = cop + s[near][:, None] * dirs[near]
            rho = (P - centre) @ R  # R^T (P - c): the material point
            frames[t][near] = _planar(textures[k], rho @ _E1, rho @ _E2,
                                      body["texture_scale"])
            centre1 = body["centre"] + (t + 1) * body["v_b"] - C1
            moved[near] = centre1 + rho @ R1.T
            labels[t][near] = k + 1
            best = np.where(near, s, best)
        depth[t] = F_WORLD - best
        if t + 1 < n_frames:
            flow[t] = pixel_of(moved, focal, c) - q
    times = np.arange(n_frames, dtype=float)
    truths = []
    for k, body in enumerate(parsed):
        centres = body["centre"] + np.outer(times, body["v_b"] - v_c)
        truth_k = _motion_truth(centres, body["v_b"] - v_c, body["angular_velocity"], k + 1,
                                body["shape"])
        truth_k.update(size=body["size"], rotations=rots[k][:n_frames],
                       texture=body["texture"])
        truths.append(truth_k)
    background_truth = _motion_truth(np.zeros((n_frames, 3)) - np.outer(times, v_c), -v_c,
                                     np.zeros(3), 0, "background")
    first = truths[0] if truths else background_truth
    truth = {"times": times, "x_b": first["x_b"], "v_b": first["v_T"],
             "Omega": first["Omega"], "a_b": np.zeros(3), "dOmega": np.zeros(3),
             "origin": "centre"}
    meta = {"convention": "paper", "pixel_size": 1.0 / focal, "principal": c,
            "labels": labels, "body_mask": labels == 1, "bodies": truths,
            "background": background_truth, "camera_velocity": v_c, "truth": truth,
            "unresolved": unresolved, "dt": 1.0}
    return ImageSequence(frames, flow=flow, depth=depth, focal_length=focal, name=name,
                         meta=meta)


# ----------------------------------------------------------------------- named scenes

def one_body(shape: str = "box", size: float | Sequence[float] = (0.9, 0.7, 0.8),
             angular_velocity: Sequence[float] = (0.02, 0.05, 0.03),
             v_b: Sequence[float] = (0.01, -0.005, 0.02), n_frames: int = 3,
             image_size: Sequence[int] = (128, 128), focal_length: float = 128.0,
             texture: str = "brick", background_texture: str = "camera") -> ImageSequence:
    """One textured rigid body (a box by default) before a static textured plane.

    The body's centre starts 4 units in front of the centre of projection on the optical
    axis; the plane is 8 units away.  Defaults: 0.0616 rad (3.5 deg) of rotation per
    frame, brick texture on the body, the camera picture on the wall.  ``texture``: the
    body's (names of :data:`TEXTURES`); the brick box's faces are nearly flat at this
    scale (median brightness gradient about 1.8 grey levels per px on the body at
    128 x 128, gravel's 7.6; docs/combined.md).

    Examples
    --------
    >>> seq = one_body(image_size=(32, 32), focal_length=32.0)
    >>> body = seq.meta["bodies"][0]
    >>> sorted(np.unique(seq.meta["labels"]).tolist()), round(body["Omega_norm"], 4)
    ([0, 1], 0.0616)
    """
    body = {"shape": shape, "size": size, "angular_velocity": angular_velocity, "v_b": v_b,
            "texture": texture, "orientation": [0.35, 0.55, 0.1]}
    return render_scene([body], background={"kind": "plane", "texture": background_texture},
                        n_frames=n_frames, image_size=image_size, focal_length=focal_length,
                        name="one_body")


def _textured(bodies: list[dict], textures: Sequence[str] | None) -> list[dict]:
    """``bodies`` with their ``texture`` replaced by ``textures`` in order (None: kept)."""
    if textures is None:
        return bodies
    if len(textures) != len(bodies):
        raise NetsimError(f"textures: {len(textures)} given for {len(bodies)} bodies",
                          key="textures")
    return [dict(b, texture=str(t)) for b, t in zip(bodies, textures)]


def two_bodies(n_frames: int = 3, image_size: Sequence[int] = (128, 128),
               focal_length: float = 128.0, textures: Sequence[str] | None = None
               ) -> ImageSequence:
    """Two bodies with different motions overlapping in the image: a gravel sphere in
    front of (and partly hiding) a brick box, before the camera-picture wall.
    ``textures``: the bodies' textures in order (names of :data:`TEXTURES`; default
    brick, gravel).  The brick box's faces are nearly flat at this scale (median
    brightness gradient about 1.8 grey levels per px, gravel's 7.6).

    Examples
    --------
    >>> seq = two_bodies(image_size=(32, 32), focal_length=32.0)
    >>> sorted(np.unique(seq.meta["labels"][0]).tolist())
    [0, 1, 2]
    """
    bodies = [
        {"shape": "box", "size": [0.9, 0.8, 0.7], "centre": [-0.5, -0.3, -4.0],
         "orientation": [0.35, 0.55, 0.1], "angular_velocity": [0.01, 0.06, 0.02],
         "v_b": [0.02, 0.0, 0.01], "texture": "brick"},
        {"shape": "sphere", "size": 0.7, "centre": [0.35, 0.25, -2.2],
         "angular_velocity": [-0.05, 0.0, 0.04], "v_b": [-0.015, 0.01, 0.0],
         "texture": "gravel"},
    ]
    return render_scene(_textured(bodies, textures), n_frames=n_frames,
                        image_size=image_size, focal_length=focal_length, name="two_bodies")


def three_bodies(n_frames: int = 3, image_size: Sequence[int] = (128, 128),
                 focal_length: float = 128.0, textures: Sequence[str] | None = None
                 ) -> ImageSequence:
    """Three bodies with different motions, each partly overlapping another: a box, a
    sphere and an ellipsoid (brick, gravel, grass) before the camera-picture wall.
    ``textures``: the bodies' textures in order (default brick, gravel, grass).

    Examples
    --------
    >>> seq = three_bodies(image_size=(32, 32), focal_length=32.0)
    >>> sorted(np.unique(seq.meta["labels"][0]).tolist())
    [0, 1, 2, 3]
    """
    bodies = [
        {"shape": "box", "size": [0.8, 0.7, 0.6], "centre": [-0.9, -0.6, -4.5],
         "orientation": [0.35, 0.55, 0.1], "angular_velocity": [0.01, 0.06, 0.02],
         "v_b": [0.02, 0.0, 0.01], "texture": "brick"},
        {"shape": "sphere", "size": 0.6, "centre": [0.35, -0.35, -3.2],
         "angular_velocity": [-0.05, 0.0, 0.04], "v_b": [-0.015, 0.01, 0.0],
         "texture": "gravel"},
        {"shape": "ellipsoid", "size": [0.8, 0.5, 0.5], "centre": [0.0, 0.45, -2.4],
         "orientation": [0.0, 0.0, 0.3],
         "angular_velocity": [0.0, -0.03, 0.05], "v_b": [0.0, -0.01, 0.015],
         "texture": "grass"},
    ]
    return render_scene(_textured(bodies, textures), n_frames=n_frames,
                        image_size=image_size, focal_length=focal_length, name="three_bodies")


def bounding_radius(body: Mapping) -> float:
    """The radius of the sphere about a body's centre that holds it whatever its
    orientation: a sphere's radius, an ellipsoid's largest semi-axis, a box's half-diagonal.

    Examples
    --------
    >>> bounding_radius({"shape": "box", "size": [0.3, 0.4, 1.2]})
    1.3
    """
    size = np.atleast_1d(np.asarray(body["size"], float))
    return float(np.linalg.norm(size) if body["shape"] == "box" else size.max())


def random_bodies(n_bodies: int, rng=None, *, spread: float = 1.0, separate: bool = True,
                  margin: float = 0.1, max_tries: int = 200) -> list[dict]:
    """``n_bodies`` random bodies 2.5-5 units away within ``spread`` of the optical axis,
    sizes 0.4-0.8, rotations 0.03-0.08 rad/frame about random axes, speeds up to 0.02.

    With ``separate`` (the default) no two bodies can intersect: body k is drawn again
    (up to ``max_tries`` times) until its bounding sphere (:func:`bounding_radius`) is
    ``margin`` clear of every earlier body's, so the scene is one solids can make (the
    bodies move at most 0.035 a frame); where the earlier bodies leave body k no room in
    ``max_tries`` draws, the whole scene is drawn again.  Two bodies may still touch at
    continuous depth in the image, one in front of the other.  ``separate=False`` is the
    generator before 2026-12-18, whose solids could pass through each other (14 of the 20
    three-body scenes of the count sweep had a pair that surely did: docs/combined.md).  Body k's
    draws come after bodies 0 .. k-1's, so an n-body scene starts with the (n-1)-body one
    of the same generator state.

    Examples
    --------
    >>> bodies = random_bodies(2, 0)
    >>> len(bodies), sorted(bodies[0])[:3]
    (2, ['angular_velocity', 'centre', 'orientation'])
    >>> b = random_bodies(3, 5)
    >>> all(np.linalg.norm(np.subtract(p["centre"], q["centre"]))
    ...     >= bounding_radius(p) + bounding_radius(q) for p in b for q in b if p is not q)
    True
    """
    n = int_at_least(n_bodies, "n_bodies", 1)
    g = random_generator(rng, "rng")
    for _ in range(int(max_tries)):   # scenes: the earlier bodies may leave no room
        out: list[dict] = []
        for k in range(n):
            for _ in range(int(max_tries)):
                body = _random_body(g, k, spread)
                if not separate or all(
                        np.linalg.norm(np.subtract(body["centre"], o["centre"]))
                        >= bounding_radius(body) + bounding_radius(o) + margin for o in out):
                    out.append(body)
                    break
            else:
                break   # no room for body k: draw the scene again from body 0
        if len(out) == n:
            return out
    raise NetsimError(f"no scene of {n} bodies clear of each other in {max_tries} draws "
                      f"(spread {spread})", key="n_bodies")


def _random_body(g, k: int, spread: float) -> dict:
    axis = g.normal(size=3)
    axis /= np.linalg.norm(axis)
    body = {
        "shape": str(g.choice(BODY_SHAPES)),
        "size": g.uniform(0.4, 0.8, 3).tolist(),
        "centre": [float(g.uniform(-spread, spread)), float(g.uniform(-spread, spread)),
                   F_WORLD - float(g.uniform(2.5, 5.0))],
        "orientation": g.normal(scale=0.5, size=3).tolist(),
        "angular_velocity": (axis * g.uniform(0.03, 0.08)).tolist(),
        "v_b": g.uniform(-0.02, 0.02, 3).tolist(),
        "texture": TEXTURES[k % 3],
    }
    if body["shape"] == "sphere":
        body["size"] = body["size"][0]
    return body


def motorcycle_scene(camera_velocity: Sequence[float] = (0.0, 0.0, 0.0), scale: int = 4,
                     n_frames: int = 3, size: float = 0.2,
                     centre: Sequence[float] = (-0.1, 0.05, -0.6),
                     angular_velocity: Sequence[float] = (0.03, -0.06, 0.02),
                     v_b: Sequence[float] = (0.004, 0.002, 0.0),
                     texture: str = "gravel", sigma: float = 1.0) -> ImageSequence:
    """The Middlebury motorcycle (its disparity as depth, world units metres) as the
    static background, with an independently moving textured sphere 1.6 m away; with
    ``camera_velocity`` the camera translates too (m/frame).  The photograph is smoothed
    by a Gaussian of ``sigma`` pixels first: it is sharp at its own pixels, so resampling
    it at sub-pixel positions (a moving camera) would otherwise alias.

    Examples
    --------
    >>> seq = motorcycle_scene(scale=8, n_frames=2)
    >>> seq.frames.shape, sorted(np.unique(seq.meta["labels"]).tolist())
    ((2, 62, 92), [0, 1])
    """
    from netsim.stimuli.scenes import motorcycle_depth

    grey, depth_mm, cal = motorcycle_depth(scale)
    sigma = finite_float(sigma, "sigma")
    if sigma > 0:
        grey = ndimage.gaussian_filter(grey, sigma, mode="mirror")
    h, w = grey.shape
    body = {"shape": "sphere", "size": size, "centre": centre, "v_b": v_b,
            "angular_velocity": angular_velocity, "texture": texture,
            "texture_scale": 0.8 * cal["focal"]}
    seq = render_scene([body], background={"kind": "depth_map", "image": grey,
                                           "distance": depth_mm / 1000.0},
                       camera_velocity=camera_velocity, n_frames=n_frames,
                       image_size=(h, w), focal_length=cal["focal"],
                       principal=(cal["cx"], cal["cy"]), name="motorcycle_scene")
    seq.meta["calibration"] = cal
    return seq


def motorcycle_camera_scene(camera_velocity: Sequence[float] = (0.01, 0.0, -0.03),
                            scale: int = 4, n_frames: int = 3, sigma: float = 1.0
                            ) -> ImageSequence:
    """:func:`motorcycle_scene` with the camera moving too: 1 cm right and 3 cm forward per
    frame by default.

    Examples
    --------
    >>> seq = motorcycle_camera_scene(scale=8, n_frames=2)
    >>> seq.meta["background"]["v_T"].tolist()
    [-0.01, -0.0, 0.03]
    """
    return motorcycle_scene(camera_velocity=camera_velocity, scale=scale, n_frames=n_frames,
                            sigma=sigma)
