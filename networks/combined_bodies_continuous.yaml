# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_sequential.yaml with two changes for flow that is not exact
# (docs/combined.md, "Depth continuity along the flow"):
#   rec0       continuity 0.1 (the depth regions' tolerance): a record whose flow end point
#              is not on the surface it started from gets confidence 0.  Horn-Schunck's
#              smoothing carries the flow of a body's outline 0.7 px outward (one body,
#              seed 11 of the count sweep: the 2,033 px box), the end point lands on the
#              wall, and (4.1) gives v_z of the depth jump: 172 of its 2,033 records were
#              off by more than 0.05 (the body's depth speed is at most 0.047), by up to
#              3.8.  The test drops 99 % of those and 8 % of the others
#   omega_<b>  partners from the record's whole depth region (partners_from: region), not
#              within 24 px: a pair's velocity difference is |Omega| times its lever, and a
#              lever of the region's size stands further above the flow's error.  Within
#              24 px the 2,033 px box's axis peak (its omega_x 0.02: split between the
#              rim's two ends) and a ridge 60 deg away were within 3 % of each other and
#              the readout hopped between them
extends: combined_bodies_sequential.yaml
name: combined_bodies_continuous
description: combined_bodies_sequential whose records need depth continuity along the flow and whose axis pairs span each depth region.
populations:
  rec0:
    kind: retinotopic
    doc: 3-d flow records of frame pair 0 by (2.2) and (4.1), depth given (t = 0), with their depth region's label; confidence 0 where the flow's end point is across an occluding boundary.
    fields: [x, y, z, vx, vy, vz, confidence, t, region]
    unit: {function: flow3d, focal_length: focal_length, continuity: 0.1}
    sites: {depth: {function: sum}, flow: {function: sum}, region: {function: sum}}
links:
  omega_votes_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: constraint
    from: rec0
    fields: [vx, vy, vz, region]
    to: omega_<b>.votes
    relation: rotation_axis_from_velocity_differences
    weight: confidence
    delta: 0.5
    params: {pairs: 2, seed: 0, rim_weight: false, rim_band: 0.08, partners_from: region, same_region: true}
