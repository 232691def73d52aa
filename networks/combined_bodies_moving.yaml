# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_core.yaml (per-body fine spaces, the estimate carried to the viewer's
# origin, the fine axis from each body's interior) with the given depth's regions
# (docs/combined.md, "Several bodies", moving regions):
#   regions       depth_regions: the label of each pixel's depth-continuous region
#   omega_<b>     partners within radius px and of the record's own region (same_region)
#   moving        region_moving: a record's speed where at least fraction (0.25) of its
#                 region's records move (speed >= 0.03), else 0: the static wall's fringe
#                 along the bodies' edges (Horn-Schunck's smoothing) is no prior; still:
#                 1 for the other regions' records, which are no body's members
#   gate_<b>      prior = moving, prior_threshold 0.005 (a moving region's slow records
#                 vote too: a slowly turning body's), min_marks 0.2 (a body found holds
#                 its own votes once its members are a fifth of the unclaimed moving
#                 records: with three bodies none is half of them), hold (once closed on
#                 its members it stays closed while found, whatever the other bodies'
#                 claims do to the count of unclaimed moving records)
extends: combined_bodies_core.yaml
name: combined_bodies_moving
description: combined_bodies_core with velocity pairs within one depth region and the gates' prior from the depth regions that move as a whole.
populations:
  regions:
    kind: retinotopic
    doc: "The label of each pixel's depth-continuous region (frame 0's depth; a 4-neighbour difference above tolerance is an occluding boundary)."
    fields: [output]
    unit: {function: depth_regions, tolerance: 0.1}
    sites: {depth: {function: sum}}
  rec0:
    kind: retinotopic
    doc: 3-d flow records of frame pair 0 by (2.2) and (4.1), depth given (t = 0), with their depth region's label.
    fields: [x, y, z, vx, vy, vz, confidence, t, region]
    unit: {function: flow3d, focal_length: focal_length}
    sites: {depth: {function: sum}, flow: {function: sum}, region: {function: sum}}
  moving:
    kind: retinotopic
    doc: "The speed of the records of the depth regions that move as a whole (0 elsewhere): the gates' prior; still, 1 for the other regions' records."
    fields: [potential, output, still]
    unit: {function: region_moving, threshold: 0.03, fraction: 0.25}
    sites: {speed: {function: sum}, region: {function: sum}}
  gate_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s masks: output, who votes; marks, its members (0 when not found); closed = 1 - output; found, the confidence threshold."
    fields: [output, marks, closed, found]
    unit: {function: body_gate, prior_threshold: 0.005, min_marks: 0.2, min_found: 0.02, hold: true, enabled: true}
    sites: {marks: {function: sum}, prior: {function: sum}, exclude: {function: sum}}
links:
  regions_depth: {kind: one_to_one, from: image, fields: [z0], to: regions.depth}
  rec0_region: {kind: one_to_one, from: regions, fields: [output], to: rec0.region}
  omega_votes_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: constraint
    from: rec0
    fields: [vx, vy, vz, region]
    to: omega_<b>.votes
    relation: rotation_axis_from_velocity_differences
    weight: confidence
    delta: 0.5
    params: {pairs: 2, seed: 0, rim_weight: true, radius: 24.0, same_region: true}
  moving_speed: {kind: one_to_one, from: speed, fields: [output], to: moving.speed}
  moving_region: {kind: one_to_one, from: regions, fields: [output], to: moving.region}
  gate_prior_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: moving, fields: [output], to: gate_<b>.prior}
  members_still_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: moving, fields: [still], to: members_<b>.exclude}
