"""The compiled terms of recursive filtering give ``rigid_membership``'s numpy votes.

With ``kernels: numba`` the membership test (4.6) takes its per-record terms (the
predicted velocities, their deviations from their mean, the residuals) from
:mod:`netsim.kernels.membership`; the means over all records stay numpy's.  Here the
relation's votes on both paths are compared byte for byte for a found motion given
directly (the estimate the readouts would give, so that only the membership test is
under test): random records over many magnitudes, NaN and infinite values, both scales,
the speed floor and the velocity-noise floor, chunks of the records (the scale over all
of them), and float32 records, which stay on the numpy path.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import netsim.relations.rigid as rigid
from netsim.relations import Axis, Sources, Space

pytest.importorskip("netsim.kernels.membership")  # needs numba
from netsim.kernels import using  # noqa: E402


def _votes(src: Sources, params: dict, est, kernels: str) -> bytes:
    whole = src.everyone()[0]
    rho_all = np.stack(whole.values[0:3], axis=-1) - np.asarray(params["origin0"], float)
    n = whole.n
    space = Space((Axis("record", 0.0, float(max(n - 1, 1)), max(n, 1)),))
    with pytest.MonkeyPatch.context() as mp, using(kernels):
        mp.setattr(rigid, "_estimate", lambda s, p: (est, whole, rho_all, None))
        out = rigid.rigid_membership(src, space, params)
    return np.asarray(out.points[0]).tobytes()


values = st.sampled_from([0.0, -0.0, 1e-300, -1e300, 1e200, np.nan, np.inf, -np.inf])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the specials overflow, on both paths
@settings(max_examples=60, deadline=None, derandomize=True)
@given(n=st.integers(1, 300), seed=st.integers(0, 2**31), scale=st.floats(1e-3, 1e3),
       kind=st.sampled_from(["spread", "rms_speed"]), floor=st.sampled_from([0.0, 0.002]),
       noise=st.sampled_from([0.0, 0.05]), specials=st.lists(values, max_size=5),
       chunk=st.booleans(), rigid_share=st.floats(0.0, 1.0))
def test_compiled_membership_gives_the_numpy_votes(n, seed, scale, kind, floor, noise,
                                                   specials, chunk, rigid_share):
    rng = np.random.default_rng(seed)
    Omega, v_T = rng.normal(0, 0.05, 3), rng.normal(0, 0.05, 3)
    x = rng.normal(0.0, scale, (n, 3))
    v = v_T + np.cross(Omega, x) + rng.normal(0, 0.01 * scale, (n, 3))
    other = rng.random(n) > rigid_share  # the rest move at random
    v[other] = rng.normal(0, scale, (int(other.sum()), 3))
    cols = [*x.T.copy(), *v.T.copy(), np.zeros(n)]
    for s in specials:
        cols[int(rng.integers(6))][int(rng.integers(n))] = s
    params = {"origin0": list(rng.normal(size=3)), "tolerance": 0.02, "scale": kind,
              "speed_floor": floor, "velocity_noise": noise}
    est = SimpleNamespace(Omega=Omega, v_T=v_T)
    whole = Sources(tuple(cols), (), np.ones(n), np.arange(n), {})
    srcs = [whole]
    if chunk and n > 2:
        a, b = sorted(int(i) for i in rng.integers(0, n, 2))
        b = max(b, a + 1)
        srcs.append(Sources(tuple(c[a:b] for c in cols), (), np.ones(b - a),
                            np.arange(a, b), {}, whole, np.arange(a, b)))
    for src in srcs:
        ref = _votes(src, params, est, "numpy")
        assert _votes(src, params, est, "numba") == ref


def test_the_members_are_the_rigid_records_on_both_paths():
    """300 records of one rigid motion and 100 moving at random: the 300 vote their own
    index on both paths (equal wrong answers would pass the bit test)."""
    rng = np.random.default_rng(8)
    Omega, v_T = np.array([0.0, 0.03, 0.04]), np.array([0.01, 0.0, -0.02])
    x = rng.normal(size=(400, 3))
    v = v_T + np.cross(Omega, x)
    v[300:] = rng.normal(0, 0.1, (100, 3))
    src = Sources((*x.T.copy(), *v.T.copy(), np.zeros(400)), (), np.ones(400),
                  np.arange(400), {})
    params = {"origin0": [0.0, 0.0, 0.0], "tolerance": 0.02, "scale": "spread",
              "speed_floor": 0.0, "velocity_noise": 0.0}
    est = SimpleNamespace(Omega=Omega, v_T=v_T)
    for kernels in ("numpy", "numba"):
        got = np.frombuffer(_votes(src, params, est, kernels))
        assert np.array_equal(np.flatnonzero(np.isfinite(got)), np.arange(300))
        assert np.array_equal(got[:300], np.arange(300.0))


def test_float32_records_stay_on_the_numpy_path():
    rng = np.random.default_rng(1)
    cols = [rng.normal(size=60).astype(np.float32) for _ in range(7)]
    src = Sources(tuple(cols), (), np.ones(60), np.arange(60), {})
    params = {"origin0": [0.0, 0.0, 0.0], "tolerance": 0.5, "scale": "spread",
              "speed_floor": 0.0, "velocity_noise": 0.0}
    est = SimpleNamespace(Omega=np.array([0.1, 0.0, 0.0]), v_T=np.zeros(3))
    assert _votes(src, params, est, "numba") == \
        _votes(src, params, est, "numpy")


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@settings(max_examples=60, deadline=None, derandomize=True)
@given(n=st.integers(1, 400), seed=st.integers(0, 2**31), scale=st.floats(1e-3, 1e3),
       specials=st.lists(values, max_size=4))
def test_the_spread_terms_give_velocity_spread_bit_for_bit(n, seed, scale, specials):
    """The scale itself (whose last bit seldom moves a mark): ``velocity_spread`` and the
    RMS speed of the predicted velocities from the compiled terms and numpy's means,
    the bits of the numpy path's."""
    from netsim.kernels.membership import spread_terms
    from netsim.rigid.filtering import velocity_spread
    from netsim.rigid.motion import rigid_velocity

    rng = np.random.default_rng(seed)
    x = rng.normal(0.0, scale, (n, 3)) * 10.0 ** rng.integers(-3, 4, (n, 1))
    for s in specials:
        x[int(rng.integers(n)), int(rng.integers(3))] = s
    origin0, Omega, v_T = rng.normal(size=3), rng.normal(0, 0.05, 3), rng.normal(0, 0.05, 3)
    dev, sq = spread_terms(*x.T.copy(), origin0, Omega, v_T)
    predicted = rigid_velocity(x - origin0, np.zeros(3), v_T, Omega)
    got = max(float(np.sqrt(np.mean(dev))), 1e-9 * float(np.sqrt(np.mean(sq))))
    want = velocity_spread(predicted)
    assert np.array(got).tobytes() == np.array(want).tobytes() or (np.isnan(got) and np.isnan(want))
    rms = float(np.sqrt(np.mean(np.sum(predicted ** 2, axis=1))))
    assert np.array(float(np.sqrt(np.mean(sq)))).tobytes() == np.array(rms).tobytes() or \
        (np.isnan(rms) and np.isnan(np.sqrt(np.mean(sq))))


@settings(max_examples=100, deadline=None, derandomize=True)
@given(n=st.integers(0, 300), seed=st.integers(0, 2**31),
       specials=st.lists(st.sampled_from([0.0, -0.0, np.nan, np.inf, -np.inf, 1e300, -1e300]),
                         max_size=8))
def test_the_compiled_centroid_is_finite_mean3_bit_for_bit(n, seed, specials):
    """The records' centroid (the centroid-origin spaces' and the estimate's): rows with a
    non-finite value left out, -0.0 first values kept (cumsum starts from the first), no
    finite row at all."""
    from netsim.kernels.membership import finite_mean3 as compiled
    from netsim.rigid.vec import finite_mean3

    rng = np.random.default_rng(seed)
    cols = [rng.normal(size=n) * 10.0 ** rng.integers(-5, 6, n) for _ in range(3)]
    for s in specials:
        if n:
            cols[int(rng.integers(3))][int(rng.integers(n))] = s
    with np.errstate(over="ignore", invalid="ignore"):
        want = finite_mean3(cols)
        got = compiled(*cols)
    assert got.tobytes() == want.tobytes()


def test_the_compiled_centroid_keeps_the_sign_of_a_zero_sum():
    """cumsum's first value is the first element itself: one record at -0.0 has the
    centroid -0.0 (0.0 + -0.0 would be +0.0), and NaN rows do not count."""
    from netsim.kernels.membership import finite_mean3 as compiled
    from netsim.rigid.vec import finite_mean3

    cols = [np.array([np.nan, -0.0, -0.0]), np.array([1.0, -0.0, 0.0]), np.zeros(3)]
    assert np.signbit(finite_mean3(cols)[0])
    assert compiled(*cols).tobytes() == finite_mean3(cols).tobytes()


def test_the_numba_path_takes_the_compiled_terms():
    """Under ``kernels: numba`` the membership test and the centroid use their twins
    (the bit tests would pass were they never called); float32 records do not."""
    import netsim.kernels.membership as membership

    calls = []
    with pytest.MonkeyPatch.context() as mp:
        for name in ("spread_terms", "member_index", "finite_mean3"):
            real = getattr(membership, name)
            mp.setattr(membership, name,
                       lambda *a, _r=real, _n=name: calls.append(_n) or _r(*a))
        rng = np.random.default_rng(3)
        x = rng.normal(size=(50, 3))
        src = Sources((*x.T.copy(), *x.T.copy(), np.zeros(50)), (), np.ones(50),
                      np.arange(50), {})
        params = {"origin0": [0.0, 0.0, 0.0], "tolerance": 0.02, "scale": "spread",
                  "speed_floor": 0.0, "velocity_noise": 0.0}
        est = SimpleNamespace(Omega=np.array([0.0, 0.0, 0.1]), v_T=np.zeros(3))
        _votes(src, params, est, "numpy")
        assert calls == []
        _votes(src, params, est, "numba")
        assert calls == ["spread_terms", "member_index"]
        calls.clear()
        with using("numba"):
            rigid._centroid(src.values[0:3])
        assert calls == ["finite_mean3"]
