"""Unit functions (p_unit, threshold, winner_take_all, brightness derivatives' frame window)
against recurrences and loops written by hand.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import hs_config, make_sim, out, set_field

import netsim
from netsim.errors import NetsimError

# ---------------------------------------------------------------- unit functions


def test_p_unit_recurrence(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: p
        retina: [4, 5]
        populations:
          x: {kind: retinotopic, fields: [output]}
          p:
            kind: retinotopic
            unit: {function: p_unit, beta: 0.8, decay: 0.1, min: -1.0, max: 2.0}
            sites: {input: {}, bias: {}}
        links:
          xin: {kind: one_to_one, from: x, to: p.input, weight: 0.5}
          xbias: {kind: one_to_one, from: x, to: p.bias, weight: -0.25}
        """)
    x = rng.uniform(-3.0, 6.0, (4, 5))
    set_field(sim, "x", "output", x)
    pot = np.zeros_like(x)
    for _ in range(8):
        sim.step()
        pot = 0.9 * pot + 0.8 * (0.5 * x - 0.25 * x)
        np.testing.assert_allclose(out(sim, "p", "potential"), pot, rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(out(sim, "p"), np.clip(pot, -1.0, 2.0), rtol=1e-13,
                                   atol=1e-15)
    assert (out(sim, "p") == 2.0).any() and (out(sim, "p") == -1.0).any()


def test_threshold_unit(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: th
        retina: [6, 6]
        populations:
          x: {kind: retinotopic, fields: [output]}
          t:
            kind: retinotopic
            unit: {function: threshold, theta: 0.2, high: 5.0, low: -1.0}
            sites: {input: {}}
          always:
            kind: retinotopic
            unit: {function: threshold, theta: -1.0, high: 3.0}
        links:
          xin: {kind: one_to_one, from: x, to: t.input}
        """)
    x = rng.uniform(-1.0, 1.0, (6, 6))
    x[0, 0] = 0.2  # >= theta is high
    set_field(sim, "x", "output", x)
    sim.step()
    assert np.array_equal(out(sim, "t", "potential"), x)
    assert np.array_equal(out(sim, "t"), np.where(x >= 0.2, 5.0, -1.0))
    assert out(sim, "t")[0, 0] == 5.0
    # A stateless population without sites still computes once: 0 >= -1 is high.
    assert np.array_equal(out(sim, "always"), np.full((6, 6), 3.0))


def _wta_by_hand(x, r):
    """Keep x[i] where no unit within the (2r+1)-box (inside the array) is higher."""
    want = np.zeros_like(x)
    for idx in np.ndindex(x.shape):
        box = tuple(slice(max(0, i - r), i + r + 1) for i in idx)
        want[idx] = x[idx] if x[idx] >= x[box].max() else 0.0
    return want


@pytest.mark.parametrize("radius", [1, 2])
def test_winner_take_all_on_input(tmp_path, rng, radius):
    sim = make_sim(tmp_path, f"""
        name: wta
        populations:
          x:
            kind: parameter
            axes: [{{name: a, range: [0, 1], bins: 9}}, {{name: b, range: [0, 1], bins: 8}}]
          w:
            kind: parameter
            axes: [{{name: a, range: [0, 1], bins: 9}}, {{name: b, range: [0, 1], bins: 8}}]
            fields: [output]
            unit: {{function: winner_take_all, radius: {radius}}}
            sites: {{input: {{}}}}
        links:
          xin: {{kind: one_to_one, from: x, to: w.input}}
        """)
    x = rng.integers(0, 6, (9, 8)).astype(float)  # ties are kept
    set_field(sim, "x", "output", x)
    sim.step()
    got = out(sim, "w")
    assert np.array_equal(got, _wta_by_hand(x, radius))
    assert 0 < np.count_nonzero(got) < x.size


def test_winner_take_all_competes_on_its_own_output(tmp_path, rng):
    sim = make_sim(tmp_path, """
        name: wta
        populations:
          w:
            kind: value
            axis: {name: a, range: [0, 1], bins: 30}
            fields: [output]
            unit: {function: winner_take_all, radius: 2}
        """)
    v = rng.random(30)
    set_field(sim, "w", "output", v)
    for _ in range(3):
        sim.step()
        v = _wta_by_hand(v, 2)
        assert np.array_equal(out(sim, "w"), v)
    assert np.count_nonzero(v) >= 1


def test_one_frame_window_is_a_user_error(tmp_path):
    sim = netsim.load(hs_config(tmp_path), ["input.fields=[f0]",
                                            "links.frames_in.fields=[f0]"])
    with pytest.raises(NetsimError, match="at least two frames; found 1") as info:
        sim.step(1)
    assert info.value.key == "populations.gradient.sites.frames"
