# yaml-language-server: $schema=../schemas/network.schema.json
# Time to adjacency (Ballard & Kimball, Section 3): the focus-of-expansion network of
# networks/foe.yaml (extended, so it is sized from the data the same way), then a decomposed
# transform that reads its readout (b1* = the FOE):
#   <(FOE_x, FOE_y, x, y, u, v), (t), t = d / |v|>, d = |(x, y) - FOE|.
# For the approach to a fronto-parallel plane every flow vector predicts the same t.
# With the flow as a displacement per frame t is in frames (see netsim/relations/time.py).
# A coarse t space over 0..500 frames (1-frame bins), then offsets of +-3 frames around its
# maximum (0.025-frame bins): tta_star reads t as the coarse maximum plus the fine offset.
# Pipeline: steps 1-5 as in foe.yaml (foe_star is ready after step 5), step 6 the coarse t
# votes, step 7 the fine ones; after 7 steps tta_star holds t.
extends: foe.yaml
name: time_to_adjacency
description: Focus of expansion, then time to adjacency t = d/|v| from the FOE readout.
populations:
  tta:
    kind: value
    doc: H(t) over time to adjacency in frames.
    axis: {name: t, range: [0, 500], bins: 501, units: frames}
    unit: {function: accumulator, mode: replace}   # re-voted as the FOE readout settles
    sites: {votes: {function: sum}}
  tta_fine:
    kind: value
    doc: H(t - t*) around the coarse maximum t*.
    axis: {name: d_t, range: [-3, 3], bins: 241, units: frames}
    unit: {function: accumulator, mode: replace}
    sites: {votes: {function: sum}}
links:
  tta_votes: &tta_votes
    kind: constraint
    from: flow
    fields: [u, v]
    to: tta.votes
    relation: time_to_adjacency
    readouts: [foe_star]       # the decomposition: <(a, b1*), b2, f2>
    delta: 0.5
    params: {origin: [0, 0], foe_scale: 1.0, min_speed: 1.0e-3}
  tta_coarse_star: {kind: readout, from: tta, refine: centroid, radius: 2}
  tta_fine_votes:
    <<: *tta_votes
    to: tta_fine.votes
    readouts: [foe_star, tta_coarse_star]
    params: {origin: [0, 0], foe_scale: 1.0, min_speed: 1.0e-3, centre: [tta_coarse_star]}
  tta_star: {kind: readout, from: tta_fine, offset_by: tta_coarse_star, refine: centroid, radius: 2}
