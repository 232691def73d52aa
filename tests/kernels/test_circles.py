"""The compiled great-circle votes give the axis constraints' numpy numbers, bit for bit.

``rotation_axis_from_velocity_differences`` and ``rotation_axis_great_circle`` vote every
record's half circle of axes into the coarse space; with ``kernels: numba`` the samples'
chart coordinates come from :func:`netsim.kernels.circles.circle_chart`, on the reference
path from numpy's (N, k, 3) arrays.  Here both paths' votes are compared byte for byte on
random records over many magnitudes, with zero differences (records paired with
themselves or moving alike), vectors along the basis axes and in the fold's plane
(omega_x = 0 ties), in the orthographic plane and the equal-area chart with and without
rim_band.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.relations import RELATIONS, Axis, Sources, Space

pytest.importorskip("netsim.kernels.circles")  # needs numba
from netsim.kernels import using  # noqa: E402

ORTHOGRAPHIC = Space((Axis("omega_y", -1.0, 1.0, 129), Axis("omega_z", -1.0, 1.0, 129)))
EQUAL_AREA = Space((Axis("lambert_y", -1.48, 1.48, 135), Axis("lambert_z", -1.48, 1.48, 135)))


def _params(name: str, **overrides) -> dict:
    params = {k: node.default for k, node in RELATIONS[name].params.items()}
    return {**params, **overrides}


def _votes(name: str, src: Sources, space: Space, params: dict, kernels: str) -> list[bytes]:
    with using(kernels):
        out = RELATIONS[name].fn(src, space, params)
    out = out if isinstance(out, list) else [out]
    return [np.asarray(p, np.float64).tobytes() for v in out for p in v.points]


def _columns(rng, n: int, specials: int) -> list[np.ndarray]:
    cols = [rng.normal(0.0, 1.0, n) * 10.0 ** rng.integers(-3, 3, n) for _ in range(3)]
    for _ in range(specials):  # axis-aligned vectors and vectors with a zero x component
        i = int(rng.integers(n))
        c = int(rng.integers(3))
        for j in range(3):
            if j != c:
                cols[j][i] = 0.0
        cols[0][int(rng.integers(n))] = 0.0
    if n > 2:  # two records moving alike: a zero difference
        for c in cols:
            c[1] = c[0]
    return cols


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(0, 2**31), st.integers(1, 300), st.sampled_from(["orthographic",
       "equal_area", "rim_band"]), st.integers(1, 3), st.integers(0, 20))
def test_velocity_difference_circles_are_the_numpy_bits(seed, n, chart, pairs, specials):
    rng = np.random.default_rng(seed)
    src = Sources(tuple(_columns(rng, n, specials)), (), np.ones(n), np.arange(n))
    space = ORTHOGRAPHIC if chart == "orthographic" else EQUAL_AREA
    params = _params("rotation_axis_from_velocity_differences", pairs=pairs, seed=seed % 97,
                     rim_band=0.08 if chart == "rim_band" else 0.0)
    name = "rotation_axis_from_velocity_differences"
    numpy_votes = _votes(name, src, space, params, "numpy")
    assert _votes(name, src, space, params, "numba") == numpy_votes
    # the votes are numbers where some pair differs (records 0 and 1 move alike, and a
    # record paired with itself casts no circle)
    if n >= 8:
        assert np.isfinite(np.frombuffer(numpy_votes[0], np.float64)).any()


@settings(max_examples=15, deadline=None, derandomize=True)
@given(st.integers(0, 2**31), st.integers(1, 200), st.booleans())
def test_acceleration_circles_are_the_numpy_bits(seed, n, equal_area):
    rng = np.random.default_rng(seed)
    src = Sources(tuple(_columns(rng, n, 5) + _columns(rng, n, 5)), (), np.ones(n),
                  np.arange(n))
    space = EQUAL_AREA if equal_area else ORTHOGRAPHIC
    params = _params("rotation_axis_great_circle")
    name = "rotation_axis_great_circle"
    assert _votes(name, src, space, params, "numba") == _votes(name, src, space, params,
                                                                "numpy")


def test_the_compiled_circle_is_perpendicular_to_its_vector_and_folded():
    # an independent check of what both paths compute: every sample w of the circle of d
    # has w . d = 0, |w| = 1 and omega_x >= 0, and its chart point is that w's
    from netsim.kernels.circles import circle_chart
    from netsim.rigid.rotation import equal_area_to_omega, great_circle_basis

    rng = np.random.default_rng(3)
    d = rng.normal(size=(50, 3))
    e1, e2 = great_circle_basis(d)
    th = np.pi * np.arange(64) / 64
    y, z = np.empty((50, 64)), np.empty((50, 64))
    circle_chart(e1, e2, np.cos(th), np.sin(th), np.ones(50, bool), True, 0.0, y, z, y, z)
    w, inside = equal_area_to_omega(np.stack([y, z], -1))
    assert inside.all()
    assert np.abs(np.einsum("nkc,nc->nk", w, d / np.linalg.norm(d, axis=1)[:, None])).max() < 1e-12
    assert (w[..., 0] >= -1e-12).all()  # folded (to rounding at the rim)
