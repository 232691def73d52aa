"""Mask links: each rule cuts the links a per-unit loop says it cuts, a mean site renormalises
over the enabled links, and masks act from the previous state (synchronously).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import AVG8, make_sim, mask_net, out, set_field


def _masked_mean_by_hand(x, marked, rule):
    offsets, weights = AVG8
    H, W = x.shape
    want = np.zeros_like(x)
    for i, j in itertools.product(range(H), range(W)):
        num = den = 0.0
        for (dr, dc), w in zip(offsets, weights):
            a, b = i + dr, j + dc
            if not (0 <= a < H and 0 <= b < W):
                continue
            t, s = marked[i, j], marked[a, b]
            ok = {"same": t == s, "both": t and s, "target": t, "source": s}[rule]
            if ok:
                num += w * x[a, b]
                den += w
        want[i, j] = num / den if den else 0.0
    return want


@pytest.mark.parametrize("rule", ["same", "both", "target", "source"])
def test_mask_cuts_links_and_mean_renormalises(tmp_path, rng, rule):
    sim = make_sim(tmp_path, mask_net(rule))
    x = rng.random((6, 7))
    marked = np.zeros((6, 7), bool)
    marked[:, :3] = True
    marked[4:, 5] = True
    set_field(sim, "x", "output", x)
    set_field(sim, "marks", "output", marked.astype(float))
    sim.step()
    # Step 1 still used every link: masks act from the previous state, synchronously.
    np.testing.assert_allclose(out(sim, "y"), _masked_mean_by_hand(x, np.ones_like(marked),
                                                                    "same"), rtol=1e-14)
    sim.step()
    np.testing.assert_allclose(out(sim, "y"), _masked_mean_by_hand(x, marked, rule),
                               rtol=1e-14, atol=1e-15)
    enabled = {(lk.source_index, lk.enabled) for lk in sim.inspect("y", (0, 2)).links}
    if rule == "same":  # unit (0, 2) is marked: its links to column 3 are cut
        assert ((0, 3), False) in enabled and ((0, 1), True) in enabled
