"""Axis votes that carry their uncertainty (issue 11): the velocity-difference relation's
bands (netsim.relations.rigid._band_circle_votes, docs/rigid-body.md).

With ``velocity_noise`` declared every pair votes the axes within ``band`` standard
deviations ``s = sqrt(2) sigma / |v_i - v_j|`` of its great circle, weighted by a Gaussian
profile at each bin's own axis; without it the votes are the paper's exact great circles.
"""

from __future__ import annotations

import numpy as np
import pytest

from netsim.builder.builder import build
from netsim.relations import RELATIONS, ReadoutValue, Sources
from netsim.relations.rigid import BAND_QUANTUM, _partners, axis_band_sigma
from netsim.rigid.rotation import fold_hemisphere, omega_to_plane
from netsim.spec.network import network_from_data


def _model(n: int, params: dict, bins: int = 129):
    return build(network_from_data({
        "name": "axis", "retina": [1, n],
        "populations": {
            "records": {"kind": "retinotopic", "fields": ["vx", "vy", "vz"]},
            "omega": {"kind": "parameter", "axes": [
                {"name": "omega_y", "range": [-1.0, 1.0], "bins": bins},
                {"name": "omega_z", "range": [-1.0, 1.0], "bins": bins}],
                "unit": {"function": "accumulator"}, "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "records", "fields": ["vx", "vy", "vz"],
                            "to": "omega.votes", "delta": 0.5,
                            "relation": "rotation_axis_from_velocity_differences",
                            "params": params}}}), kernels="numpy")


def _votes(v: np.ndarray, params: dict, bins: int = 129) -> np.ndarray:
    model = _model(len(v), params, bins)
    rec = model.populations["records"]
    for k, f in enumerate(("vx", "vy", "vz")):
        rec.state[rec.index[f], 0] = v[:, k]
    return model.links["votes"].votes()


def _two_speeds(n: int = 64) -> np.ndarray:
    """Records moving along +z or -z at unit speed: every pair of unlike records has
    d = (0, 0, +-2), whose great circle is omega_z = 0 (the disc's horizontal diameter)."""
    v = np.zeros((n, 3))
    v[:, 2] = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    return v


def _unlike_pairs(v: np.ndarray, pairs: int) -> int:
    n = len(v)
    return int(sum(np.sum(v[:, 2] != v[p, 2]) for p in _partners(0, n, pairs)))


def test_band_sigma_follows_the_noise_through_the_constraint():
    # sin(angle from the circle) = w . d / |d|: a component noise sigma gives sigma / |d|.
    d = np.array([[0.0, 3.0, 4.0], [0.0, 0.0, 0.5]])
    np.testing.assert_allclose(axis_band_sigma(d, 0.05), [0.01, 0.1])


def test_without_declared_noise_the_votes_are_exact_great_circles():
    v = _two_speeds()
    exact = _votes(v, {"pairs": 2})
    declared_zero = _votes(v, {"pairs": 2, "velocity_noise": 0.0, "normalise": "peak"})
    np.testing.assert_array_equal(exact, declared_zero)
    rows = np.flatnonzero(exact.sum(axis=0))
    assert rows.tolist() == [64]  # the circle omega_z = 0 only, one bin wide


@pytest.mark.parametrize("normalise", ["peak", "cross_section"])
def test_band_profile_across_the_circle(normalise):
    """sigma = 0.02 of the RMS speed (1): s = sqrt(2) 0.02 / 2 = 0.01414 rad, about 0.9
    coarse bins (0.015625): the band covers |omega_z| <= 2 s, Gaussian across."""
    v = _two_speeds()
    n_pairs = _unlike_pairs(v, 2)
    H = _votes(v, {"pairs": 2, "velocity_noise": 0.02, "band": 2.0, "normalise": normalise})
    s = np.sqrt(2.0) * 0.02 / 2.0
    z = np.linspace(-1, 1, 129)
    column = H[64]  # omega_y = 0: the axis (1, 0, z), sin(angle) = z / sqrt(1 + z^2)
    delta = z / np.sqrt(1 + z * z)
    expect = np.where(np.abs(delta) <= 2 * s, np.exp(-0.5 * (delta / s) ** 2), 0.0)
    if normalise == "cross_section":
        expect = expect * (2.0 / 128) / (s * np.sqrt(2 * np.pi))
    expect = np.round(expect * BAND_QUANTUM) / BAND_QUANTUM * n_pairs
    np.testing.assert_allclose(column, expect, atol=1e-9)
    assert np.count_nonzero(column) == 3  # 2 s = 1.8 bins each side: the centre and +-1
    if normalise == "cross_section":
        assert column.sum() == pytest.approx(n_pairs, rel=0.1)  # about one vote across
    else:
        assert column.max() == n_pairs  # a whole vote on the circle


def test_pairs_wider_than_max_band_do_not_vote():
    v = _two_speeds()
    # s = sqrt(2) 0.2 / 2 = 0.141 rad: band 2 s = 0.28 rad > max_band 0.25.
    H = _votes(v, {"pairs": 2, "velocity_noise": 0.2, "max_band": 0.25})
    assert H.sum() == 0
    H = _votes(v, {"pairs": 2, "velocity_noise": 0.2, "max_band": 0.3})
    assert H.sum() > 0


def test_fine_band_is_a_gaussian_strip_in_tangent_coordinates():
    """The rescaled space around w0 = (1, 0, 0): the circle omega_z = 0 is the line d2 = 0."""
    from netsim.relations import Axis, Space

    v = _two_speeds()
    space = Space((Axis("d1", -0.2, 0.2, 257), Axis("d2", -0.2, 0.2, 257)))
    readout = ReadoutValue(("omega_y", "omega_z"), np.array([[0.0, 0.0]]), np.ones(1),
                           np.zeros((1, 2), int))
    src = Sources(tuple(v.T), (), np.ones(len(v)), np.arange(len(v)), {"c": readout})
    params = {"pairs": 2, "seed": 0, "oversample": 1.0, "rim_weight": False, "centre": ["c"],
              "velocity_noise": 0.002, "band": 2.0, "max_band": 0.5, "profile": "gaussian",
              "normalise": "peak"}
    votes = RELATIONS["rotation_axis_from_velocity_differences"].fn(src, space, params)
    s = np.sqrt(2.0) * 0.002 / 2.0  # 0.0014 rad, about 0.9 fine bins
    for vo in votes:
        d1, d2 = (np.broadcast_to(p, vo.weight.shape) for p in vo.points)
        ok = np.isfinite(d1)
        delta = np.abs(d2[ok]) / np.sqrt(1 + d1[ok] ** 2 + d2[ok] ** 2)
        assert np.all(delta <= 2 * s + 1e-12)
        np.testing.assert_allclose(vo.weight[ok], np.round(
            np.exp(-0.5 * (delta / s) ** 2) * BAND_QUANTUM) / BAND_QUANTUM, atol=1e-12)
        # every column of the space, 3 rows each (|d2| <= 1.8 bins)
        assert np.all(np.sum(ok, axis=1) == 257 * 3)


def test_band_votes_find_a_slow_turn_that_exact_circles_lose():
    """One frame of a body turning slowly while translating fast (|Omega| 0.02 rad/frame,
    speed 0.3: the velocity differences are 20 times smaller than the velocities) with 1 %
    velocity noise and as many random noise vectors: the exact great circles of its pairs
    scatter and their crossings with the noise's decide the maximum; with the noise
    declared the body's wide bands pile up on its axis."""
    rng = np.random.default_rng(7)
    axis = np.array([0.3, -0.5, 0.81])
    axis /= np.linalg.norm(axis)
    rho = rng.normal(size=(300, 3))
    rho /= np.linalg.norm(rho, axis=1, keepdims=True)
    v_body = np.array([0.1, 0.25, -0.12]) + np.cross(0.02 * axis, rho)
    rms = float(np.sqrt((v_body ** 2).sum(1).mean()))
    v_body = v_body + rng.normal(scale=0.01 * rms, size=v_body.shape)
    noise = rng.normal(scale=rms / np.sqrt(3), size=(300, 3))
    v = np.concatenate([v_body, noise])
    c = np.linspace(-1, 1, 129)

    def error(H):
        i, j = np.unravel_index(np.argmax(H), H.shape)
        w = fold_hemisphere(np.array([np.sqrt(max(0.0, 1 - c[i] ** 2 - c[j] ** 2)), c[i], c[j]]))[0]
        return float(np.degrees(np.arccos(min(1.0, abs(w @ axis)))))

    exact = error(_votes(v, {"pairs": 2}))
    band = error(_votes(v, {"pairs": 2, "velocity_noise": 0.01, "normalise": "peak"}))
    assert exact > 10 and band < 5, (exact, band)
    assert omega_to_plane(axis).shape == (2,)
