"""The rim weight of great-circle votes (netsim.relations.rigid._rim_weight): random great
circles, counted once per bin of the projected (omega_y, omega_z) disc as the constraint
family counts them, cross bins near the rim far more often than at the centre; weighted,
the background is about even, so a blurred body peak is not lost to the rim."""

from __future__ import annotations

import numpy as np

from netsim.relations.rigid import _rim_weight
from netsim.rigid.rotation import great_circle


def _background(weighted: bool, bins: int = 129, n: int = 3000) -> tuple[float, float]:
    rng = np.random.default_rng(0)
    circles = great_circle(rng.normal(size=(n, 3)), n=int(np.pi * bins))  # folded
    H = np.zeros((bins, bins))
    step = 2.0 / (bins - 1)
    for c in circles:
        i = np.clip(np.round((c[:, 1] + 1) / step).astype(int), 0, bins - 1)
        j = np.clip(np.round((c[:, 2] + 1) / step).astype(int), 0, bins - 1)
        flat, first = np.unique(i * bins + j, return_index=True)  # one vote per bin
        w = _rim_weight(c[first, 0]) if weighted else np.ones(flat.size)
        np.add.at(H.ravel(), flat, w)
    y, z = np.meshgrid(np.linspace(-1, 1, bins), np.linspace(-1, 1, bins), indexing="ij")
    r = np.hypot(y, z)
    return float(H[r < 0.5].mean()), float(H[(r > 0.93) & (r < 0.985)].mean())


def test_random_circles_pile_up_at_the_rim_unless_weighted():
    centre, rim = _background(weighted=False)
    assert rim > 2.0 * centre
    centre_w, rim_w = _background(weighted=True)
    assert 0.6 < rim_w / centre_w < 1.4, (centre_w, rim_w)


def test_rim_weights_are_dyadic():
    w = _rim_weight(np.random.default_rng(1).uniform(0, 1, 1000))
    np.testing.assert_array_equal(w * 64, np.round(w * 64))
    assert w.min() >= 1 / 64 and w.max() <= 1.0
