"""netsim step --show: one line per step, population and field, with the numbers the
simulator holds.
"""

from __future__ import annotations

import re

import numpy as np
from conftest import ROOT

import netsim

SINUSOID = str(ROOT / "configs/hs_sinusoid1.yaml")


# ---------------------------------------------------------------- step, inspect, plot

_STEP = re.compile(r"^step +(\d+) (\w+)\.(\w+): min=(\S+) max=(\S+) mean=(\S+) "
                   r"argmax=\[(\d+),(\d+)\]$")


def test_step_output_format(cli):
    sets = ["stimulus.shape=[20, 24]"]
    rc, out, err = cli("step", SINUSOID, "--steps", 3, "--show", "flow", "--show", "gradient",
                       *[a for s in sets for a in ("--set", s)])
    assert rc == 0, err
    lines = out.splitlines()
    assert len(lines) == 3 * (2 + 3)
    sim = netsim.load(SINUSOID, sets)
    rows = iter(lines)
    for step in (1, 2, 3):
        sim.step()
        for pop in ("flow", "gradient"):
            for field in sim[pop].fields:
                m = _STEP.match(next(rows))
                assert m, lines
                assert (int(m[1]), m[2], m[3]) == (step, pop, field)
                a = np.asarray(sim[pop].field(field))
                np.testing.assert_allclose([float(m[4]), float(m[5]), float(m[6])],
                                           [a.min(), a.max(), a.mean()], rtol=1e-5, atol=1e-9)
                assert a[int(m[7]), int(m[8])] == a.max()
