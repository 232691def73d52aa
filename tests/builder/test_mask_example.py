"""The shipped example of a mask on a constraint family: networks/foe_hs_masked.yaml."""

from __future__ import annotations

import numpy as np
import pytest

import netsim
from netsim.relations import Sources


@pytest.mark.slow
def test_slow_vectors_cast_no_line_vote_and_the_foe_improves():
    masked = netsim.load("configs/foe_motorcycle_hs_masked.yaml")
    masked.run(masked.experiment.config["run"]["steps"])
    plain = netsim.load("configs/foe_motorcycle_hs.yaml")
    plain.run(plain.experiment.config["run"]["steps"])
    fam = masked.model.links["line_votes"]
    speed = np.hypot(masked["flow"].field("u"), masked["flow"].field("v"))
    # The bits are the speeds' marks (the flow has settled: one step behind changes none).
    assert fam.enabled.tolist() == (speed >= 0.25).tolist()
    assert 0.1 < 1 - fam.enabled.mean() < 0.4
    # The family's votes are those of the same family over the fast vectors only.
    src = fam.sources(ignore_mask=True)
    keep = fam.enabled.reshape(-1)[src.index]
    only = Sources(tuple(v[keep] for v in src.values), tuple(c[keep] for c in src.coords),
                   src.weight[keep], src.index[keep], src.readouts)
    np.testing.assert_array_equal(fam.votes(), fam.votes(only))
    err = {}
    for name, sim in (("masked", masked), ("plain", plain)):
        best = sim.model.readouts["foe_star"].read().best
        err[name] = float(np.hypot(best[0] - 80.0, best[1] - 55.0))
    assert err["masked"] < 0.55 and err["masked"] < err["plain"]
