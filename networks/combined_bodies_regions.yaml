# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies.yaml with the velocity pairs and the T votes restricted by the given
# depth's continuous regions (docs/combined.md, "Several bodies", depth regions):
#   regions                     depth_regions: the label of each pixel's depth-continuous
#                               region (frame 0's given depth), carried by rec0's records
#   omega_<b>                   partners within radius px and of the record's own region
#                               (same_region): no pair straddles an occluding boundary
#   axis_ok_<b>                 region_axis_consistency: 1 for the records of the regions
#                               that can have omega_<b> (Section 6's second step); only
#                               they vote in T<k>_<b> (T<k>_axis_<b>, beside the gate's mask)
# Measured (128 x 128, 300 steps): not better than combined_bodies.yaml yet (the table
# in docs/combined.md).
extends: combined_bodies.yaml
name: combined_bodies_regions
description: combined_bodies with velocity pairs within one depth region and T votes from the regions that can have each body's axis.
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
  axis_ok_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Backward masking: 1 for the records of the depth regions that can have body <b>'s axis (their velocity differences perpendicular to it); 0 while none is found."
    fields: [potential, output]
    unit: {function: region_axis_consistency, tolerance: 0.2}
    sites: {records: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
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
  axis_est_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: rigid_estimate
    from: rec0
    to: axis_ok_<b>.motion
    readouts: [omega_star_<b>]
    omega: [omega_star_<b>]
  axis_rec_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: rec0, fields: [vx, vy, vz, confidence, region], to: axis_ok_<b>.records}
  axis_exclude_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: before_<b>, fields: [output], to: axis_ok_<b>.exclude}
  T<k>_axis_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: axis_ok_<b>, to: T<k>_votes_<b>}
