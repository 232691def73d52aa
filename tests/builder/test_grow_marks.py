"""grow_marks (networks/combined_warped.yaml's segment): marks grown over continuous depth
stop at the depth discontinuity, so a rule-same cut fed by them deletes the links across
the occluding boundary, not those a few pixels inside it where the marks stopped."""

from __future__ import annotations

import numpy as np

from netsim.builder.builder import build
from netsim.builder.units.sampling import grow_within_surfaces
from netsim.simulate.simulator import Simulator
from netsim.spec.network import network_from_data

H, W = 20, 30


def _scene():
    """A tilted plane (depth -4 + 0.02 x + 0.03 y) in a disc of radius 7 before a wall at -8;
    the marks: the disc eroded by 2 px, with two holes."""
    rows, cols = np.indices((H, W), dtype=float)
    disc = np.hypot(rows - 10, cols - 14) <= 7.0
    z = np.where(disc, -4.0 + 0.02 * cols + 0.03 * rows, -8.0)
    marks = np.hypot(rows - 10, cols - 14) <= 5.0
    marks[10, 14] = marks[9, 12] = False
    return z, disc, marks


def test_growth_fills_the_surface_and_stops_at_the_depth_jump():
    z, disc, marks = _scene()
    grown = grow_within_surfaces(marks, z, 3, 0.1)
    np.testing.assert_array_equal(grown, disc)
    # reach 1: one ring only, still inside
    one = grow_within_surfaces(marks, z, 1, 0.1)
    assert marks.sum() < one.sum() < disc.sum() and not (one & ~disc).any()
    # tolerance below the plane's own slope: no growth at all (holes stay)
    assert not (grow_within_surfaces(marks, z, 3, 0.005) ^ marks).any()


def test_the_cut_fed_by_grown_marks_lies_on_the_occluding_boundary():
    z, disc, marks = _scene()
    model = build(network_from_data({
        "name": "g", "retina": [H, W],
        "populations": {
            "src": {"kind": "retinotopic", "fields": ["marks", "z"]},
            "segment": {"kind": "retinotopic", "fields": ["output"],
                        "unit": {"function": "grow_marks", "reach": 3, "tolerance": 0.1},
                        "sites": {"marks": {}, "depth": {}}},
            "flow": {"kind": "retinotopic", "fields": ["u"],
                     "sites": {"avg": {"function": "mean"}}}},
        "links": {
            "m": {"kind": "one_to_one", "from": "src", "fields": ["marks"], "to": "segment.marks"},
            "d": {"kind": "one_to_one", "from": "src", "fields": ["z"], "to": "segment.depth"},
            "avg": {"kind": "stencil", "from": "flow", "fields": ["u"], "to": "flow.avg",
                    "offsets": [[-1, 0], [1, 0], [0, -1], [0, 1]], "weights": [0.25] * 4},
            "cut": {"kind": "mask", "from": "segment", "field": "output", "to": "avg",
                    "rule": "same"}}}), kernels="numpy")
    src = model.populations["src"]
    src.state[src.index["marks"]] = marks
    src.state[src.index["z"]] = z
    sim = Simulator(model)
    sim.step(2)
    fam = model.links["avg"]
    cut = fam.exists & ~fam.enabled
    # the links that cross the disc's edge, and only those, are deleted
    rows, cols = np.indices((H, W))
    crossing = np.zeros_like(cut)
    for k, (dy, dx) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1))):
        ny, nx = np.clip(rows + dy, 0, H - 1), np.clip(cols + dx, 0, W - 1)
        crossing[k] = disc != disc[ny, nx]
    np.testing.assert_array_equal(cut, crossing & fam.exists)


def _grown(marks, z, **unit):
    model = build(network_from_data({
        "name": "g", "retina": list(marks.shape),
        "populations": {
            "src": {"kind": "retinotopic", "fields": ["marks", "z"]},
            "segment": {"kind": "retinotopic", "fields": ["output"],
                        "unit": {"function": "grow_marks", "reach": 8, "tolerance": 0.1,
                                 **unit},
                        "sites": {"marks": {}, "depth": {}}}},
        "links": {
            "m": {"kind": "one_to_one", "from": "src", "fields": ["marks"], "to": "segment.marks"},
            "d": {"kind": "one_to_one", "from": "src", "fields": ["z"], "to": "segment.depth"}}}))
    src = model.populations["src"]
    src.state[src.index["marks"]] = marks
    src.state[src.index["z"]] = z
    sim = Simulator(model)
    sim.step()
    return sim["segment"].field("output") > 0.5


def test_min_share_keeps_a_clump_of_stray_marks_off_another_bodys_surface():
    # body A: a disc of radius 7, 70 % marked; body B: a far disc of radius 9 (254 px)
    # with a 5 x 5 clump of stray marks (25: a patch min_seed 20 would let grow)
    rows, cols = np.indices((30, 60), dtype=float)
    a = np.hypot(rows - 15, cols - 12) <= 7.0
    b = np.hypot(rows - 15, cols - 42) <= 9.0
    z = np.where(a, -3.0 + 0.02 * cols, np.where(b, -5.0 + 0.01 * rows, -8.0))
    clump = (abs(rows - 15) <= 2) & (abs(cols - 42) <= 2)
    marks = (np.hypot(rows - 15, cols - 12) <= 5.8) | clump
    assert 0.6 < (marks & a).sum() / a.sum() < 0.8 and (marks & b).sum() == 25
    loose = _grown(marks, z, min_seed=20)
    assert (loose & b).sum() == b.sum()            # the clump claims B's whole surface
    kept = _grown(marks, z, min_seed=20, min_share=0.2)
    np.testing.assert_array_equal(kept & a, a)       # A is still grown to its outline
    np.testing.assert_array_equal(kept & b, marks & b)  # B: the clump only, not grown
    assert not (kept & ~a & ~b).any()
    # share 0 is the default, bit for bit
    np.testing.assert_array_equal(_grown(marks, z, min_share=0.0), _grown(marks, z))
