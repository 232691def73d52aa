"""The compiled line terms give the (|Omega|, v_Tk) relation's numpy votes, bit for bit.

``rigid_translation_component`` (4.7) turns each record into a line of the (|Omega|,
v_Tk) plane and splits the lines into those sampled along |Omega| and those sampled
along v_Tk; with ``kernels: numba`` it computes the two groups' rows and terms in one
compiled pass (:func:`netsim.kernels.lines.translation_line_terms`).  Here both paths'
votes (every term of every lazy point and the rows of each group) are compared byte for
byte, every NaN taken as one (a NaN point casts no vote), on random records over many
magnitudes with NaN, infinite and huge values, for each component, with and without
|Omega| relative to a spin maximum, with and without a centre (the finer spaces), about
a fixed origin and about the records' centroid; and float32 records stay on the numpy
path.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.relations import Axis, Outer, ReadoutValue, Sources, Space
from netsim.relations.rigid import rigid_translation_component as translation
from netsim.relations.rigid import signed_log

pytest.importorskip("netsim.kernels.lines")  # needs numba
from netsim.kernels import using  # noqa: E402


def _readout(values) -> ReadoutValue:
    values = np.atleast_2d(np.asarray(values, float))
    return ReadoutValue(tuple(f"a{j}" for j in range(values.shape[1])), values,
                        np.ones(1), np.zeros(values.shape, int))


def _bits(a) -> bytes:
    """The bytes of ``a`` with every NaN made the same NaN: the sign of a NaN term differs
    between numpy's negation and the compiled one, and a NaN point casts no vote (the
    family drops it), so only where the NaNs are is compared there."""
    a = np.array(a, np.float64)
    a[np.isnan(a)] = np.nan
    return a.tobytes()


def _votes(src: Sources, space: Space, params: dict, kernels: str) -> list[bytes]:
    with using(kernels):
        out = translation(src, space, params)
    out = out if isinstance(out, list) else [out]
    blobs = []
    for v in out:
        for p in v.points:
            if isinstance(p, Outer):
                blobs += [_bits(t) for pair in p.terms for t in pair]
            else:
                blobs.append(_bits(p))
        blobs.append(b"rows" + np.asarray(v.rows if v.rows is not None else []).tobytes())
    return blobs


values = st.sampled_from([0.0, -0.0, 1e-300, -1e300, 1e200, np.nan, np.inf, -np.inf])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # the specials overflow, on both paths
@settings(max_examples=80, deadline=None, derandomize=True)
@given(n=st.integers(1, 300), seed=st.integers(0, 2**31), scale=st.floats(1e-3, 1e3),
       component=st.sampled_from(["x", "y", "z"]), scaled=st.booleans(),
       centred=st.booleans(), origin=st.sampled_from(["fixed", "centroid"]),
       specials=st.lists(values, max_size=6),
       omega=st.tuples(st.floats(-0.7, 0.7), st.floats(-0.7, 0.7)),
       spin=st.floats(-17.0, 17.0), steps=st.tuples(st.floats(1e-4, 1.0), st.floats(1e-4, 1.0)))
def test_compiled_line_terms_give_the_numpy_votes(n, seed, scale, component, scaled, centred,
                                                  origin, specials, omega, spin, steps):
    rng = np.random.default_rng(seed)
    cols = [rng.normal(0.0, scale, n) * 10.0 ** rng.integers(-3, 4, n) for _ in range(7)]
    for s in specials:
        cols[int(rng.integers(6))][int(rng.integers(n))] = s
    readouts = {"w": _readout(omega), "M": _readout([spin]),
                "T": _readout(rng.normal(size=2))}
    params = {"component": component, "omega": ["w"], "magnitude": ["M"] if scaled else [],
              "centre": ["T"] if centred else [], "origin": origin,
              "origin0": list(rng.normal(size=3)), "translation": [],
              "translation_fine": [], "translation_origin": "fixed", "reference_time": 0.0}
    (sx, sy) = steps
    space = Space((Axis("magnitude", -64 * sx, 64 * sx, 129),
                   Axis("v", -64 * sy, 64 * sy, 129)))
    src = Sources(tuple(cols), (), np.ones(n), np.arange(n), readouts)
    assert _votes(src, space, params, "numba") == _votes(src, space, params, "numpy")


def test_the_lines_meet_at_the_motion_on_both_paths():
    """Records of one rigid motion (v = v_T + |Omega| omega x rho): every line of the
    v_Ty space passes through (|Omega|, v_Ty), on both paths (two equal wrong answers
    would pass the bit test)."""
    rng = np.random.default_rng(2)
    x = rng.normal(size=(300, 3))
    w, mag, v_T = np.array([0.0, 0.6, 0.8]), 0.05, np.array([0.01, -0.02, 0.03])
    v = v_T + mag * np.cross(w, x)
    # omega from the (omega_y, omega_z) readout: the folded unit axis (0.0, 0.6, 0.8).
    readouts = {"w": _readout([0.6, 0.8])}
    params = {"component": "y", "omega": ["w"], "magnitude": [], "centre": [],
              "origin": "fixed", "origin0": [0.0, 0.0, 0.0], "translation": [],
              "translation_fine": [], "translation_origin": "fixed", "reference_time": 0.0}
    space = Space((Axis("magnitude", -0.1, 0.1, 201), Axis("v", -0.1, 0.1, 201)))
    src = Sources((*x.T, *v.T, np.zeros(300)), (), np.ones(300), np.arange(300), readouts)
    for kernels in ("numpy", "numba"):
        with using(kernels):
            by_x, by_y = translation(src, space, params)
        # By X: Y = a0 + a1 X through (mag, v_Ty); by Y: X = a0 + a1 Y through it.
        (a0, _), (a1, _) = by_x.points[1].terms
        np.testing.assert_allclose(a0 + a1 * mag, v_T[1], atol=1e-12)
        (c0, _), (c1, _) = by_y.points[0].terms
        np.testing.assert_allclose(c0 + c1 * v_T[1], mag, atol=1e-12)
        assert len(by_x.rows) + len(by_y.rows) == 300


def test_float32_records_stay_on_the_numpy_path():
    rng = np.random.default_rng(4)
    cols = [rng.normal(size=50).astype(np.float32) for _ in range(7)]
    readouts = {"w": _readout([0.2, -0.1]), "M": _readout([signed_log(np.array(0.03))])}
    params = {"component": "z", "omega": ["w"], "magnitude": ["M"], "centre": [],
              "origin": "centroid", "origin0": [0.0, 0.0, 0.0], "translation": [],
              "translation_fine": [], "translation_origin": "fixed", "reference_time": 0.0}
    space = Space((Axis("m", -2.0, 2.0, 65), Axis("v", -1.0, 1.0, 65)))
    src = Sources(tuple(cols), (), np.ones(50), np.arange(50), readouts)
    assert _votes(src, space, params, "numba") == _votes(src, space, params, "numpy")


def test_the_numba_path_takes_the_compiled_terms(monkeypatch):
    """The bit test would pass if the twin were never called: under ``kernels: numba``
    the relation calls it (once), under numpy not."""
    import netsim.kernels.lines as lines

    calls = []
    real = lines.translation_line_terms
    monkeypatch.setattr(lines, "translation_line_terms",
                        lambda *a: calls.append(1) or real(*a))
    rng = np.random.default_rng(0)
    cols = [rng.normal(size=20) for _ in range(7)]
    params = {"component": "x", "omega": ["w"], "magnitude": [], "centre": [],
              "origin": "fixed", "origin0": [0.0, 0.0, 0.0], "translation": [],
              "translation_fine": [], "translation_origin": "fixed", "reference_time": 0.0}
    space = Space((Axis("m", -1.0, 1.0, 17), Axis("v", -1.0, 1.0, 17)))
    src = Sources(tuple(cols), (), np.ones(20), np.arange(20), {"w": _readout([0.3, 0.1])})
    _votes(src, space, params, "numpy")
    assert calls == []
    _votes(src, space, params, "numba")
    assert calls == [1]
