"""``netsim validate`` prints the estimated time per step and memory of a config."""

from __future__ import annotations

import re

import numpy as np
from conftest import ROOT

from netsim.builder.builder import build
from netsim.kernels.costs import estimate, load_costs, model_bytes
from netsim.spec.config import load_network


def test_validate_prints_the_estimate(cli):
    rc, out, err = cli("validate", ROOT / "configs/hs_sinusoid1.yaml")
    assert rc == 0, err
    line = [x for x in out.splitlines() if "estimated" in x]
    assert len(line) == 1
    assert re.search(r"estimated [\d.]+ (us|ms|s) per step", line[0])
    assert "horn_schunck" in line[0] and "MiB of arrays" in line[0]
    assert "costs.json" in line[0]


def test_estimate_is_the_table_times_the_sizes():
    costs = load_costs()
    for size in (64, 256):
        for kernels in ("numpy",):
            m = build(load_network(ROOT / "networks/horn_schunck.yaml"), retina=(size, size),
                      kernels=kernels)
            e = estimate(m)
            ns = costs["horn_schunck_ns_per_pixel_float32"][kernels]
            # networks/horn_schunck.yaml is float64: twice the bytes of the float32 table
            assert np.isclose(e["parts"]["horn_schunck"], size * size * ns * 1e-9 * 2)
            assert e["bytes"] == model_bytes(m) >= m.state_bytes


def test_estimate_counts_constraint_votes():
    m = build(load_network(ROOT / "networks/line_hough.yaml"), kernels="numpy")
    fam = m.links["edge_votes"]
    e = estimate(m)
    per_vote = load_costs()["constraint_ns_per_vote"]["numpy"]
    assert np.isclose(e["parts"]["constraint"], fam.n_links * per_vote * 1e-9)
    assert e["parts"]["horn_schunck"] == 0.0
