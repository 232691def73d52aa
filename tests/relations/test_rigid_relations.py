"""The rigid-motion relations (Section 4): the pair and great-circle votes for the rotation
axis, the rescaled axis, the translation lines, slope weights, velocity-difference pairs
that do not depend on the chunk, and the members axis that must fit the records.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.errors import NetsimError
from netsim.paper import EXPERIMENTS, run_rigid
from netsim.relations import RELATIONS, Axis, ReadoutValue, Sources, Space
from netsim.relations.rigid import (
    _tangent_points,
    advanced_translation,
    omega_from_readouts,
    origin_estimate,
    slope_weights,
    tangent_basis,
)
from netsim.rigid.motion import change_origin
from netsim.stimuli.rigid import rigid_tracks

CONFIG2 = str(ROOT / "configs" / "experiment2.yaml")


def _readout(axes, value):
    v = np.atleast_2d(np.asarray(value, float))
    return ReadoutValue(tuple(axes), v, np.ones(len(v)), np.zeros(v.shape, int))


def _space(*axes):
    return Space(tuple(Axis(n, lo, hi, b) for n, lo, hi, b in axes))


def _bin(value, lo, hi, bins):
    step = (hi - lo) / (bins - 1)
    return int(np.floor((value - lo) / step + 0.5))


# -------------------------------------------------------------------------- relations


def _src(values, readouts=None):
    n = len(values[0])
    return Sources(tuple(np.asarray(v, float) for v in values), (np.arange(n), np.zeros(n)),
                   np.ones(n), np.arange(n), readouts or {})


def _pairs(seed=0, n=50):
    tr = rigid_tracks(n_points=n, n_frames=3, angular_velocity=(0.04, -0.03, 0.05), rng=seed)
    acc = np.diff(tr.velocities, axis=0)
    return tr, [acc[0, :, 0], acc[0, :, 1], acc[0, :, 2], acc[1, :, 0], acc[1, :, 1],
                acc[1, :, 2]]


def test_pair_relation_votes_the_true_axis_bin():
    tr, a = _pairs()
    W = tr.meta["truth"]["Omega"][0]
    w = W / np.linalg.norm(W) * (1 if W[0] >= 0 else -1)  # folded by hand
    space = _space(("omega_y", -1, 1, 129), ("omega_z", -1, 1, 129))
    fn = RELATIONS["rotation_axis_from_accelerations"].fn
    params = {"min_conditioning": 0.0, "max_conditioning": 1.0, "centre": []}
    v = fn(_src(a), space, params)
    np.testing.assert_allclose(v.points[0][:, 0], w[1], atol=1e-9)
    np.testing.assert_allclose(v.points[1][:, 0], w[2], atol=1e-9)
    # The conditioning filter: a body turning by |Omega| per frame has sin(|Omega|).
    params["max_conditioning"] = 0.5 * np.sin(np.linalg.norm(W))
    v = fn(_src(a), space, params)
    assert np.isnan(v.points[0]).all()


def test_great_circle_relation_skips_no_bin():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(20, 6))
    space = _space(("omega_y", -1, 1, 65), ("omega_z", -1, 1, 65))
    fn = RELATIONS["rotation_axis_great_circle"].fn
    v = fn(_src(list(a.T)), space, {"centre": [], "oversample": 1.0})
    for k in range(20):
        bins = [(_bin(y, -1, 1, 65), _bin(z, -1, 1, 65))
                for y, z in zip(v.points[0][k], v.points[1][k]) if np.isfinite(y)]
        got = set(bins)
        # The contract: along each half circle consecutive samples move <= 1 bin per axis
        # (the two circles of a record, a1's and a2's, are consecutive runs).
        half = len(bins) // 2
        for run in (bins[:half], bins[half:]):
            jumps = np.abs(np.diff(np.array(run), axis=0))
            # the folded half circle jumps across the disc once, at the rim
            assert np.count_nonzero(jumps.max(axis=1) > 1) <= 1
        dense = set()
        for acc in (a[k, :3], a[k, 3:]):  # 200x denser, independently: theta -> a . w = 0
            u = acc / np.linalg.norm(acc)
            e1 = np.cross(u, [1.0, 0, 0] if abs(u[0]) < 0.9 else [0, 1.0, 0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(u, e1)
            th = np.linspace(0, 2 * np.pi, 40000)
            w = np.cos(th)[:, None] * e1 + np.sin(th)[:, None] * e2
            w = w[w[:, 0] >= 0]
            dense |= {(_bin(y, -1, 1, 65), _bin(z, -1, 1, 65)) for y, z in w[:, 1:]}
        assert dense <= got | {(i + di, j + dj) for i, j in got for di in (-1, 0, 1)
                                for dj in (-1, 0, 1)}


def test_rescaled_axis_round_trip_near_the_rim():
    """Regression: the coarse centre outside the disc folds to the rim's other side; the
    relation and the readout must use the same (folded) centre."""
    w_true = np.array([0.053, -0.2437, 0.9684])
    w_true /= np.linalg.norm(w_true)
    coarse = np.array([-0.25, 0.96875])  # a bin centre just outside the unit disc
    ro = {"c": _readout(("omega_y", "omega_z"), coarse)}
    from netsim.rigid.rotation import fold_hemisphere, plane_to_omega

    centre = fold_hemisphere(plane_to_omega(coarse)[0])[0]
    d1, d2 = _tangent_points(w_true[None], centre)
    ro["f"] = _readout(("d1", "d2"), [d1[0], d2[0]])
    w = omega_from_readouts(ro, ["c", "f"])
    assert np.degrees(np.arccos(min(1.0, abs(w @ w_true)))) < 1e-6


@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(
    lambda v: np.linalg.norm(v) > 0.1))
@settings(max_examples=30, deadline=None)
def test_tangent_basis_orthonormal(v):
    w0 = np.asarray(v) / np.linalg.norm(v)
    e1, e2 = tangent_basis(w0)
    basis = np.stack([w0, e1, e2])
    np.testing.assert_allclose(basis @ basis.T, np.eye(3), atol=1e-12)


@given(st.floats(0.01, 0.2), st.floats(0.0, 8.0), st.integers(0, 10_000))
@settings(max_examples=40, deadline=None)
def test_advanced_translation_inverts_the_origin_shift(mag, t, seed):
    rng = np.random.default_rng(seed)
    W = rng.normal(size=3)
    W *= mag / np.linalg.norm(W)
    v_b = rng.normal(size=3) * 0.05
    x_b = t * v_b  # the true origin by (4.2) from x_b(0) = 0
    v_p = change_origin(x_b, v_b, W, np.zeros(3))  # the velocity found at the viewer
    np.testing.assert_allclose(advanced_translation(v_p, W, t, 0.0), v_b, atol=1e-12)
    np.testing.assert_allclose(origin_estimate(np.array([t]), v_b, [0, 0, 0], 0.0)[0], x_b)


def test_translation_relation_lines_meet_at_the_truth():
    tr = rigid_tracks(n_points=80, n_frames=4, rng=2)
    k = 3
    truth = tr.meta["truth"]
    W = truth["Omega"][k]
    omega = W / np.linalg.norm(W)
    folded = omega * (1 if omega[0] >= 0 else -1)
    sign = 1.0 if omega[0] >= 0 else -1.0
    v_p = change_origin(truth["x_b"][k], truth["v_b"][k], W, np.zeros(3))
    x, v = tr.positions[k], tr.velocities[k]
    values = [x[:, 0], x[:, 1], x[:, 2], v[:, 0], v[:, 1], v[:, 2], np.full(80, float(k))]
    ro = {"o": _readout(("omega_y", "omega_z"), folded[1:])}
    fn = RELATIONS["rigid_translation_component"].fn
    space = _space(("magnitude", -0.16, 0.16, 129), ("v_T", -0.12, 0.12, 129))
    for c, comp in enumerate("xyz"):
        votes = fn(_src(values, ro), space, {
            "component": comp, "omega": ["o"], "translation": [], "translation_fine": [],
            "centre": [], "origin": "fixed", "origin0": [0.0, 0.0, 0.0],
            "reference_time": 0.0})
        groups = votes if isinstance(votes, list) else [votes]
        # Every line passes through (sign |Omega|, v_pk): evaluate each at that |Omega|.
        m_true = sign * np.linalg.norm(W)
        for g in groups:
            rows = np.arange(80) if g.rows is None else g.rows
            px, py = (np.broadcast_to(p, (len(rows), np.broadcast(*g.points).shape[1]))
                      for p in g.points)
            for r in range(len(rows)):
                at = np.interp(m_true, px[r], py[r]) if np.all(np.diff(px[r]) > 0) else \
                    np.interp(v_p[c], py[r], px[r])
                target = v_p[c] if np.all(np.diff(px[r]) > 0) else m_true
                assert at == pytest.approx(target, abs=1e-9)


def test_slope_weights_are_the_slope_variance():
    rng = np.random.default_rng(0)
    rho = rng.normal(size=(100, 3))
    w = np.array([0.0, 0.6, 0.8])
    np.testing.assert_allclose(slope_weights(w, rho), np.var(np.cross(w, rho), axis=0))


@pytest.mark.parametrize("chunk", [997, 20_000])
def test_velocity_pairs_do_not_depend_on_the_chunk_size(chunk):
    """The velocity-difference relation pairs records; the family passes them in chunks of
    at most ``chunk`` points x bins, and the pairs (so the votes) must not change with it.
    (They once did: partners were drawn within each chunk.)"""
    from netsim.experiment import load

    net = ["network=../networks/rigid_motion_velocity_pairs.yaml", "stimulus.noise_ratio=1.0"]
    sims = [load(CONFIG2, net), load(CONFIG2, [*net, f"links.omega_votes.chunk={chunk}"])]
    fam = [s.model.links["omega_votes"] for s in sims]
    assert fam[0].chunk == 1_000_000 and fam[1].chunk == chunk
    every = int(sims[0].experiment.config["input"]["every"])
    for s in sims:
        s.step(every * 3)
    src = fam[1].sources()
    assert src.n * fam[1].n_links // fam[1].source.size > chunk  # several chunks
    assert fam[0].last_votes == fam[1].last_votes > 0
    a, b = (s.model.populations["omega"].state for s in sims)
    assert a.max() > 0
    np.testing.assert_array_equal(a, b)


FIXED_200 = ["populations.members.axis.bins=200", "populations.members.axis.range=[0, 199]"]


def test_run_rigid_names_a_members_axis_that_does_not_fit_the_records():
    # 300 records but a members axis fixed by hand at 200 bins (the shipped one is sized
    # from n_records): the records past the axis were never tested and run.errors() died
    # on a shape mismatch in precision_recall.
    with pytest.raises(NetsimError) as info:
        run_rigid(EXPERIMENTS["experiment1"], ["stimulus.n_points=300", *FIXED_200])
    err = info.value
    assert err.key == "populations.members.axis"
    assert "200 record bins" in str(err) and "300 records" in str(err)
    assert "bins: 300, range: [0, 299]" in str(err)


def test_netsim_run_refuses_more_records_than_members_bins(cli, tmp_path):
    # Caught when the network is built (the relation's check), before anything is written:
    # records past the members axis were silently never tested.
    out = tmp_path / "run"
    rc, _, err = cli("run", ROOT / "configs" / "experiment1.yaml", "--set",
                     "stimulus.n_points=300", *[a for o in FIXED_200 for a in ("--set", o)],
                     "--out", out, "--no-progress")
    assert rc == 2 and not out.exists()
    line = err.strip()
    assert "\n" not in line and "populations.members.axis" in line
    assert "200 record bins" in line and "300 records" in line
    assert "{bins: 300, range: [0, 299]}" in line

