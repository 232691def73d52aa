"""``region_moving``: the records of the depth regions that move as a whole.

The gates' prior of ``networks/combined_bodies_moving.yaml``.  Checked against a count
done here region by region with plain Python (random labels, speeds with NaN and ties
at the threshold, any fraction), and on a scene: a body's region moves, the static
wall's fringe does not.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from netsim.builder.builder import build
from netsim.builder.context import UnitContext
from netsim.builder.units.consistency import region_moving
from netsim.spec.network import network_from_data


def _unit(speed: np.ndarray, region: np.ndarray, threshold: float, fraction: float):
    h, w = speed.shape
    model = build(network_from_data({"name": "m", "retina": [h, w], "populations": {
        "rec": {"kind": "retinotopic", "fields": ["speed", "region"]},
        "mv": {"kind": "retinotopic", "fields": ["potential", "output", "still"],
               "unit": {"function": "region_moving", "threshold": threshold,
                        "fraction": fraction},
               "sites": {"speed": {}, "region": {}}}},
        "links": {"s": {"kind": "one_to_one", "from": "rec", "fields": ["speed"],
                        "to": "mv.speed"},
                  "r": {"kind": "one_to_one", "from": "rec", "fields": ["region"],
                        "to": "mv.region"}}}))
    rec, mv = model.populations["rec"], model.populations["mv"]
    rec.state[0], rec.state[1] = speed, region
    region_moving(UnitContext(mv, np.random.default_rng(0), 0, set()))
    return {f: mv.next[mv.index[f]] for f in mv.fields}


@settings(max_examples=80, deadline=None, derandomize=True)
@given(h=st.integers(1, 8), w=st.integers(1, 8), n_regions=st.integers(1, 5),
       seed=st.integers(0, 2**31), fraction=st.sampled_from([0.0, 0.25, 0.5, 1.0]))
def test_region_moving_is_the_fraction_of_each_region_that_moves(h, w, n_regions, seed,
                                                                 fraction):
    rng = np.random.default_rng(seed)
    region = rng.integers(1, n_regions + 1, (h, w)).astype(float)
    speed = rng.choice([0.0, 0.01, 0.03, 0.05, np.nan], (h, w))  # 0.03: on the threshold
    got = _unit(speed, region, 0.03, fraction)
    for y in range(h):
        for x in range(w):
            same = [(i, j) for i in range(h) for j in range(w) if region[i, j] == region[y, x]]
            moving = sum(1 for i, j in same if speed[i, j] >= 0.03)  # NaN: not moving
            share = moving / len(same)
            assert got["potential"][y, x] == share
            moves = share >= fraction
            want = (0.0 if np.isnan(speed[y, x]) else speed[y, x]) if moves else 0.0
            assert got["output"][y, x] == want
            assert got["still"][y, x] == (0.0 if moves else 1.0)


def test_a_moving_body_is_kept_and_a_still_walls_fringe_is_not():
    """A body of 20 records that all move, on a wall of 80 whose 10 fringe records move
    (a body's flow smoothed onto them): the body passes at fraction 0.25, the fringe not."""
    region = np.ones((10, 10))
    region[2:6, 2:7] = 2.0  # the body: 20 records
    speed = np.zeros((10, 10))
    speed[region == 2] = 0.05
    speed[1, 0:10] = 0.04  # the fringe: 10 wall records
    got = _unit(speed, region, 0.03, 0.25)
    assert np.array_equal(got["output"] > 0, region == 2)
    assert got["still"][region == 1].all() and not got["still"][region == 2].any()
