# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_moving.yaml with four changes (docs/combined.md, "Three bodies found
# and kept: the equal-area chart, members that hold, gates frozen on their surface"):
#   omega_<b>     the coarse axis space in the Lambert azimuthal equal-area chart about +x
#                 (axes lambert_y, lambert_z on the disc of radius sqrt(2); every bin the
#                 same solid angle), so no rim weight: an axis near omega_x = 0 (the
#                 two-body box, 0.16; the three-body ellipsoid, 0) keeps its full peak,
#                 and the rim's background is no higher than the centre's; rim_band
#                 0.08: a vote at an axis w with omega_x < 0.08 is cast at -w too, beyond
#                 the rim (the range +-1.48 holds sqrt(2 / (1 - 0.08)) = 1.474; 135 bins,
#                 the step of 129 over +-sqrt(2)), so an axis on the fold (the
#                 ellipsoid's) keeps one readout instead of hopping between the rim's two
#                 ends (its Omega's sign flipped with it)
#   members_<b>   keep 0.5: a record that was body <b>'s member stays one while its
#                 residual is within 0.5 of the spread (twice the tolerance), so one
#                 step's poorer estimate does not empty the body; min_fraction 0.02:
#                 fewer members than 2 % of the records (as the gates' min_found) mark
#                 nothing, so a few strays are not grown into a phantom
#   surface_<b>   the members grown up to reach (8) px over continuous depth (grow_marks):
#                 the gate's marks, so a body votes from the surface its members lie on,
#                 not from the patches its current estimate happens to fit
#   gate_<b>      freeze (with hold): once closed on its marks, its voters stay the ones it
#                 closed on while the body is found, so its spaces, the centroid its
#                 (|Omega|, v_Tk) spaces and estimate are about, and the fine spaces'
#                 centres stop moving with the members (when they moved, the fine T
#                 spaces, centred on the last step's maxima about another centroid, lost
#                 the peak and v_T jumped to 3 x the body's speed)
extends: combined_bodies_moving.yaml
name: combined_bodies_frozen
description: combined_bodies_moving with the coarse axis in the equal-area chart, members with hysteresis, and each gate frozen on its members' surface once it holds its body.
populations:
  omega_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: parameter
    doc: H(lambert_y, lambert_z) of body <b>, the axis in the equal-area chart about +x (folded, and beyond the rim near the fold), from gate_<b>'s records.
    axes:
      - {name: lambert_y, range: [-1.48, 1.48], bins: 135}
      - {name: lambert_z, range: [-1.48, 1.48], bins: 135}
    unit: {function: accumulator, mode: replace}
    sites: {votes: {function: sum}}
  members_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: Recursive filtering, 1 (output) for the unclaimed records of body <b> that satisfy (4.6), or satisfied it at the last step and are within keep; claimed adds the earlier bodies'.
    fields: [potential, output, claimed, found]
    unit: {function: consistency, tolerance: 0.25, min_fraction: 0.02, keep: 0.5}
    sites: {records: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
  surface_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s members grown up to reach px over continuous depth: the gate's marks."
    fields: [output]
    unit: {function: grow_marks, reach: 8, tolerance: 0.1}
    sites: {marks: {function: sum}, depth: {function: sum}}
  gate_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s masks: output, who votes (frozen once held); marks, its members' surface (0 when not found); closed = 1 - output; found, the confidence threshold; held, 1 while closed on its marks."
    fields: [output, marks, closed, found, held]
    unit: {function: body_gate, prior_threshold: 0.005, min_marks: 0.2, min_found: 0.02, hold: true, freeze: true, enabled: true}
    sites: {marks: {function: sum}, prior: {function: sum}, exclude: {function: sum}}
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
    params: {pairs: 2, seed: 0, rim_weight: false, rim_band: 0.08, radius: 24.0, same_region: true}
  surface_in_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: members_<b>, fields: [output], to: surface_<b>.marks}
  surface_depth_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: image, fields: [z0], to: surface_<b>.depth}
  gate_in_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: surface_<b>, fields: [output], to: gate_<b>.marks}
