"""The compiled pair terms give the spin relation's numpy numbers, bit for bit.

``rigid_magnitude_from_velocity_differences`` (the signed |Omega| of record pairs with
omega* known) computes each pair's lever and magnitude with numpy on the reference path
and with :func:`netsim.kernels.pairs.pair_terms` when its family runs with ``kernels:
numba`` (:func:`netsim.kernels.using`).  Here the relation's votes on both paths are
compared byte for byte on random records: positions and velocities over many magnitudes,
NaN and infinite values, records on top of each other (a zero lever: 0 / 0), records
paired with themselves, chunks of the records (positions among all), the band votes of a
declared velocity noise, and float32 records (which stay on the numpy path).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.relations import Axis, ReadoutValue, Sources, Space
from netsim.relations.rigid import rigid_magnitude_from_velocity_differences as spin

pytest.importorskip("netsim.kernels.pairs")  # needs numba
from netsim.kernels import using  # noqa: E402


def _space() -> Space:
    return Space((Axis("spin", -17.2, 17.2, 345),))


def _votes(src: Sources, params: dict, kernels: str) -> list[bytes]:
    with using(kernels):
        out = spin(src, _space(), params)
    out = out if isinstance(out, list) else [out]
    return [np.asarray(p, np.float64).tobytes() for v in out for p in v.points] + \
        [np.asarray(v.rows).tobytes() for v in out if v.rows is not None]


def _records(rng, n: int, scale: float, specials: list, dtype) -> list[np.ndarray]:
    cols = [rng.normal(0.0, scale, n) * 10.0 ** rng.integers(-3, 4, n) for _ in range(6)]
    if n > 3:  # two records on top of each other: a zero lever
        for c in cols[:3]:
            c[1] = c[0]
    for s in specials:
        cols[int(rng.integers(6))][int(rng.integers(n))] = s
    return [c.astype(dtype) for c in cols]


values = st.sampled_from([0.0, -0.0, 1e-300, -1e300, 1e200, np.nan, np.inf, -np.inf])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the specials overflow, on both paths
@settings(max_examples=60, deadline=None, derandomize=True)
@given(n=st.integers(1, 400), pairs=st.integers(1, 5), seed=st.integers(0, 2**31),
       scale=st.floats(1e-3, 1e3), noise=st.sampled_from([0.0, 0.0, 0.05]),
       specials=st.lists(values, max_size=5), chunk=st.booleans(),
       omega=st.tuples(st.floats(-1, 1), st.floats(-1, 1)))
def test_compiled_pair_terms_give_the_numpy_votes(n, pairs, seed, scale, noise, specials,
                                                  chunk, omega):
    rng = np.random.default_rng(seed)
    cols = _records(rng, n, scale, specials, np.float64)
    readout = ReadoutValue(("omega_y", "omega_z"), np.array([omega]), np.ones(1),
                           np.zeros((1, 2), int))
    params = {"omega": ["w"], "pairs": pairs, "seed": seed % 1000, "min_lever": 0.1,
              "velocity_noise": noise, "band": 2.0, "max_band": 0.5}
    whole = Sources(tuple(cols), (), np.ones(n), np.arange(n), {"w": readout})
    srcs = [whole]
    if chunk and n > 2:  # a chunk: its records' partners are among all of them
        a, b = sorted(int(i) for i in rng.integers(0, n, 2))
        b = max(b, a + 1)
        srcs.append(Sources(tuple(c[a:b] for c in cols), (), np.ones(b - a),
                            np.arange(a, b), {"w": readout}, whole, np.arange(a, b)))
    for src in srcs:
        ref = _votes(src, params, "numpy")
        assert _votes(src, params, "numba") == ref


def test_float32_records_stay_on_the_numpy_path():
    """The kernel is used only for float64 records (the numpy path's own dtypes): float32
    records give the numpy path's votes under either choice."""
    rng = np.random.default_rng(3)
    cols = _records(rng, 200, 1.0, [], np.float32)
    readout = ReadoutValue(("omega_y", "omega_z"), np.array([[0.3, -0.4]]), np.ones(1),
                           np.zeros((1, 2), int))
    params = {"omega": ["w"], "pairs": 4, "seed": 0, "min_lever": 0.1,
              "velocity_noise": 0.0, "band": 2.0, "max_band": 0.5}
    src = Sources(tuple(cols), (), np.ones(200), np.arange(200), {"w": readout})
    assert _votes(src, params, "numba") == _votes(src, params, "numpy")


def test_the_votes_are_the_pairs_magnitudes():
    """A body turning about z at 0.02 rad per frame: every pair votes signed_log(0.02)
    on both paths (the test would pass for two equal wrong answers otherwise)."""
    from netsim.relations.rigid import signed_log

    rng = np.random.default_rng(0)
    x = rng.normal(size=(3, 300))
    v = np.cross([0.0, 0.0, 0.02], x.T).T + np.array([[0.1], [0.2], [0.0]])
    readout = ReadoutValue(("omega_y", "omega_z"), np.array([[0.0, 1.0]]), np.ones(1),
                           np.zeros((1, 2), int))
    params = {"omega": ["w"], "pairs": 3, "seed": 1, "min_lever": 0.1,
              "velocity_noise": 0.0, "band": 2.0, "max_band": 0.5}
    src = Sources((*x, *v), (), np.ones(300), np.arange(300), {"w": readout})
    for kernels in ("numpy", "numba"):
        with using(kernels):
            pts = spin(src, _space(), params).points[0]
        ok = np.isfinite(pts)
        assert ok.mean() > 0.9
        np.testing.assert_allclose(pts[ok], signed_log(np.array(0.02)), rtol=1e-9)


# ------------------------------------------------------------ the pair method's axes


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the specials overflow, on both paths
@settings(max_examples=60, deadline=None, derandomize=True)
@given(n=st.integers(1, 300), seed=st.integers(0, 2**31), specials=st.lists(values, max_size=6),
       fine=st.booleans(), parallel=st.booleans())
def test_compiled_pair_axes_give_the_numpy_votes(n, seed, specials, fine, parallel):
    """``rotation_axis_from_accelerations`` (4.3)-(4.5) on both paths: random
    accelerations over many magnitudes, NaN and infinities, zero and parallel pairs
    (zero |a1 x a2|), the coarse space and the tangent space about a centre."""
    from netsim.relations.rigid import rotation_axis_from_accelerations as axes
    from netsim.rigid.rotation import pair_axes

    rng = np.random.default_rng(seed)
    cols = [rng.normal(size=n) * 10.0 ** rng.integers(-4, 5, n) for _ in range(6)]
    if n > 2:
        cols[0][0] = cols[1][0] = cols[2][0] = 0.0  # a vanishing acceleration
        for j in range(3):  # parallel accelerations
            cols[3 + j][1] = 2.0 * cols[j][1]
    if parallel:
        for j in range(3):
            cols[3 + j][:] = cols[j] * 3.0
    for s in specials:
        cols[int(rng.integers(6))][int(rng.integers(n))] = s
    readout = ReadoutValue(("omega_y", "omega_z"), np.array([[0.2, -0.3]]), np.ones(1),
                           np.zeros((1, 2), int))
    src = Sources(tuple(cols), (), np.ones(n), np.arange(n), {"c": readout})
    space = Space((Axis("a", -1.0, 1.0, 65), Axis("b", -1.0, 1.0, 65)))
    params = {"min_conditioning": 0.0, "max_conditioning": 1.0,
              "centre": ["c"] if fine else []}
    got = {}
    for kernels in ("numpy", "numba"):
        with using(kernels):
            got[kernels] = [np.asarray(p).tobytes() for p in axes(src, space, params).points]
    assert got["numba"] == got["numpy"]
    # and the kernel against pair_axes itself
    from netsim.kernels.pairs import axis_terms

    omega, weight = np.empty((n, 3)), np.empty(n)
    axis_terms(*cols, omega, weight)
    ref_omega, ref_weight = pair_axes(np.stack(cols[:3], -1), np.stack(cols[3:], -1))
    assert omega.tobytes() == ref_omega.tobytes()
    assert weight.tobytes() == ref_weight.tobytes()


@settings(max_examples=80, deadline=None, derandomize=True)
@given(n=st.integers(0, 200), seed=st.integers(0, 2**31),
       specials=st.lists(st.sampled_from([0.0, -0.0, np.nan, np.inf, -np.inf, 1e-300,
                                          -1e-8, np.exp(-16.0), -np.exp(-16.0)]),
                         max_size=8))
def test_the_compiled_signed_log_is_signed_log_bit_for_bit(n, seed, specials):
    """The spin axis coordinate over many magnitudes: below exp(-16) (clipped to 0), at
    it, zeros of both signs, NaN and infinities."""
    from netsim.kernels.pairs import signed_log_of
    from netsim.relations.rigid import signed_log

    rng = np.random.default_rng(seed)
    m = rng.normal(size=n) * 10.0 ** rng.integers(-12, 6, n)
    for s in specials:
        if n:
            m[int(rng.integers(n))] = s
    out = np.empty(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        signed_log_of(m, np.log(np.abs(m)), out)
        want = signed_log(m)
    assert out.tobytes() == want.tobytes()
