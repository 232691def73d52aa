"""Scenes of pure observer translation with exact ground truth (Section 3).

Camera
------
A pinhole camera with focal length ``f`` (px) and principal point ``c`` (px; default
the image centre) translates by ``T = (T_x, T_y, T_z)`` per frame through a static scene
(``T_z > 0``: forward).  A point at depth Z seen at pixel p in frame t is at
``X = (p - c) Z / f`` (camera coordinates); in frame t + 1 it is at
``p' = c + f (X - T_xy) / (Z - T_z)``.  The flow ``p' - p`` (a displacement per frame,
the :class:`ImageSequence` convention: u along x/columns, v along y/rows) is radial from
the focus of expansion ``F = c + f T_xy / T_z`` exactly:
``p' - F = Z / (Z - T_z) (p - F)``.  Generators take the FOE and T_z and derive T_xy.
(This is the usual pinhole convention, not the paper's perspective (2.1); for pure
translation the two differ only in where depth is measured from.)

Time to adjacency
-----------------
With the displacement as flow, ``d / |flow| = (Z - T_z) / T_z`` for d = |p - F|: the
frames from the second frame of the pair until the point reaches the camera plane.  The
plane scene stores it as ``meta["truth"]["t"]``.

Rendering
---------
Frame t shows frame 0's texture S (a cubic B-spline interpolant, as in
:mod:`netsim.stimuli.texture`) through the exact motion: ``frame_t(p) = S(x0)`` where the
point seen at x0 in frame 0 is seen at p in frame t.  x0 is found by the fixed-point
iteration ``x0 <- p - D_t(x0)`` with ``D_t`` frame 0's displacement field to frame t
(interpolated bilinearly); on the plane it converges to machine precision, at depth
edges of the motorcycle scene (occlusions) it is an approximation.

``meta["truth"]`` holds ``foe_x``, ``foe_y`` (px) and, for the plane, ``t`` (frames);
readouts with those axis names are scored against it in ``result.json``.
"""

from __future__ import annotations

import numpy as np
import skimage.data
from scipy import ndimage
from skimage.color import rgb2gray
from skimage.transform import downscale_local_mean

from netsim.errors import NetsimError
from netsim.stimuli._checks import (
    float_pair,
    int_at_least,
    non_negative_float,
    positive_float,
)
from netsim.stimuli.sequence import ImageSequence
from netsim.stimuli.texture import camera_texture

#: Calibration of ``skimage.data.stereo_motorcycle`` (its docstring; valid for the
#: 500 x 741 images it ships): focal length, principal point, the x offset of the right
#: principal point ("doffs") in px, and the baseline in mm.  Z = f B / (d + doffs).
MOTORCYCLE = {"focal": 994.978, "cx": 311.193, "cy": 254.877, "doffs": 31.086,
              "baseline": 193.001}


def translation_flow(depth: np.ndarray, focal: float, translation, principal=None
                     ) -> np.ndarray:
    """Exact displacement ``(H, W, 2)`` of every pixel under camera translation ``T``.

    Parameters
    ----------
    depth : ndarray, shape (H, W)
        Depth Z along the optical axis of the point seen at each pixel (> T_z).
    focal : float
        Focal length in px.
    translation : (float, float, float)
        ``(T_x, T_y, T_z)`` in depth units per frame.
    principal : (float, float), optional
        ``(c_x, c_y)`` in px; default the image centre ``((W-1)/2, (H-1)/2)``.

    Returns
    -------
    ndarray, shape (H, W, 2)
        ``[..., 0] = u`` (x, columns), ``[..., 1] = v`` (y, rows).

    Examples
    --------
    >>> flow = translation_flow(np.full((3, 3), 10.0), 1.0, (0.0, 0.0, 1.0))
    >>> np.round(flow[1, 2], 12).tolist()  # radial from the centre: (1/9) * (1, 0)
    [0.111111111111, 0.0]
    """
    depth = np.asarray(depth, np.float64)
    tx, ty, tz = (float(t) for t in translation)
    h, w = depth.shape
    cx, cy = ((w - 1) / 2.0, (h - 1) / 2.0) if principal is None else principal
    if not np.all(depth > tz):
        raise NetsimError(f"every depth must exceed T_z = {tz} (the camera would pass the "
                          "scene)", key="speed")
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    X = (x - cx) * depth / focal
    Y = (y - cy) * depth / focal
    zn = depth - tz
    u = cx + focal * (X - tx) / zn - x
    v = cy + focal * (Y - ty) / zn - y
    return np.stack([u, v], axis=-1)


def foe_translation(foe, speed: float, focal: float, principal) -> tuple[float, float, float]:
    """``T = (T_x, T_y, T_z)`` with ``T_z = speed`` whose focus of expansion is ``foe``.

    Examples
    --------
    >>> foe_translation((12.0, 10.0), 2.0, 100.0, (10.0, 10.0))
    (0.04, 0.0, 2.0)
    """
    fx, fy = foe
    cx, cy = principal
    return ((fx - cx) * speed / focal, (fy - cy) * speed / focal, float(speed))


def render_translation(texture: np.ndarray, depth: np.ndarray, focal: float, translation,
                       n_frames: int, principal=None, iterations: int = 30
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frames, depths and flows of a translating camera (see the module docstring).

    Returns ``frames (T, H, W)``, ``depth (T, H, W)`` and ``flow (T-1, H, W, 2)``.  Frame 0
    is the spline interpolant of ``texture`` at the pixels (equal to it); ``flow[t]`` is
    exact for the depth ``depth[t]`` (frame t's depth at its pixels).

    Examples
    --------
    A plane at depth 100 approached by 10 per frame (focal length 8 px, FOE at the centre
    (3.5, 3.5)): the corner pixel (x 7, y 0) moves 3.5 px x 10 / 90 along each axis, then
    3.5 x 10 / 80.

    >>> tex = np.arange(64.0).reshape(8, 8)
    >>> frames, depth, flow = render_translation(tex, np.full((8, 8), 100.0), 8.0,
    ...                                          (0.0, 0.0, 10.0), n_frames=3)
    >>> frames.shape, depth.shape, flow.shape
    ((3, 8, 8), (3, 8, 8), (2, 8, 8, 2))
    >>> bool(np.allclose(frames[0], tex)), depth[:, 0, 0].tolist()
    (True, [100.0, 90.0, 80.0])
    >>> np.round(flow[:, 0, 7], 4).tolist()
    [[0.3889, -0.3889], [0.4375, -0.4375]]
    """
    texture = np.asarray(texture, np.float64)
    h, w = texture.shape
    principal = ((w - 1) / 2.0, (h - 1) / 2.0) if principal is None else principal
    tx, ty, tz = (float(t) for t in translation)
    coeffs = ndimage.spline_filter(texture, order=3, mode="mirror")
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    frames = np.empty((n_frames, h, w))
    depths = np.empty((n_frames, h, w))
    flows = np.empty((n_frames - 1, h, w, 2))
    for t in range(n_frames):
        disp = translation_flow(depth, focal, (t * tx, t * ty, t * tz), principal)
        # x0 with x0 + D_t(x0) = p, by fixed-point iteration from x0 = p.
        x0, y0 = x.copy(), y.copy()
        for _ in range(iterations if t else 0):
            du = ndimage.map_coordinates(disp[..., 0], [y0, x0], order=1, mode="nearest")
            dv = ndimage.map_coordinates(disp[..., 1], [y0, x0], order=1, mode="nearest")
            x0, y0 = x - du, y - dv
        frames[t] = ndimage.map_coordinates(coeffs, [y0, x0], order=3, mode="mirror",
                                            prefilter=False)
        z0 = ndimage.map_coordinates(depth, [y0, x0], order=1, mode="nearest") if t \
            else depth
        depths[t] = z0 - t * tz
        if t < n_frames - 1:
            flows[t] = translation_flow(depths[t], focal, (tx, ty, tz), principal)
    return frames, depths, flows


def _truth(foe, extra=None) -> dict:
    out = {"foe_x": float(foe[0]), "foe_y": float(foe[1])}
    out.update(extra or {})
    return out


def plane_approach(size: int = 128, depth: float = 1000.0, speed: float = 20.0,
                   foe: tuple[float, float] = (70.0, 58.0), focal: float = 128.0,
                   n_frames: int = 2, sigma: float = 1.0) -> ImageSequence:
    """Approach to a fronto-parallel textured plane at ``depth``, FOE at ``foe`` (px).

    Every pixel sees the plane at the same depth, so every flow vector predicts the same
    time to adjacency ``t = (depth - speed) / speed`` frames (``meta["truth"]["t"]``).
    The texture is scikit-image's ``camera`` (:func:`~netsim.stimuli.camera_texture`,
    blurred by ``sigma`` px).

    Examples
    --------
    >>> seq = plane_approach(size=32, foe=(16.0, 16.0))
    >>> seq.meta["truth"]["t"]
    49.0
    >>> bool(np.allclose(seq.flow[0, 16, 16], 0.0))
    True
    """
    size = int_at_least(size, "size", 8)
    depth = positive_float(depth, "depth")
    speed = positive_float(speed, "speed")
    focal = positive_float(focal, "focal")
    foe = float_pair(foe, "foe")
    if speed >= depth:
        raise NetsimError(f"speed {speed} must be below depth {depth}", key="speed")
    n_frames = int_at_least(n_frames, "n_frames", 2)
    if depth - (n_frames - 1) * speed <= speed:
        raise NetsimError("the camera reaches the plane within the sequence: use fewer "
                          "frames or a lower speed", key="n_frames")
    texture = camera_texture(size, sigma)
    principal = ((size - 1) / 2.0, (size - 1) / 2.0)
    T = foe_translation(foe, speed, focal, principal)
    frames, depths, flows = render_translation(texture, np.full((size, size), depth), focal,
                                               T, n_frames, principal)
    meta = {"size": size, "depth": depth, "speed": speed, "foe": foe, "focal": focal,
            "translation": T, "n_frames": n_frames, "sigma": sigma,
            "truth": _truth(foe, {"t": (depth - speed) / speed})}
    return ImageSequence(frames, flow=flows, depth=depths, focal_length=focal,
                         name="plane_approach", meta=meta)


def random_points(n_points: int = 2000, size: int = 128, depth_range=(500.0, 2000.0),
                  speed: float = 10.0, foe: tuple[float, float] = (50.0, 75.0),
                  focal: float = 128.0, seed: int = 0) -> ImageSequence:
    """Translation through points at random depths: exact flow at ``n_points`` pixels.

    The points sit at distinct random pixels of frame 0 with depths uniform in
    ``depth_range``; the flow there is exact and zero elsewhere (no point, no vector:
    the FOE relations skip zero vectors).  The two frames show the points as dots
    (bilinear splats of unit brightness); ``meta["points"]`` lists their (x, y).

    Examples
    --------
    >>> seq = random_points(n_points=50, size=32, foe=(10.0, 20.0))
    >>> int((np.hypot(seq.flow[0, ..., 0], seq.flow[0, ..., 1]) > 0).sum())
    50
    """
    size = int_at_least(size, "size", 8)
    n_points = int_at_least(n_points, "n_points", 1)
    if n_points > size * size:
        raise NetsimError(f"at most {size * size} points fit a {size} x {size} image",
                          key="n_points")
    zlo, zhi = float_pair(depth_range, "depth_range")
    speed = positive_float(speed, "speed")
    if not 0 < zlo <= zhi or zlo <= speed:
        raise NetsimError(f"expected speed < low <= high, found {zlo}, {zhi}",
                          key="depth_range")
    foe = float_pair(foe, "foe")
    focal = positive_float(focal, "focal")
    rng = np.random.default_rng(int_at_least(seed, "seed", 0))
    pick = rng.choice(size * size, n_points, replace=False)
    depth = np.full((size, size), np.inf)
    depth.flat[pick] = rng.uniform(zlo, zhi, n_points)
    principal = ((size - 1) / 2.0, (size - 1) / 2.0)
    T = foe_translation(foe, speed, focal, principal)
    finite = np.where(np.isfinite(depth), depth, 2 * zhi)
    flow = translation_flow(finite, focal, T, principal)
    flow[~np.isfinite(depth)] = 0.0
    ys, xs = np.unravel_index(pick, (size, size))
    frames = np.zeros((2, size, size))
    for t, (px, py) in enumerate(((xs, ys), (xs + flow[ys, xs, 0], ys + flow[ys, xs, 1]))):
        x0, y0 = np.floor(px).astype(int), np.floor(py).astype(int)
        fx, fy = px - x0, py - y0
        for dx, dy, wgt in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)),
                            (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
            xi, yi = x0 + dx, y0 + dy
            ok = (xi >= 0) & (xi < size) & (yi >= 0) & (yi < size)
            np.add.at(frames[t], (yi[ok], xi[ok]), wgt[ok])
    meta = {"n_points": n_points, "size": size, "depth_range": (zlo, zhi), "speed": speed,
            "foe": foe, "focal": focal, "translation": T, "seed": int(seed),
            "points": np.stack([xs, ys], axis=1).tolist(), "truth": _truth(foe)}
    return ImageSequence(frames, flow=flow[None], focal_length=focal, name="random_points",
                         meta=meta)


def motorcycle_depth(scale: int = 4) -> tuple[np.ndarray, np.ndarray, dict]:
    """Grey image (0..255), depth (mm) and calibration of ``stereo_motorcycle``.

    Depth is ``Z = f B / (d + doffs)`` from the ground-truth disparity d with the
    calibration in the function's docstring (:data:`MOTORCYCLE`).  Pixels without
    ground truth (inf) take the disparity of the nearest valid pixel
    (``scipy.ndimage.distance_transform_edt``).  ``scale`` > 1 block-averages the image
    and the disparity (``skimage.transform.downscale_local_mean``) and divides f, c,
    doffs and d by it, which leaves Z unchanged.

    Examples
    --------
    >>> img, z, cal = motorcycle_depth(8)
    >>> img.shape == z.shape, round(cal["focal"], 3)
    (True, 124.372)
    """
    scale = int_at_least(scale, "scale", 1)
    left, _, disp = skimage.data.stereo_motorcycle()
    grey = rgb2gray(left) * 255.0
    disp = np.asarray(disp, np.float64)
    bad = ~np.isfinite(disp)
    if bad.any():
        _, (iy, ix) = ndimage.distance_transform_edt(bad, return_indices=True)
        disp = disp[iy, ix]
    if scale > 1:
        h = (grey.shape[0] // scale) * scale
        w = (grey.shape[1] // scale) * scale
        grey = downscale_local_mean(grey[:h, :w], (scale, scale))
        disp = downscale_local_mean(disp[:h, :w], (scale, scale))
    cal = {k: v / scale if k != "baseline" else v for k, v in MOTORCYCLE.items()}
    # Block averaging puts pixel (i, j) at the mean of the block: shift the principal
    # point to the new pixel grid (centre of block 0 is (scale - 1) / 2 old pixels).
    cal["cx"] = (MOTORCYCLE["cx"] - (scale - 1) / 2.0) / scale
    cal["cy"] = (MOTORCYCLE["cy"] - (scale - 1) / 2.0) / scale
    depth = cal["focal"] * cal["baseline"] / (disp / scale + cal["doffs"])
    return grey, depth, cal


def motorcycle(foe: tuple[float, float] = (80.0, 55.0), speed: float = 20.0, scale: int = 4,
               n_frames: int = 2, sigma: float = 0.0) -> ImageSequence:
    """The Middlebury motorcycle (``skimage.data.stereo_motorcycle``) approached by a
    camera translating ``speed`` mm per frame toward the focus of expansion ``foe`` (px of
    the ``scale``-times reduced image).

    Depth from the disparity by :func:`motorcycle_depth`; flow exact from the motion;
    frames rendered from that depth (module docstring), optionally blurred first by
    ``sigma`` px (a Gaussian on the grey image) for the Horn-Schunck path.

    Examples
    --------
    >>> seq = motorcycle(scale=8)
    >>> seq.frames.shape, seq.meta["truth"]["foe_x"]
    ((2, 62, 92), 80.0)
    """
    foe = float_pair(foe, "foe")
    speed = positive_float(speed, "speed")
    n_frames = int_at_least(n_frames, "n_frames", 2)
    grey, depth, cal = motorcycle_depth(scale)
    sigma = non_negative_float(sigma, "sigma")
    if sigma:
        grey = ndimage.gaussian_filter(grey, float(sigma), mode="mirror")
    principal = (cal["cx"], cal["cy"])
    T = foe_translation(foe, speed, cal["focal"], principal)
    frames, depths, flows = render_translation(grey, depth, cal["focal"], T, n_frames,
                                               principal)
    meta = {"foe": foe, "speed": speed, "scale": scale, "n_frames": n_frames,
            "sigma": float(sigma), "translation": T, "calibration": cal,
            "truth": _truth(foe)}
    return ImageSequence(frames, flow=flows, depth=depths, focal_length=cal["focal"],
                         name="motorcycle", meta=meta)
