# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies.yaml with each body's estimate refined as rigid_motion.yaml refines its
# one body (docs/combined.md, "Per-body accuracy"): per body b = 1 .. 4
#   omega_fine_<b>      the axis votes again in gnomonic tangent coordinates (d1, d2) around
#                       the coarse maximum omega_star_<b> (the same velocity-difference
#                       circles, centre: [omega_star_<b>]), voted by gate_<b>'s records
#   T<k>_<b>            (|Omega|, v_Tk) (4.7) about the centroid c of gate_<b>'s records
#                       (origin: centroid): the lines' slopes (omega x (x - c))_k spread
#                       about zero, so |Omega| is well conditioned, and v_Tk (the velocity
#                       at c) is bounded by the body's speeds; the axis from both omega
#                       readouts
#   T<k>_fine_<b>       offsets around each T<k>_<b> maximum (centre), +-3 coarse bins
#   motion_<b>          the body's estimate as network state (a rigid_estimate link,
#                       origin: centroid, masked as the T votes are: the same records, so
#                       the same centroid): v_T carried from c to the viewer's origin by
#                       (2.5), v_T(0) = v_c + Omega x (0 - c), and (4.2)
#   members_<b>         recursive filtering (4.6) per record for motion_est_<b>'s estimate
#                       (unit consistency, fed by a rigid_estimate link as rigid_bodies.yaml
#                       does; claimed records excluded), instead of a rigid_membership
#                       family whose centroid would be all unclaimed records'
# Everything else (gates, segments, the claim chain, the cut) is combined_bodies.yaml's.
# The entries below replace the base's entries of the same names (null removes one).
extends: combined_bodies.yaml
name: combined_bodies_fine
description: The several-bodies combined network with per-body fine omega, centroid (|Omega|, v_T) and fine T spaces (rigid_motion.yaml's refinements), the estimate carried to the viewer's origin in the network.
populations:
  omega_fine_<b>:
    foreach: &bodies {b: [1, 2, 3, 4]}
    kind: parameter
    doc: Body <b>'s omega space rescaled around its coarse maximum (gnomonic tangent coordinates, ~radians).
    axes:
      - {name: d1, range: [-0.1, 0.1], bins: 201, units: rad}
      - {name: d2, range: [-0.1, 0.1], bins: 201, units: rad}
    unit: {function: accumulator, mode: replace}
    sites: &votes {votes: {function: sum}}
  T<k>_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: parameter
    doc: H(|Omega|, v_T<k>) of body <b>, frame pair 0, rho = x - c about the centroid c of gate_<b>'s records (4.7).
    axes:
      - {name: magnitude, range: [-0.16, 0.16], bins: 129, units: rad/frame}
      - {name: v_T<k>, range: [-0.2, 0.2], bins: 161, units: per frame}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  T<k>_fine_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: parameter
    doc: The finer space around the T<k>_<b> maximum (offsets, +-3 coarse bins).
    axes:
      - {name: d_magnitude, range: [-0.0075, 0.0075], bins: 129, units: rad/frame}
      - {name: d_v_T<k>, range: [-0.0075, 0.0075], bins: 129, units: per frame}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  members_<b>:
    foreach: *bodies
    kind: retinotopic
    doc: Recursive filtering, 1 (output) for the unclaimed records of body <b> that satisfy (4.6); claimed adds the earlier bodies'.
    fields: [potential, output, claimed, found]
    unit: {function: consistency, tolerance: 0.25, min_members: 1}
    sites: {records: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
  gate_late_<b>:
    foreach: *bodies
    kind: retinotopic
    doc: "gate_<b>'s closed one step late: the records the T spaces' current votes came from (their mask bits lag the gate by one step more than the estimate's would), so the estimate takes the centroid of the same records."
    fields: [closed]
    unit: {function: delay}
    sites: {input: {function: sum}}
  motion_<b>:
    foreach: *bodies
    kind: value
    doc: Body <b>'s estimate (found, omega, Omega, v_T at the viewer's origin, x_b, v_b, t, the centroid voted about and the velocity there, the spaces' |Omega|), held as network state.
    axis: {name: estimate, range: [0, 1], bins: 1}
    fields: [found, omega_x, omega_y, omega_z, Omega_x, Omega_y, Omega_z, vT_x, vT_y, vT_z, xb_x, xb_y, xb_z, vb_x, vb_y, vb_z, t, origin_x, origin_y, origin_z, vorigin_x, vorigin_y, vorigin_z, mag_x, mag_y, mag_z]
    unit: {function: delay}
    sites: {input: {function: sum}}
links:
  member_votes_1: null
  member_mask_1: null
  member_votes_2: null
  member_mask_2: null
  member_votes_3: null
  member_mask_3: null
  member_votes_4: null
  member_mask_4: null
  omega_fine_votes_<b>:
    foreach: *bodies
    kind: constraint
    from: rec0
    fields: [vx, vy, vz]
    to: omega_fine_<b>.votes
    relation: rotation_axis_from_velocity_differences
    readouts: [omega_star_<b>]
    weight: confidence
    delta: 0.5
    params: {pairs: 2, seed: 0, rim_weight: false, radius: 24.0, centre: [omega_star_<b>]}
  omega_fine_mask_<b>: {foreach: *bodies, kind: mask, from: gate_<b>, field: closed, invert: true, to: omega_fine_votes_<b>}
  omega_fine_star_<b>: {foreach: *bodies, kind: readout, from: omega_fine_<b>, refine: centroid, radius: 1}
  T<k>_votes_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: constraint
    from: rec0
    fields: &record [x, y, z, vx, vy, vz, t]
    to: T<k>_<b>.votes
    relation: rigid_translation_component
    readouts: [omega_star_<b>, omega_fine_star_<b>]
    weight: confidence
    delta: 0.5
    params: {component: <k>, omega: &omega [omega_star_<b>, omega_fine_star_<b>], origin: centroid, origin0: &origin0 [0.0, 0.0, 0.0]}
  T<k>_fine_votes_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: constraint
    from: rec0
    fields: *record
    to: T<k>_fine_<b>.votes
    relation: rigid_translation_component
    readouts: [omega_star_<b>, omega_fine_star_<b>, T<k>_star_<b>]
    weight: confidence
    delta: 0.5
    params: {component: <k>, omega: *omega, origin: centroid, origin0: *origin0, centre: [T<k>_star_<b>]}
  T<k>_fine_mask_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: gate_<b>, field: closed, invert: true, to: T<k>_fine_votes_<b>}
  T<k>_fine_star_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: readout, from: T<k>_fine_<b>, refine: centroid, radius: 2}
  # The estimate from the readouts, about the centroid of the records the T spaces' votes
  # came from (gate_late_<b>: the gate one step late, as those votes' mask bits are; one
  # mask per family: masks replace each other's bits, they do not AND), carried to
  # origin0.  Records of confidence 0 (their flow leaves the image) cast no T vote but are
  # in this centroid when the gate passes them: none on these scenes' bodies.
  motion_est_<b>:
    foreach: *bodies
    kind: rigid_estimate
    from: rec0
    to: members_<b>.motion
    readouts: &solution [omega_star_<b>, omega_fine_star_<b>, Tx_star_<b>, Ty_star_<b>, Tz_star_<b>, Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
    omega: *omega
    translation: &translation [Tx_star_<b>, Ty_star_<b>, Tz_star_<b>]
    translation_fine: &translation_fine [Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
    origin: centroid
    combine: slope_spread
    origin0: *origin0
  motion_hold_<b>:
    foreach: *bodies
    kind: rigid_estimate
    from: rec0
    to: motion_<b>.input
    readouts: *solution
    omega: *omega
    translation: *translation
    translation_fine: *translation_fine
    origin: centroid
    combine: slope_spread
    origin0: *origin0
  gate_late_in_<b>: {foreach: *bodies, kind: one_to_one, from: gate_<b>, fields: [closed], to: gate_late_<b>.input}
  motion_est_mask_<b>: {foreach: *bodies, kind: mask, from: gate_late_<b>, field: closed, invert: true, to: motion_est_<b>}
  motion_hold_mask_<b>: {foreach: *bodies, kind: mask, from: gate_late_<b>, field: closed, invert: true, to: motion_hold_<b>}
  members_records_<b>: {foreach: *bodies, kind: one_to_one, from: rec0, fields: [x, y, z, vx, vy, vz], to: members_<b>.records}
  members_exclude_<b>: {foreach: *bodies, kind: one_to_one, from: before_<b>, fields: [output], to: members_<b>.exclude}
  gate_in_<b>: {foreach: *bodies, kind: one_to_one, from: members_<b>, fields: [output], to: gate_<b>.marks}
