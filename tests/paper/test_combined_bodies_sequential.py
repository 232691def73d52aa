"""networks/combined_bodies_sequential.yaml: the bodies searched one after another
(Section 6: the next body is found from the residue of the found ones).  Body b's gate
admits voters only while body b - 1 is found; in combined_bodies_axis.yaml, which it
extends, bodies 2 .. 4 vote from the same unclaimed records as body 1 until it is found,
and two of them can find one body on the same step (docs/combined.md, "The bodies one
after another")."""

from __future__ import annotations

import numpy as np

import netsim
from netsim.paper.combined import SMALL_FINE

TWO = "configs/combined_two_bodies.yaml"


def _load(network: str):
    return netsim.load(TWO, [*SMALL_FINE, f"network=../networks/{network}.yaml",
                             "stimulus.textures=[gravel, gravel]"])


def _voters(network: str, steps: int) -> list[dict]:
    sim = _load(network)
    out = []
    for _ in range(steps):
        sim.step()
        out.append({b: (sim[f"gate_{b}"].field("output") > 0.5,
                        float(sim[f"gate_{b}"].field("found").max())) for b in (1, 2, 3, 4)})
    return out


def test_a_later_body_waits_until_the_body_before_it_is_found():
    seq, par = _voters("combined_bodies_sequential", 12), _voters("combined_bodies_axis", 12)
    for step, (s, p) in enumerate(zip(seq, par), 1):
        assert p[1][1] == 0.0  # body 1 not found yet in these steps (32 x 32 px)
        # the network it extends: bodies 2 .. 4 vote from body 1's records
        for b in (2, 3, 4):
            np.testing.assert_array_equal(p[b][0], p[1][0], err_msg=f"step {step}")
        # sequential: the same voters for body 1, none for the others
        np.testing.assert_array_equal(s[1][0], p[1][0], err_msg=f"step {step}")
        assert s[1][0].any() == (step >= 5)  # the flow moves the records from step 5
        assert not any(s[b][0].any() for b in (2, 3, 4)), f"step {step}"


def test_the_next_body_opens_when_the_one_before_it_is_found():
    # Body 1 held as found (its gate's found field set, as its unit writes it once its
    # members pass the confidence threshold): body 2's gate admits the unclaimed moving
    # records on the next step, body 3's, waiting for body 2, none.
    sim = _load("combined_bodies_sequential")
    sim.step(12)
    g1 = sim.model.populations["gate_1"]
    assert sim["gate_2"].field("output").sum() == 0
    g1.state[g1.index["found"]] = 1.0
    sim.step()
    moving = sim.model.populations["moving"]
    prior = moving.state[moving.index["output"]] >= 0.005
    open2 = sim["gate_2"].field("output") > 0.5
    assert open2.any() and not (open2 & ~prior).any()
    assert sim["gate_3"].field("output").sum() == 0 and sim["gate_4"].field("output").sum() == 0
