"""Backward masking's pieces in networks/combined_bodies.yaml: body_gate (the records
claimed by earlier bodies excluded, a confidence threshold) and the mask rule ``equal``
(a smoothing cut between records of different labels: several bodies' outlines, also where
two bodies touch)."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.builder.builder import build
from netsim.simulate.simulator import Simulator
from netsim.spec.network import network_from_data


def _cut_model(rule: str):
    return build(network_from_data({
        "name": "c", "retina": [1, 6],
        "populations": {
            "lab": {"kind": "retinotopic", "fields": ["potential"]},
            "flow": {"kind": "retinotopic", "fields": ["u"],
                     "sites": {"avg": {"function": "mean"}}}},
        "links": {
            "avg": {"kind": "stencil", "from": "flow", "fields": ["u"], "to": "flow.avg",
                    "offsets": [[0, -1], [0, 1]], "weights": [0.5, 0.5]},
            "cut": {"kind": "mask", "from": "lab", "field": "potential", "to": "avg",
                    "rule": rule}}}), kernels="numpy")


@pytest.mark.parametrize("rule, cut", [("equal", [[1, 2], [2, 3], [4, 5]]),
                                       ("same", [[1, 2], [4, 5]])])
def test_rule_equal_cuts_between_any_two_labels(rule, cut):
    model = _cut_model(rule)
    model.populations["lab"].state[0] = [[0, 0, 2, 1, 1, 0]]
    Simulator(model).step()
    fam = model.links["avg"]
    left = fam.exists[0] & ~fam.enabled[0]          # offset (0, -1): link col-1 -> col
    got = sorted([int(c) - 1, int(c)] for c in np.flatnonzero(left[0]))
    # rule same thresholds at 0.5: labels 2 and 1 are both "marked", so the link between
    # the two bodies (columns 2-3) stays; rule equal cuts it too
    assert got == cut
    right = fam.exists[1] & ~fam.enabled[1]
    assert sorted([int(c), int(c) + 1] for c in np.flatnonzero(right[0])) == cut


def _gate(marks, exclude, prior, **params):
    n = len(marks)
    model = build(network_from_data({
        "name": "g", "retina": [1, n],
        "populations": {
            "m": {"kind": "retinotopic", "fields": ["mark", "prior", "ex"]},
            "g": {"kind": "retinotopic", "fields": ["output", "marks", "closed", "found"],
                  "unit": {"function": "body_gate", "prior_threshold": 0.5, **params},
                  "sites": {"marks": {}, "prior": {}, "exclude": {}}}},
        "links": {s: {"kind": "one_to_one", "from": "m", "fields": [f], "to": f"g.{s}"}
                  for s, f in (("marks", "mark"), ("prior", "prior"), ("exclude", "ex"))}}),
        kernels="numpy")
    m = model.populations["m"]
    m.state[0], m.state[1], m.state[2] = marks, prior, exclude
    sim = Simulator(model)
    sim.step()
    return {f: sim["g"].field(f)[0] for f in ("output", "marks", "closed", "found")}


def test_claimed_records_neither_vote_nor_mark():
    # records 0-3 claimed by an earlier body; 4-9 free, 6-8 marked; the prior: moving 0-8
    marks = [1, 1, 1, 0, 0, 0, 1, 1, 1, 0]
    ex = [1, 1, 1, 1, 0, 0, 0, 0, 0, 0]
    prior = [1, 1, 1, 1, 1, 1, 1, 1, 1, 0]
    g = _gate(marks, ex, prior, min_marks=0.5, min_found=0.2)
    # found: 3 free marks >= 0.2 * 10; they are >= 0.5 of the 5 free moving records
    assert g["found"].tolist() == [1.0] * 10
    assert g["marks"].tolist() == [0, 0, 0, 0, 0, 0, 1, 1, 1, 0]
    assert g["output"].tolist() == [0, 0, 0, 0, 0, 0, 1, 1, 1, 0]
    np.testing.assert_array_equal(g["closed"], 1.0 - g["output"])


def test_below_the_confidence_threshold_no_body_and_the_residue_votes():
    marks = [1, 1, 1, 0, 0, 0, 1, 1, 1, 0]
    ex = [1, 1, 1, 1, 0, 0, 0, 0, 0, 0]
    prior = [1, 1, 1, 1, 1, 1, 1, 1, 1, 0]
    g = _gate(marks, ex, prior, min_marks=0.5, min_found=0.4)   # 3 < 0.4 * 10
    assert g["found"].max() == 0.0 and g["marks"].max() == 0.0
    assert g["output"].tolist() == [0, 0, 0, 0, 1, 1, 1, 1, 1, 0]   # the free moving ones


def test_switched_off_the_gate_is_open_and_finds_nothing():
    g = _gate([1, 0, 1, 0], [1, 0, 0, 0], [1, 1, 1, 1], enabled=False)
    assert g["output"].tolist() == [1.0] * 4 and g["marks"].tolist() == [1.0] * 4
    assert g["found"].max() == 0.0


@pytest.mark.parametrize("hold", [False, True])
def test_a_held_gate_stays_closed_while_the_prior_grows(hold):
    """Marks on 2 of 4 admitted units close the gate at min_marks 0.5; the prior then
    admits 8 (another body's claim released): without hold the gate reopens to the prior,
    with hold it keeps the marks while the body is found, and reopens once it is lost."""
    from netsim.simulate.simulator import InputSchedule

    n = 8
    model = build(network_from_data({
        "name": "g", "retina": [1, n],
        "populations": {
            "m": {"kind": "retinotopic", "fields": ["mark", "prior", "ex"]},
            "g": {"kind": "retinotopic", "fields": ["output", "marks", "closed", "found"],
                  "unit": {"function": "body_gate", "prior_threshold": 0.5,
                           "min_marks": 0.5, "min_found": 0.2, "hold": hold},
                  "sites": {"marks": {}, "prior": {}, "exclude": {}}}},
        "links": {s: {"kind": "one_to_one", "from": "m", "fields": [f], "to": f"g.{s}"}
                  for s, f in (("marks", "mark"), ("prior", "prior"), ("exclude", "ex"))}}),
        kernels="numpy")
    marks = np.array([1, 1, 0, 0, 0, 0, 0, 0.0])
    one = np.array([1, 0, 0, 0, 0, 0, 0, 0.0])
    half, every = np.array([1, 1, 1, 1, 0, 0, 0, 0.0]), np.ones(n)
    # (mark, prior, exclude) per frame, three frames of each: closed on 2 of 4 admitted;
    # the prior grows to 8; then 1 of 8 marks, below min_found: the body is lost.
    phases = [(marks, half), (marks, every), (one, every)]
    frames = np.stack([np.stack([mk, pr, np.zeros(n)])[:, None, :]
                       for mk, pr in phases for _ in range(3)])
    sim = Simulator(model, inputs=InputSchedule(frames, "m", ("mark", "prior", "ex"),
                                                every=1, stacked=True))
    sim.step(3)
    assert sim["g"].output.tolist() == [marks.tolist()]  # closed: 2 of 4 admitted
    sim.step(3)  # the marks are now a quarter of the admitted units
    want = marks if hold else every
    assert sim["g"].output.tolist() == [want.tolist()]
    assert sim["g"].field("found").max() == 1.0
    sim.step(3)  # lost: open again, held or not
    assert sim["g"].field("found").max() == 0.0
    assert sim["g"].output.tolist() == [every.tolist()]


@pytest.mark.parametrize("freeze", [False, True])
def test_a_frozen_gate_keeps_the_voters_it_closed_on(freeze):
    """Closed on marks [1, 1, 1, 0 ...], then the marks move to [0, 1, 1, 1, 1 ...] and
    record 2 is claimed by an earlier body: a held gate follows the marks, a frozen one
    keeps the voters it closed on less the claimed record; both say held; once the body
    is lost both open again."""
    from netsim.simulate.simulator import InputSchedule

    n = 8
    model = build(network_from_data({
        "name": "g", "retina": [1, n],
        "populations": {
            "m": {"kind": "retinotopic", "fields": ["mark", "prior", "ex"]},
            "g": {"kind": "retinotopic",
                  "fields": ["output", "marks", "closed", "found", "held"],
                  "unit": {"function": "body_gate", "prior_threshold": 0.5,
                           "min_marks": 0.3, "min_found": 0.2, "hold": True,
                           "freeze": freeze},
                  "sites": {"marks": {}, "prior": {}, "exclude": {}}}},
        "links": {s: {"kind": "one_to_one", "from": "m", "fields": [f], "to": f"g.{s}"}
                  for s, f in (("marks", "mark"), ("prior", "prior"), ("exclude", "ex"))}}),
        kernels="numpy")
    first = np.array([1, 1, 1, 0, 0, 0, 0, 0.0])
    moved = np.array([0, 1, 1, 1, 1, 0, 0, 0.0])
    lost = np.array([0, 0, 0, 0, 0, 0, 0, 1.0])
    claim = np.array([0, 0, 1, 0, 0, 0, 0, 0.0])
    every, none = np.ones(n), np.zeros(n)
    phases = [(first, none), (moved, claim), (lost, none)]
    frames = np.stack([np.stack([mk, every, ex])[:, None, :]
                       for mk, ex in phases for _ in range(3)])
    sim = Simulator(model, inputs=InputSchedule(frames, "m", ("mark", "prior", "ex"),
                                                every=1, stacked=True))
    sim.step(3)
    assert sim["g"].output.tolist() == [first.tolist()]
    assert sim["g"].field("held").max() == 1.0
    sim.step(3)
    want = first * (1 - claim) if freeze else moved * (1 - claim)
    assert sim["g"].output.tolist() == [want.tolist()]
    assert sim["g"].field("marks").tolist() == [(moved * (1 - claim)).tolist()]
    assert sim["g"].field("held").max() == 1.0 and sim["g"].field("found").max() == 1.0
    sim.step(3)  # 1 of 8 marks, below min_found: lost, open to the prior
    assert sim["g"].field("found").max() == 0.0 and sim["g"].field("held").max() == 0.0
    assert sim["g"].output.tolist() == [every.tolist()]


def test_freeze_without_a_held_field_is_an_error():
    from netsim.errors import NetsimError

    with pytest.raises(NetsimError, match="freeze needs a field 'held'"):
        _gate([1, 1, 0, 0], [0, 0, 0, 0], [1, 1, 1, 1], hold=True, freeze=True)
