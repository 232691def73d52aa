"""Textured 3-d scenes with truth (netsim/stimuli/scenes3d.py) against independent
geometry: tracked points projected by (2.1), ray-surface distances, brightness constancy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from netsim.errors import NetsimError
from netsim.rigid.flow3d import project_velocity
from netsim.stimuli import make_stimulus
from netsim.stimuli.scenes import motorcycle_depth
from netsim.stimuli.scenes3d import random_bodies, render_scene

F = 1.0
SCENES = ["one_body", "two_bodies", "three_bodies", "motorcycle_object",
          "motorcycle_object_camera"]


@pytest.fixture(scope="module")
def scenes():
    return {k: make_stimulus(k) for k in SCENES}


def rodrigues(rotvec: np.ndarray) -> np.ndarray:
    """exp([r]_x) written out (not scipy's Rotation)."""
    theta = float(np.linalg.norm(rotvec))
    if theta == 0:
        return np.eye(3)
    k = rotvec / theta
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K


def project(P, focal, c):
    """(2.1) with f = 1: x' = x f / (f - z), in pixels."""
    d = F - P[..., 2]
    return np.stack([c[0] + focal * P[..., 0] * F / d, c[1] + focal * P[..., 1] * F / d], -1)


def back_project(seq, t, rows, cols):
    """The 3-d point seen at pixels (rows, cols) of frame t from its depth z: on the ray,
    x = x' (f - z) / f."""
    c, focal = seq.meta["principal"], seq.focal_length
    z = seq.depth[t, rows, cols]
    xp, yp = (cols - c[0]) / focal, (rows - c[1]) / focal
    return np.stack([xp * (F - z) / F, yp * (F - z) / F, z], -1)


def motion_of(seq, label):
    return seq.meta["background"] if label == 0 else seq.meta["bodies"][label - 1]


def track(m, t, P, tau):
    """Positions at t + tau of the points P of a body seen at t (its true screw motion
    relative to the camera: x_b(t) + tau v_T + exp(tau [Omega]_x) (P - x_b(t)))."""
    x_b = m["x_b"][t]
    return x_b + tau * m["v_T"] + (P - x_b) @ rodrigues(tau * m["Omega"]).T


def samples(seq, t, label, n=300, seed=0):
    rows, cols = np.nonzero(seq.meta["labels"][t] == label)
    pick = np.random.default_rng(seed).choice(rows.size, min(n, rows.size), replace=False)
    return rows[pick], cols[pick]


@pytest.mark.parametrize("name", SCENES)
def test_flow_is_the_projected_motion_of_the_tracked_points(scenes, name):
    seq = scenes[name]
    c, focal = seq.meta["principal"], seq.focal_length
    for t in range(seq.n_frames - 1):
        for label in np.unique(seq.meta["labels"][t]):
            rows, cols = samples(seq, t, label)
            P = back_project(seq, t, rows, cols)
            m = motion_of(seq, label)
            want = project(track(m, t, P, 1.0), focal, c) - np.stack([cols, rows], -1)
            np.testing.assert_allclose(seq.flow[t, rows, cols], want, atol=1e-9)
            # Finite differences of the projected track are the image velocity of (2.2).
            h = 1e-5
            fd = (project(track(m, t, P, h), focal, c) -
                  project(track(m, t, P, -h), focal, c)) / (2 * h)
            v = m["v_T"] + np.cross(m["Omega"], P - m["x_b"][t])
            np.testing.assert_allclose(fd, project_velocity(P, v, F, "paper") * focal,
                                       rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("name", SCENES)
def test_depth_puts_each_pixel_on_its_surface(scenes, name):
    seq = scenes[name]
    for t in range(seq.n_frames):
        for label in np.unique(seq.meta["labels"][t]):
            rows, cols = samples(seq, t, label)
            P = back_project(seq, t, rows, cols)
            if label == 0:
                if name.startswith("motorcycle"):
                    _, depth_mm, _ = motorcycle_depth(4)
                    W = P - seq.meta["background"]["x_b"][t]  # camera at -x_b of the bg
                    if not name.endswith("camera"):
                        np.testing.assert_allclose(F - W[:, 2],
                                                   depth_mm[rows, cols] / 1000.0, rtol=1e-12)
                        continue
                    # Seen from the moving camera, the points lie on the frame-0 surface:
                    # their frame-0 pixel's depth (bilinear), away from depth jumps.
                    d0 = depth_mm / 1000.0
                    p = project(W, seq.focal_length, seq.meta["principal"])
                    z0 = ndimage.map_coordinates(d0, [p[:, 1], p[:, 0]], order=1)
                    flat = (ndimage.maximum_filter(d0, 3) / ndimage.minimum_filter(d0, 3)
                            < 1.02)
                    ok = ndimage.map_coordinates(flat.astype(float), [p[:, 1], p[:, 0]],
                                                 order=0) > 0
                    ok &= ~seq.meta["unresolved"][t][rows, cols]
                    assert ok.sum() > 100
                    np.testing.assert_allclose(F - W[ok, 2], z0[ok], rtol=2e-4)
                else:  # the wall 8 units in front of the centre of projection
                    np.testing.assert_allclose(P[:, 2], F - 8.0, atol=1e-12)
                continue
            m = motion_of(seq, label)
            rho = (P - m["x_b"][t]) @ m["rotations"][t]  # R^T (P - c)
            size = np.asarray(m["size"])
            if m["shape"] == "box":
                r = np.max(np.abs(rho) / size, axis=1)
            else:
                r = np.linalg.norm(rho / size, axis=1)
            np.testing.assert_allclose(r, 1.0, atol=1e-9)


def _sphere_distance(cop, dirs, centre, radius):
    """Axial distance of the first intersection of rays cop + s d with a sphere."""
    oc = cop - centre
    a = np.einsum("...i,...i", dirs, dirs)
    b = np.einsum("...i,i", dirs, oc)
    disc = b * b - a * (oc @ oc - radius ** 2)
    s = (-b - np.sqrt(np.where(disc >= 0, disc, 0))) / a
    return np.where((disc >= 0) & (s > 0), s, np.inf)


@pytest.mark.parametrize("seed", range(4))
def test_labels_are_the_z_buffer_of_independent_ray_casts(seed):
    bodies = random_bodies(3, seed)
    for b in bodies:
        b["shape"], b["size"] = "sphere", float(np.mean(b["size"]))
    seq = render_scene(bodies, image_size=(64, 80), focal_length=70.0, n_frames=2)
    c = seq.meta["principal"]
    rows, cols = np.mgrid[0:64, 0:80].astype(float)
    dirs = np.stack([(cols - c[0]) / 70.0, (rows - c[1]) / 70.0, -np.ones_like(rows)], -1)
    for t in range(2):
        dist = [np.full((64, 80), 8.0)]  # the wall
        for m in seq.meta["bodies"]:
            dist.append(_sphere_distance(np.array([0, 0, F]), dirs, m["x_b"][t],
                                         float(m["size"][0])))
        dist = np.array(dist)
        want = np.argmin(dist, axis=0)
        srt = np.sort(dist, axis=0)
        clear = srt[1] - srt[0] > 1e-9
        assert clear.mean() > 0.99
        np.testing.assert_array_equal(seq.meta["labels"][t][clear], want[clear])
        np.testing.assert_allclose(seq.depth[t][clear], F - srt[0][clear], atol=1e-12)
        assert len(np.unique(want)) >= 3  # the scene shows at least two bodies


def brightness_residuals(seq, band=2):
    """|I_{t+1}(q + flow) - I_t(q)| (cubic interpolation of frame t+1) per label, away from
    occlusion boundaries: pixels within ``band`` of a label change in frame t or at their
    target in t + 1, whose target shows another label, near a depth jump of the
    background (over 2 % per pixel), unresolved, or within 2 px of the image edge."""
    L, flow = seq.meta["labels"], seq.flow
    H, W = seq.shape
    r, c = np.mgrid[0:H, 0:W].astype(float)
    out = {}
    size = 2 * band + 1
    for t in range(seq.n_frames - 1):
        rr, cc = r + flow[t, ..., 1], c + flow[t, ..., 0]
        warped = ndimage.map_coordinates(seq.frames[t + 1], [rr, cc], order=3, mode="nearest")
        edge = [ndimage.maximum_filter(L[k], size) != ndimage.minimum_filter(L[k], size)
                for k in (t, t + 1)]
        ri = np.clip(np.rint(rr).astype(int), 0, H - 1)
        ci = np.clip(np.rint(cc).astype(int), 0, W - 1)
        dist = F - seq.depth[t]
        jump = ndimage.maximum_filter(np.hypot(*np.gradient(dist)) / dist > 0.02, size)
        ok = ~edge[0] & ~edge[1][ri, ci] & (L[t + 1][ri, ci] == L[t]) & ~jump
        ok &= (rr >= 2) & (rr <= H - 3) & (cc >= 2) & (cc <= W - 3)
        ok &= ~seq.meta["unresolved"][t]
        d = np.abs(warped - seq.frames[t])
        for k in np.unique(L[t]):
            out.setdefault(int(k), []).append(d[ok & (L[t] == k)])
    return {k: np.concatenate(v) for k, v in out.items()}


@pytest.mark.parametrize("name", SCENES)
def test_brightness_is_constant_along_the_true_flow(scenes, name):
    """Tolerance (grey levels of 0..255): median <= 0.25, 99th percentile <= 3, on every
    body and on a background that moves (the motorcycle seen by a moving camera)."""
    seq = scenes[name]
    res = brightness_residuals(seq)
    moving = [k for k in res if k > 0 or name.endswith("camera")]
    assert len(moving) == {"two_bodies": 2, "three_bodies": 3}.get(name, 1) + \
        name.endswith("camera")
    for k in moving:
        d = res[k]
        assert d.size > 300
        assert np.median(d) <= 0.25 and np.percentile(d, 99) <= 3.0, (k, np.median(d),
                                                                       np.percentile(d, 99))
    # Sub-pixel motion is real: the bodies move by fractions of a pixel that the frames show.
    frac = np.abs(seq.flow - np.rint(seq.flow))[0][seq.meta["labels"][0] > 0]
    assert np.median(frac) > 0.1


def test_overlapping_bodies_hide_each_other(scenes):
    for name, n in (("two_bodies", 2), ("three_bodies", 3)):
        L = scenes[name].meta["labels"][0]
        assert sorted(np.unique(L).tolist()) == list(range(n + 1))
        # Some pixel of each body borders another body (they overlap in the image).
        for k in range(1, n + 1):
            grown = ndimage.binary_dilation(L == k)
            assert np.any(grown & (L > 0) & (L != k))
        speeds = {tuple(np.round(m["Omega"], 6)) for m in scenes[name].meta["bodies"]}
        assert len(speeds) == n  # different motions


def test_scene_kinds_from_configs(cli, tmp_path):
    from conftest import write

    write(tmp_path / "net.yaml", """
        name: frames_only
        retina: input
        populations:
          image: {kind: retinotopic, fields: [f0, f1]}
        """)
    cfg = write(tmp_path / "c.yaml", """
        network: net.yaml
        stimulus:
          kind: scene3d
          image_size: [40, 48]
          focal_length: 40
          bodies:
            - {shape: ellipsoid, size: [0.8, 0.5, 0.6], angular_velocity: [0, 0.04, 0]}
        input: {population: image, fields: [f0, f1]}
        run: {steps: 1, progress: false}
        """)
    rc, out, err = cli("run", cfg, "--out", tmp_path / "run")
    assert rc == 0, err
    rc, _, err = cli("run", cfg, "--out", tmp_path / "bad", "--set",
                     "stimulus.bodies=[{shpe: box}]")
    assert rc == 2 and "stimulus.bodies.0.shpe" in err and "did you mean 'shape'" in err
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize(("kw", "text"), [
    ({"bodies": [{"shape": "cone"}]}, "unknown body shape 'cone'"),
    ({"bodies": [{"texture": "bricks"}]}, "unknown texture 'bricks'"),
    ({"bodies": [{"shape": "sphere", "size": [1, 2, 3]}]}, "a sphere has one radius"),
    ({"bodies": {"shape": "box"}}, "expected a list of bodies"),
])
def test_bad_scene_parameters_are_one_line_errors(kw, text):
    with pytest.raises(NetsimError, match=text):
        make_stimulus("scene3d", **kw)


def _holding_radius(b) -> float:
    # independent of bounding_radius: the farthest corner or pole from the centre
    size = np.atleast_1d(b["size"]).astype(float)
    if b["shape"] == "box":
        corners = np.array(np.meshgrid(*[[-s, s] for s in size])).reshape(3, -1).T
        return float(np.abs(np.linalg.norm(corners, axis=1)).max())
    return float(size.max())


def test_random_bodies_are_solids_that_do_not_intersect():
    apart, overlapping = [], 0
    for seed in range(40):
        bodies = random_bodies(3, np.random.default_rng([seed, 0]))
        for i in range(3):
            for j in range(i + 1, 3):
                d = np.linalg.norm(np.subtract(bodies[i]["centre"], bodies[j]["centre"]))
                apart.append(d - _holding_radius(bodies[i]) - _holding_radius(bodies[j]))
        old = random_bodies(3, np.random.default_rng([seed, 0]), separate=False)
        assert old[0] == bodies[0]  # the first body is never redrawn
        # the old draws: a pair whose inscribed spheres overlap surely intersects
        inner = [float(np.atleast_1d(b["size"]).min()) for b in old]
        overlapping += any(
            np.linalg.norm(np.subtract(old[i]["centre"], old[j]["centre"])) < inner[i] + inner[j]
            for i in range(3) for j in range(i + 1, 3))
    assert min(apart) >= 0.1 - 1e-12
    assert overlapping >= 10   # what separate prevents was common
