# yaml-language-server: $schema=../schemas/network.schema.json
# Several rigid bodies from 3-d flow by backward masking (Ballard & Kimball, Section 6).
# Body b = 1 .. 4 (max_bodies = 4: the values of every foreach over b below, and the three
# chain links at the end) is the one-body decomposition of rigid_motion.yaml, voted by the
# records that earlier bodies left:
#   omega_<b>, omega_fine_<b>   the axis (4.5), coarse then rescaled, from the accelerations
#                               of the records not claimed by bodies 1 .. b-1
#                               (omega_mask_<b>: a mask with invert from before_<b>)
#   axis_ok_<b>                 backward masking: the records that can have that omega
#                               (|a . omega| <= tolerance |a|, unit axis_consistency)
#   T<k>_<b>, T<k>_fine_<b>     (|Omega|, v_Tk) (4.7) voted by that conditioned set only
#                               (T<k>_mask_<b>), so each omega maximum is paired with its own
#                               (|Omega|, v_T) maxima
#   consistent_<b>              recursive filtering: the records that satisfy (4.6) for the
#                               body's parameters (unit consistency); its field claimed adds
#                               the records claimed before, found says the body is there
#   motion_<b>                  the body's estimate as network state (a rigid_estimate link:
#                               omega, Omega, v_T, x_b(t) by (4.2), v_b)
#   before_<b+1>                the records claimed by bodies 1 .. b: the marks of body
#                               b+1's masks
# A body found once is not found again: its records are masked out of every later vote.
# The number of bodies is found, not given: body b is found when at least min_members
# records (consistent_<b>.unit.min_members, 20) satisfy (4.6) for it; when the residue
# holds fewer, none is marked and every later body finds nothing either (found = 0).
# Every space replaces its votes (mode replace): the network recomputes each frame from
# the accelerations of its last three frames and settles within it (body b about 7 steps
# after body b - 1: 24 steps for four bodies; configs/bodies_three.yaml gives a frame 28).
# Bins and ranges are rigid_motion.yaml's but for the (|Omega|, v_Tk) spaces: 513 x 257
# bins and finer offset spaces, since about the viewer's origin a body's vote lines are
# nearly parallel (docs/rigid-body.md, "Several bodies").
name: rigid_bodies
description: Several rigid bodies by backward masking, up to four (Section 6).
retina: input
populations:
  records:
    kind: retinotopic
    doc: 3-d flow records, one per track (set by the input schedule).
    fields: [x, y, z, vx, vy, vz, t]
  accel:
    kind: retinotopic
    doc: The last three velocities of each record and the accelerations a1, a2 (4.3).
    fields: [v0x, v0y, v0z, v1x, v1y, v1z, v2x, v2y, v2z, t0, t1, t2, a1x, a1y, a1z, a2x, a2y, a2z, frames, valid]
    unit: {function: accelerations}
    sites: {input: {function: sum}}
  before_1:
    kind: retinotopic
    doc: No record is claimed before body 1 (zeros, no unit function).
    fields: [potential, output]
  before_<b>:
    foreach: {b: [2, 3, 4]}
    kind: retinotopic
    doc: 1 for the records claimed by the bodies found before body <b>.
    fields: [potential, output]
    unit: {function: threshold, theta: 0.5}
    sites: {input: {function: sum}}
  omega_<b>:
    foreach: &bodies {b: [1, 2, 3, 4]}
    kind: parameter
    doc: H(omega_y, omega_z) of body <b>, folded onto omega_x >= 0, from the unclaimed records.
    axes:
      - {name: omega_y, range: [-1.0, 1.0], bins: 129}
      - {name: omega_z, range: [-1.0, 1.0], bins: 129}
    unit: {function: accumulator, mode: replace}
    sites: &votes {votes: {function: sum}}
  omega_fine_<b>:
    foreach: *bodies
    kind: parameter
    doc: Body <b>'s omega space rescaled around its maximum (gnomonic tangent coordinates).
    axes:
      - {name: d1, range: [-0.2, 0.2], bins: 257, units: rad}
      - {name: d2, range: [-0.2, 0.2], bins: 257, units: rad}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  axis_ok_<b>:
    foreach: *bodies
    kind: retinotopic
    doc: Backward masking, 1 for the unclaimed records that can have body <b>'s omega.
    fields: [potential, output]
    unit: {function: axis_consistency, tolerance: 0.02}
    sites: {accel: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
  T<k>_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: parameter
    doc: H(|Omega|, v_T<k>) of body <b> about the viewer's origin (4.7), from axis_ok_<b>.
    axes:
      - {name: magnitude, range: [-0.16, 0.16], bins: 513, units: rad/frame}
      - {name: v_T<k>, range: [-0.12, 0.12], bins: 257, units: per frame}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  T<k>_fine_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: parameter
    doc: The finer space around the T<k>_<b> maximum (offsets).
    axes:
      - {name: d_magnitude, range: [-0.01, 0.01], bins: 257, units: rad/frame}
      - {name: d_v_T<k>, range: [-0.01, 0.01], bins: 257, units: per frame}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  consistent_<b>:
    foreach: *bodies
    kind: retinotopic
    doc: Recursive filtering, 1 for the records of body <b> (4.6); claimed adds earlier bodies'.
    fields: [potential, output, claimed, found]
    unit: {function: consistency, tolerance: 0.02, min_members: 20}
    sites: {records: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
  motion_<b>:
    foreach: *bodies
    kind: value
    doc: Body <b>'s estimate (found, omega, Omega, v_T, x_b, v_b, t), held as network state.
    axis: {name: estimate, range: [0, 1], bins: 1}
    fields: &estimate [found, omega_x, omega_y, omega_z, Omega_x, Omega_y, Omega_z, vT_x, vT_y, vT_z, xb_x, xb_y, xb_z, vb_x, vb_y, vb_z, t, origin_x, origin_y, origin_z, vorigin_x, vorigin_y, vorigin_z, mag_x, mag_y, mag_z]
    unit: {function: delay}
    sites: {input: {function: sum}}
links:
  accel_in: {kind: one_to_one, from: records, fields: [vx, vy, vz, t], to: accel.input}
  omega_votes_<b>:
    foreach: *bodies
    kind: constraint
    from: accel
    fields: &a [a1x, a1y, a1z, a2x, a2y, a2z]
    to: omega_<b>.votes
    relation: rotation_axis_from_accelerations
    weight: valid
    delta: 0.5
    params: {min_conditioning: 0.0, max_conditioning: 0.5}
  # Backward masking: records claimed by earlier bodies cast no vote for body <b>'s axis.
  omega_mask_<b>: {foreach: *bodies, kind: mask, from: before_<b>, to: omega_votes_<b>, invert: true}
  omega_star_<b>: {foreach: *bodies, kind: readout, from: omega_<b>, refine: none}
  omega_fine_votes_<b>:
    foreach: *bodies
    kind: constraint
    from: accel
    fields: *a
    to: omega_fine_<b>.votes
    relation: rotation_axis_from_accelerations
    weight: valid
    delta: 0.5
    readouts: [omega_star_<b>]
    params: {min_conditioning: 0.0, max_conditioning: 0.5, centre: [omega_star_<b>]}
  omega_fine_mask_<b>: {foreach: *bodies, kind: mask, from: before_<b>, to: omega_fine_votes_<b>, invert: true}
  omega_fine_star_<b>: {foreach: *bodies, kind: readout, from: omega_fine_<b>, refine: centroid, radius: 1}
  axis_est_<b>:
    foreach: *bodies
    kind: rigid_estimate
    from: records
    to: axis_ok_<b>.motion
    readouts: [omega_star_<b>, omega_fine_star_<b>]
    omega: [omega_star_<b>, omega_fine_star_<b>]
  axis_accel_<b>: {foreach: *bodies, kind: one_to_one, from: accel, fields: [a1x, a1y, a1z, a2x, a2y, a2z, valid], to: axis_ok_<b>.accel}
  axis_exclude_<b>: {foreach: *bodies, kind: one_to_one, from: before_<b>, fields: [output], to: axis_ok_<b>.exclude}
  T<k>_votes_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: constraint
    from: records
    fields: &record [x, y, z, vx, vy, vz, t]
    to: T<k>_<b>.votes
    relation: rigid_translation_component
    readouts: [omega_star_<b>, omega_fine_star_<b>]
    delta: 0.5
    params: {component: <k>, omega: [omega_star_<b>, omega_fine_star_<b>], origin: fixed}
  # Only the records that can have body <b>'s omega vote for its (|Omega|, v_T).
  T<k>_mask_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: axis_ok_<b>, to: T<k>_votes_<b>}
  T<k>_star_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: readout, from: T<k>_<b>, refine: centroid, radius: 1}
  T<k>_fine_votes_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: constraint
    from: records
    fields: *record
    to: T<k>_fine_<b>.votes
    relation: rigid_translation_component
    readouts: [omega_star_<b>, omega_fine_star_<b>, T<k>_star_<b>]
    delta: 0.5
    params: {component: <k>, omega: [omega_star_<b>, omega_fine_star_<b>], origin: fixed, centre: [T<k>_star_<b>]}
  T<k>_fine_mask_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: axis_ok_<b>, to: T<k>_fine_votes_<b>}
  T<k>_fine_star_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: readout, from: T<k>_fine_<b>, refine: centroid, radius: 2}
  motion_est_<b>:
    foreach: *bodies
    kind: rigid_estimate
    from: records
    to: consistent_<b>.motion
    readouts: &solution [omega_star_<b>, omega_fine_star_<b>, Tx_star_<b>, Ty_star_<b>, Tz_star_<b>, Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
    omega: [omega_star_<b>, omega_fine_star_<b>]
    translation: [Tx_star_<b>, Ty_star_<b>, Tz_star_<b>]
    translation_fine: [Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
  motion_hold_<b>:
    foreach: *bodies
    kind: rigid_estimate
    from: records
    to: motion_<b>.input
    readouts: *solution
    omega: [omega_star_<b>, omega_fine_star_<b>]
    translation: [Tx_star_<b>, Ty_star_<b>, Tz_star_<b>]
    translation_fine: [Tx_fine_star_<b>, Ty_fine_star_<b>, Tz_fine_star_<b>]
  # The estimate's slope weights and frame time over the records that voted for it.
  motion_est_mask_<b>: {foreach: *bodies, kind: mask, from: axis_ok_<b>, to: motion_est_<b>}
  motion_hold_mask_<b>: {foreach: *bodies, kind: mask, from: axis_ok_<b>, to: motion_hold_<b>}
  records_in_<b>: {foreach: *bodies, kind: one_to_one, from: records, fields: [x, y, z, vx, vy, vz], to: consistent_<b>.records}
  exclude_<b>: {foreach: *bodies, kind: one_to_one, from: before_<b>, fields: [output], to: consistent_<b>.exclude}
  # The chain: the records claimed by bodies 1 .. b mark body b + 1's masks.
  claimed_1: {kind: one_to_one, from: consistent_1, fields: [claimed], to: before_2.input}
  claimed_2: {kind: one_to_one, from: consistent_2, fields: [claimed], to: before_3.input}
  claimed_3: {kind: one_to_one, from: consistent_3, fields: [claimed], to: before_4.input}
