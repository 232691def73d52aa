"""cross3 and norm3 give np.cross and np.linalg.norm(axis=-1) bit for bit (netsim/rigid/vec.py).

Random 3-vectors at every scale (underflow and overflow of the products), with NaN,
infinities and signed zeros, broadcast as the rigid code calls them: one vector against
many, many against many, and stacked leading axes.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.rigid.vec import cross3, finite_mean3, norm3

special = st.sampled_from([0.0, -0.0, np.nan, np.inf, -np.inf, 1e-310, 1e300])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 300),
       scale=st.sampled_from([1e-200, 1e-3, 1.0, 1e3, 1e160]),
       specials=st.lists(special, max_size=8))
def test_cross3_and_norm3_equal_numpy_bit_for_bit(seed, n, scale, specials):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, 3)) * scale
    b = rng.normal(size=(n, 3)) * rng.choice([scale, 1.0])
    for s in specials:
        (a if rng.random() < 0.5 else b)[rng.integers(n), rng.integers(3)] = s
    with np.errstate(all="ignore"):
        for x, y in ((a, b), (a[0], b), (a, b[-1]), (a[0], b[-1]),
                     (a[:, None, :], b[None, : min(n, 7), :])):
            want, got = np.cross(x, y), cross3(x, y)
            assert got.shape == want.shape and got.dtype == want.dtype
            assert got.tobytes() == want.tobytes()
        for x in (a, b, a[0], a.reshape(n, 1, 3)):
            want, got = np.linalg.norm(x, axis=-1), norm3(x)
            assert np.shape(got) == np.shape(want)
            assert np.asarray(got).tobytes() == np.asarray(want).tobytes()


def test_a_reordered_sum_would_be_seen():
    """The bit comparison is strict enough to tell another order of the same sum."""
    x = np.random.default_rng(3).normal(size=(1000, 3))
    other = np.sqrt(x[:, 2] * x[:, 2] + x[:, 1] * x[:, 1] + x[:, 0] * x[:, 0])
    assert norm3(x).tobytes() == np.linalg.norm(x, axis=-1).tobytes()
    assert (other != np.linalg.norm(x, axis=-1)).any()


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 300),
       scale=st.sampled_from([1e-200, 1e-3, 1.0, 1e3, 1e160]),
       specials=st.lists(special, max_size=4))
def test_velocity_spread_equals_the_axis_sums_bit_for_bit(seed, n, scale, specials):
    """velocity_spread sums the three components column by column: the bits of its
    former ``np.sum(.., axis=-1)`` of the (N, 3) arrays."""
    from netsim.rigid.filtering import velocity_spread

    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3)) * scale + rng.normal(size=3) * scale
    for s in specials:
        v[rng.integers(n), rng.integers(3)] = s
    with np.errstate(all="ignore"):
        spread = float(np.sqrt(np.mean(np.sum((v - v.mean(axis=0)) ** 2, axis=-1))))
        speed = float(np.sqrt(np.mean(np.sum(v * v, axis=-1))))
        want = max(spread, 1e-9 * speed)
        got = velocity_spread(v)
    assert np.float64(got).tobytes() == np.float64(want).tobytes()
    for x in (v[::2], v.T.copy().T):  # strided rows and columns
        with np.errstate(all="ignore"):
            ref = max(float(np.sqrt(np.mean(np.sum((x - x.mean(axis=0)) ** 2, axis=-1)))),
                      1e-9 * float(np.sqrt(np.mean(np.sum(x * x, axis=-1)))))
            assert np.float64(velocity_spread(x)).tobytes() == np.float64(ref).tobytes()


def test_finite_mean3_is_the_stacked_rows_mean_bit_for_bit():
    rng = np.random.default_rng(3)
    for n, holes in ((1, 0), (7, 2), (100_003, 50), (4096, 0)):
        cols = [rng.standard_normal(n) * 10 ** rng.uniform(-3, 3) + rng.uniform(-5, 5)
                for _ in range(3)]
        for _ in range(holes):
            cols[rng.integers(3)][rng.integers(n)] = rng.choice([np.nan, np.inf, -np.inf])
        x = np.stack(cols, axis=-1)
        x = x[np.all(np.isfinite(x), axis=1)]
        want = x.mean(axis=0) if len(x) else np.zeros(3)
        assert np.array_equal(finite_mean3(cols).view(np.uint64), want.view(np.uint64))
