"""3-d flow from depth and optic flow, (2.1), (2.2), (4.1), in both camera conventions."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from netsim.rigid import (
    FIELDS,
    Flow3D,
    axis_angle,
    back_project,
    flow3d_records,
    least_squares_motion,
    project,
    project_velocity,
    retinal_coordinates,
    secant_angular_speed,
    velocity_from_flow,
    vz_along_flow,
)
from netsim.stimuli.rigid import rigid_images

CONVENTIONS = ["paper", "pinhole"]


def _flow_by_hand(p, v, f, convention):
    """Optic flow differentiated by hand, written independently of the module.

    Paper: the un-simplified derivative of (2.1) as printed before (2.2),
    u = v_x f / (f - z) + x f v_z / (f - z)^2.  Pinhole: d(f X / Z)/dt.
    """
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    if convention == "paper":
        d = f - z
        return vx * f / d + x * f * vz / d**2, vy * f / d + y * f * vz / d**2
    return f * vx / z - f * x * vz / z**2, f * vy / z - f * y * vz / z**2


def _points_in_front(rng, n, convention, f=1.0):
    p = rng.normal(size=(n, 3)) * [0.8, 0.8, 0.5]
    p[:, 2] += (f - 4.0) if convention == "paper" else 4.0
    return p


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_projection_round_trip_and_formula(convention):
    rng = np.random.default_rng(0)
    f = 1.7
    p = _points_in_front(rng, 50, convention, f)
    retinal = project(p, f, convention)
    d = (f - p[:, 2]) if convention == "paper" else p[:, 2]
    np.testing.assert_allclose(retinal, p[:, :2] * f / d[:, None])
    np.testing.assert_allclose(back_project(retinal[:, 0], retinal[:, 1], p[:, 2], f, convention),
                               p, rtol=1e-13)


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_2_2_recovers_velocities_from_exact_instantaneous_flow(convention):
    # Random rigid motions; the optic flow is the hand-differentiated projection, v_z and
    # z are exact; (2.2) must give v_x, v_y to rounding.
    rng = np.random.default_rng(1)
    f = 1.3
    for _ in range(20):
        x_b, v_b, W = rng.normal(size=3), rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.2
        p = _points_in_front(rng, 200, convention, f)
        v = v_b + np.cross(W, p - x_b)
        u, w = _flow_by_hand(p, v, f, convention)
        np.testing.assert_allclose(project_velocity(p, v, f, convention), np.stack([u, w], -1),
                                   rtol=1e-12, atol=1e-14)
        xp, yp = project(p, f, convention).T
        vx, vy = velocity_from_flow(xp, yp, p[:, 2], u, w, v[:, 2], f, convention)
        rel = np.linalg.norm(np.stack([vx, vy, v[:, 2]], -1) - v, axis=-1) / np.linalg.norm(v, -1)
        assert rel.max() < 1e-12


def _scene(convention, rng, theta, dt=1.0, h=40, w=48, f_px=50.0, translation=0.02):
    """Two exact depth maps and the exact pixel displacement of a rigidly moving surface.

    The surface at t + dt has depth linear in the pixel coordinates, so bilinear
    interpolation of depth1 at the flow's end points is exact and the test isolates (2.2)
    and (4.1).  The surface at t is its rigid pre-image, found along every pixel's ray by
    Newton's method; all projections are written here, independently of the module.
    World unit = focal length (f = 1, pixel size 1 / f_px), the module's default.
    """
    cx, cy = (w - 1) / 2, (h - 1) / 2
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    W = axis * theta / dt
    v_b = rng.normal(size=3) * translation / dt
    if convention == "paper":
        origin, forward, zc = np.array([0.0, 0.0, 1.0]), -1.0, -3.0
    else:
        origin, forward, zc = np.zeros(3), 1.0, 4.0
    x_b0 = np.array([0.2, -0.1, zc]) + rng.normal(size=3) * 0.3
    x_b1 = x_b0 + v_b * dt
    R = Rotation.from_rotvec(W * dt).as_matrix()
    gc, gr = rng.normal(size=2) * 0.01

    def depth_lin(col, row):
        return zc + gc * (col - cx) + gr * (row - cy)

    def pixel(X):
        d = (1.0 - X[..., 2]) if convention == "paper" else X[..., 2]
        return X[..., 0] * f_px / d + cx, X[..., 1] * f_px / d + cy

    rows, cols = np.mgrid[0:h, 0:w].astype(float)
    rays = np.stack([(cols - cx) / f_px, (rows - cy) / f_px, forward * np.ones_like(cols)], -1)

    def mismatch(s):
        X1 = x_b1 + (origin + s[..., None] * rays - x_b0) @ R.T
        return X1[..., 2] - depth_lin(*pixel(X1))

    s = np.full((h, w), 4.0)
    for _ in range(50):
        slope = (mismatch(s + 1e-7) - mismatch(s - 1e-7)) / 2e-7
        s = s - mismatch(s) / slope
    assert np.abs(mismatch(s)).max() < 1e-12
    X0 = origin + s[..., None] * rays
    X1 = x_b1 + (X0 - x_b0) @ R.T
    c1, r1 = pixel(X1)
    return {
        "depth0": X0[..., 2], "depth1": depth_lin(cols, rows),
        "flow": np.stack([c1 - cols, r1 - rows], -1), "X0": X0, "X1": X1, "f_px": f_px,
        "W": W, "v_b": v_b, "x_b0": x_b0, "dt": dt,
    }


@pytest.mark.parametrize("convention", CONVENTIONS)
@pytest.mark.parametrize("seed", range(4))
def test_flow3d_reproduces_exact_3d_velocities(convention, seed):
    rng = np.random.default_rng(seed)
    dt = [1.0, 0.5, 2.0, 1.0][seed]
    sc = _scene(convention, rng, theta=0.06, dt=dt)
    inputs = {k: sc[k].copy() for k in ("depth0", "depth1", "flow")}
    rec = flow3d_records(sc["depth0"], sc["depth1"], sc["flow"], sc["f_px"], dt=dt,
                         convention=convention)
    for k, value in inputs.items():  # inputs untouched
        np.testing.assert_array_equal(sc[k], value)
    ok = rec.confidence > 0
    assert ok.mean() > 0.9
    secant = (sc["X1"] - sc["X0"]) / dt
    rel = np.linalg.norm(rec.velocities - secant, axis=-1) / np.linalg.norm(secant, axis=-1)
    assert rel[ok].max() < 1e-9
    np.testing.assert_allclose(rec.positions[ok], (0.5 * (sc["X0"] + sc["X1"]))[ok], atol=1e-12)
    # The midpoint records are an exact rigid field: same axis, Cayley magnitude.
    mid_origin = sc["x_b0"] + 0.5 * sc["v_b"] * dt
    v_T, W_fit, residual = least_squares_motion(rec.positions[ok] - mid_origin,
                                                rec.velocities[ok])
    speed = np.linalg.norm(sc["W"])
    assert axis_angle(W_fit, sc["W"]) < 1e-7
    np.testing.assert_allclose(np.linalg.norm(W_fit), 2 * np.tan(speed * dt / 2) / dt, rtol=1e-9)
    np.testing.assert_allclose(secant_angular_speed(np.linalg.norm(W_fit), dt), speed, rtol=1e-9)
    np.testing.assert_allclose(v_T, sc["v_b"], atol=1e-9)
    # Invalid records hold zeros.
    assert (rec.vx[~ok] == 0).all() and (rec.confidence[~ok] == 0).all()


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_flow3d_matches_instantaneous_velocity_to_1e6_for_small_steps(convention):
    # The instantaneous field at the midpoint, v_b + Omega x (X_mid - x_b(t + dt/2)),
    # differs from the records by the Cayley factor, theta^2 / 12 relative.
    rng = np.random.default_rng(7)
    theta = 2e-3
    sc = _scene(convention, rng, theta=theta)
    rec = flow3d_records(sc["depth0"], sc["depth1"], sc["flow"], sc["f_px"], convention=convention)
    ok = rec.confidence > 0
    x_mid = sc["x_b0"] + 0.5 * sc["v_b"]
    true_v = sc["v_b"] + np.cross(sc["W"], rec.positions - x_mid)
    rel = np.linalg.norm(rec.velocities - true_v, axis=-1) / np.linalg.norm(true_v, axis=-1)
    assert rel[ok].max() < 1e-6


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_start_evaluation_has_first_order_error(convention):
    errors = []
    for step in (1.0, 0.5):  # the same motion, half as far
        sc = _scene(convention, np.random.default_rng(3), theta=0.04 * step,
                    translation=0.02 * step)
        rec = flow3d_records(sc["depth0"], sc["depth1"], sc["flow"], sc["f_px"],
                             convention=convention, evaluate_at="start")
        ok = rec.confidence > 0
        secant = sc["X1"] - sc["X0"]
        np.testing.assert_allclose(rec.positions[ok], sc["X0"][ok], atol=1e-12)
        rel = np.linalg.norm(rec.velocities - secant, axis=-1) / np.linalg.norm(secant, axis=-1)
        errors.append(np.median(rel[ok]))
    assert errors[0] > 1e-3
    assert 1.6 < errors[0] / errors[1] < 2.5  # O(dt): halving the motion halves the error


def test_vz_along_flow_validity_and_interpolation():
    h, w = 10, 12
    rows, cols = np.mgrid[0:h, 0:w].astype(float)
    z0 = 2.0 + 0.1 * cols - 0.05 * rows
    z1 = z0 + 0.3
    flow = np.zeros((h, w, 2))
    flow[..., 0], flow[..., 1] = 0.25, -0.5
    vz, sampled, valid = vz_along_flow(z0, z1, flow, dt=0.5)
    expected = (0.3 + 0.1 * 0.25 + 0.05 * 0.5) / 0.5
    np.testing.assert_allclose(vz[valid], expected)
    assert not valid[0].any()  # rows + (-0.5) leaves the image
    assert not valid[:, -1].any()  # cols + 0.25 leaves the image
    assert valid[1:, :-1].all()
    # Invalid depth (NaN) invalidates every sample whose bilinear footprint touches it.
    z1_bad = z1.copy()
    z1_bad[5, 5] = np.nan
    vz, _, valid = vz_along_flow(z0, z1_bad, flow)
    # Samples at (r - 0.5, c + 0.25) use rows floor..floor+1, cols floor..floor+1.
    assert not valid[5, 5] and not valid[6, 5] and not valid[5, 4] and not valid[6, 4]
    assert valid[7, 5] and valid[5, 6] and valid[5, 3]
    assert np.isfinite(vz).all()
    # Cubic interpolation reproduces a smooth depth well inside the valid region.
    z_smooth = 3.0 + np.sin(cols / 4.0) * np.cos(rows / 5.0)
    target = 3.0 + np.sin((cols + 0.25) / 4.0) * np.cos((rows - 0.5) / 5.0)
    _, sampled, valid = vz_along_flow(z_smooth, z_smooth, flow, order=3)
    inner = valid.copy()
    inner[:3], inner[-3:], inner[:, :3], inner[:, -3:] = False, False, False, False
    assert np.abs(sampled - target)[inner].max() < 1e-3
    with pytest.raises(ValueError):
        vz_along_flow(z0, z1, flow[..., :1])


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_rendered_sphere_and_the_point_of_4_1(convention):
    # A textured sphere from the stimulus generator: 3-d flow with cubic interpolation is
    # close to the truth; differentiating depth at a fixed pixel (what (4.1) warns
    # against) is not.
    seq = rigid_images(convention=convention, rng=0, v_b=(0.05, 0.02, 0.0))
    truth, mask = seq.meta["truth"], seq.meta["body_mask"]
    f = seq.focal_length
    s = seq.meta["pixel_size"]
    rec = flow3d_records(seq.depth[0], seq.depth[1], seq.flow[0], f, convention=convention, order=3,
                 valid0=mask[0], valid1=mask[1])
    ok = rec.confidence > 0
    assert ok.sum() > 0.6 * mask[0].sum()
    # Truth: the pixel's surface point moved by the known motion.
    fw = f * s if convention == "paper" else f
    xp, yp = retinal_coordinates(seq.shape, pixel_size=s if convention == "paper" else 1.0)
    X0 = back_project(xp, yp, seq.depth[0], fw, convention)
    R = Rotation.from_rotvec(truth["Omega"][0] * seq.meta["dt"]).as_matrix()
    X1 = truth["x_b"][1] + (X0 - truth["x_b"][0]) @ R.T
    secant = (X1 - X0) / seq.meta["dt"]
    scale = np.sqrt(np.mean(np.sum(secant[mask[0]] ** 2, -1)))
    err = np.linalg.norm(rec.velocities - secant, axis=-1)[ok] / scale
    assert np.median(err) < 1e-3 and np.percentile(err, 90) < 0.05
    fixed = np.abs(seq.depth[1] - seq.depth[0] - secant[..., 2])[mask[0] & mask[1]] / scale
    assert np.median(fixed) > 100 * np.median(np.abs(rec.vz - secant[..., 2])[ok] / scale)


def test_flow3d_record_layout_and_confidence_input():
    z = np.full((6, 8), -1.0)
    flow = np.zeros((6, 8, 2))
    conf = np.full((6, 8), 0.5)
    rec = flow3d_records(z, z, flow, 8.0, confidence=conf)
    assert isinstance(rec, Flow3D)
    stack = rec.stack()
    assert stack.shape == (len(FIELDS), 6, 8)
    np.testing.assert_array_equal(stack[FIELDS.index("confidence")], 0.5)
    np.testing.assert_array_equal(stack[FIELDS.index("z")], -1.0)
    with pytest.raises(ValueError, match="convention"):
        flow3d_records(z, z, flow, 8.0, convention="fisheye")
    with pytest.raises(ValueError, match="evaluate_at"):
        flow3d_records(z, z, flow, 8.0, evaluate_at="end")


def test_continuity_drops_the_records_whose_flow_crosses_an_occluding_boundary():
    """(4.1) differences the depth along the flow; a flow blurred across a body's outline
    (Horn-Schunck's smoothing) carries boundary records' end points onto the wall behind,
    and v_z becomes the depth jump.  With ``continuity`` those records get no vote, and
    with the exact flow almost none is lost."""
    from scipy import ndimage

    from netsim.stimuli.scenes3d import render_scene

    seq = render_scene([{"shape": "sphere", "size": 0.7, "centre": [0.0, 0.0, -2.0],
                         "angular_velocity": [0.0, 0.06, 0.03], "v_b": [0.03, 0.0, 0.0],
                         "texture": "gravel"}], n_frames=2, image_size=(64, 64),
                       focal_length=64.0)
    z0, z1, exact = seq.depth[0], seq.depth[1], seq.flow[0]
    body = seq.meta["labels"][0] == 1
    truth = flow3d_records(z0, z1, exact, seq.focal_length)
    # v_z from the body's motion at each record's point (2.5), independent of (4.1).
    motion = seq.meta["bodies"][0]
    points = np.stack([truth.x, truth.y, truth.z], -1)
    vz_true = (motion["v_T"] + np.cross(motion["Omega"], points - motion["x_b"][0]))[..., 2]
    speed = np.median(np.abs(vz_true[body]))
    # The flow blurred as a smoothness term would blur it, 3 px across the outline.
    blurred = np.stack([ndimage.gaussian_filter(exact[..., k], 3.0) for k in range(2)], -1)
    loose = flow3d_records(z0, z1, blurred, seq.focal_length)
    tight = flow3d_records(z0, z1, blurred, seq.focal_length, continuity=0.1)
    on_body = body & (truth.confidence > 0)
    err_loose = np.abs(loose.vz - vz_true)[on_body & (loose.confidence > 0)]
    err_tight = np.abs(tight.vz - vz_true)[on_body & (tight.confidence > 0)]
    assert err_loose.max() > 0.5 > 20 * speed          # a depth jump, not a velocity
    assert err_tight.max() < 0.1
    assert (tight.confidence > 0).sum() < (loose.confidence > 0).sum()
    # The records kept are the loose ones where the depth is continuous along the flow.
    kept = tight.confidence > 0
    np.testing.assert_array_equal(tight.vz[kept], loose.vz[kept])
    # With the exact flow the end points lie on their own surface: a record is lost only
    # on the outline (the footprint reaches the wall) or where the surface itself turns
    # steeper than the tolerance per pixel (the limb).
    exact_tight = flow3d_records(z0, z1, exact, seq.focal_length, continuity=0.1)
    lost = on_body & (exact_tight.confidence == 0)
    steep = ndimage.maximum_filter(np.maximum(np.abs(np.diff(z1, axis=0, append=z1[-1:])),
                                              np.abs(np.diff(z1, axis=1, append=z1[:, -1:]))),
                                   size=5) > 0.1
    outline = ndimage.distance_transform_edt(body) <= 2
    assert lost.any() and not (lost & ~outline & ~steep).any()
    # A tolerance above every depth step changes nothing.
    huge = flow3d_records(z0, z1, blurred, seq.focal_length, continuity=1e9)
    np.testing.assert_array_equal(huge.confidence, loose.confidence)
