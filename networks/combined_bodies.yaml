# yaml-language-server: $schema=../schemas/network.schema.json
# combined_warped.yaml for several bodies: backward masking (Ballard & Kimball, Section 6)
# in the combined network, from its own (warped Horn-Schunck) flow.  Body b = 1 .. 4 (the
# values of every foreach over b below; max_bodies = 4, and the claim chain before_2 ..
# before_5 written out at the end) is combined_warped's one-body stage, voted by the
# records that the earlier bodies left:
#   omega_<b>                   the axis (velocity differences, partners within radius px),
#                               voted by gate_<b>'s records only (omega_mask_<b>)
#   T<k>_<b>                    (|Omega|, v_Tk) (4.7) from the same records (T<k>_mask_<b>),
#                               so each omega maximum is paired with its own maxima
#   members_<b>                 the unclaimed records that satisfy (4.6) for body b's
#                               estimate (member_mask_<b>: claimed records cast no vote)
#   gate_<b>                    body_gate: who votes for body b (its members once they are
#                               min_marks of the unclaimed moving records, before that those
#                               moving records), its marks, and found: the confidence
#                               threshold min_found (a fraction of all records) says
#                               whether body b exists; not found, it marks nothing, cuts
#                               nothing, claims nothing
#   segment_<b>                 body b's marks grown over continuous depth (grow_marks)
#   before_<b+1>                the records claimed by bodies 1 .. b (their segments)
#   labels                      potential = the number of before_2 .. before_5 that claim a
#                               record: 4 for body 1's, 3 for body 2's, .., 0 for no body's
# The smoothing cut cut0 reads labels with rule equal: every link between two records of
# different labels is deleted, so all found bodies' outlines are cut, also where two bodies
# touch.  A body found once is not found again: its segment is excluded from every later
# body's votes and members.  The number of bodies is found, not given.
# The feedback switch: populations.gate_<b>.unit.enabled = false for every b
# (netsim.paper.combined.feedback_off): every record votes for every body, the labels are
# equal everywhere and nothing is cut.
# Sizes from the stimulus: members_<b> has one bin per pixel (bins: width * height).
# The entries below replace the base's entries of the same names (null removes one).
extends: combined_warped.yaml
name: combined_bodies
description: The combined network (warped flow, velocity pairs) for several bodies by backward masking, up to four (Section 6).
populations:
  omega: null
  Tx: null
  Ty: null
  Tz: null
  members: null
  gate: null
  segment: null
  # the velocity pairs read frame pair 0 only: the point-following stages and frame pairs
  # 1 and 2 (unread in combined_warped.yaml too) are left out
  gradient1: null
  gradient2: null
  flow1: null
  flow2: null
  w1: null
  w2: null
  rec1: null
  rec2: null
  follow1: null
  path1: null
  follow2: null
  accel: null
  omega_<b>:
    foreach: &bodies {b: [1, 2, 3, 4]}
    kind: parameter
    doc: H(omega_y, omega_z) of body <b>, folded onto omega_x >= 0, from gate_<b>'s records.
    axes:
      - {name: omega_y, range: [-1.0, 1.0], bins: 129}
      - {name: omega_z, range: [-1.0, 1.0], bins: 129}
    unit: {function: accumulator, mode: replace}
    sites: &votes {votes: {function: sum}}
  T<k>_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: parameter
    doc: H(|Omega|, v_T<k>) of body <b>, frame pair 0, rho = x - origin0 (4.7).
    axes:
      - {name: magnitude, range: [-0.16, 0.16], bins: 129, units: rad/frame}
      - {name: v_T<k>, range: [-0.4, 0.4], bins: 161, units: per frame}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  members_<b>:
    foreach: *bodies
    kind: value
    doc: 1 for the unclaimed records (pixels of flow0, C order) that satisfy (4.6) for body <b>.
    axis: {name: record, range: [0, width * height - 1], bins: width * height}
    unit: {function: accumulator, mode: replace, normalise: false}
    sites: *votes
  gate_<b>:
    foreach: *bodies
    kind: retinotopic
    doc: "Body <b>'s masks: output, who votes; marks, its members (0 when not found); closed = 1 - output; found, the confidence threshold."
    fields: [output, marks, closed, found]
    unit: {function: body_gate, prior_threshold: 0.03, min_marks: 0.5, min_found: 0.02, enabled: true}
    sites: {marks: {function: sum}, prior: {function: sum}, exclude: {function: sum}}
  segment_<b>:
    foreach: *bodies
    kind: retinotopic
    doc: "Body <b>'s segment: its marks grown up to reach px over continuous depth, holes filled."
    fields: [output]
    unit: {function: grow_marks, reach: 3, tolerance: 0.1}
    sites: {marks: {function: sum}, depth: {function: sum}}
  before_1:
    kind: retinotopic
    doc: No record is claimed before body 1 (zeros, no unit function).
    fields: [potential, output]
  before_<b>:
    foreach: {b: [2, 3, 4, 5]}
    kind: retinotopic
    doc: 1 for the records claimed by the bodies found before body <b> (their segments).
    fields: [potential, output]
    unit: {function: threshold, theta: 0.5}
    sites: {input: {function: sum}}
  labels:
    kind: retinotopic
    doc: "potential: how many of before_2 .. before_5 claim the record (4 - b + 1 for body b's records, 0 for none): the smoothing cut's labels."
    fields: [potential, output]
    unit: {function: threshold, theta: 0.5}
    sites: {input: {function: sum}}
links:
  omega_votes: null
  omega_star: null
  Tx_votes: null
  Ty_votes: null
  Tz_votes: null
  Tx_star: null
  Ty_star: null
  Tz_star: null
  member_votes: null
  gate_in: null
  gate_prior: null
  omega_mask: null
  Tx_mask: null
  Ty_mask: null
  Tz_mask: null
  segment_in: null
  segment_depth: null
  frames1: null
  frames2: null
  grad1: null
  grad2: null
  avg1: null
  avg2: null
  depth1: null
  depth2: null
  flow3d1: null
  flow3d2: null
  w1_in: null
  w2_in: null
  warp1: null
  warp2: null
  follow1_at: null
  follow1_field: null
  path1_at: null
  path1_field: null
  follow2_at0: null
  follow2_at1: null
  follow2_field: null
  accel_v1: null
  accel_v2: null
  accel_v3: null
  cut1: null
  cut2: null
  omega_votes_<b>:
    foreach: *bodies
    kind: constraint
    from: rec0
    fields: [vx, vy, vz]
    to: omega_<b>.votes
    relation: rotation_axis_from_velocity_differences
    weight: confidence
    delta: 0.5
    params: {pairs: 2, seed: 0, rim_weight: true, radius: 24.0}
  omega_mask_<b>: {foreach: *bodies, kind: mask, from: gate_<b>, field: closed, invert: true, to: omega_votes_<b>}
  omega_star_<b>: {foreach: *bodies, kind: readout, from: omega_<b>, refine: centroid, radius: 1}
  T<k>_votes_<b>:
    foreach: {k: [x, y, z], b: [1, 2, 3, 4]}
    kind: constraint
    from: rec0
    fields: &record [x, y, z, vx, vy, vz, t]
    to: T<k>_<b>.votes
    relation: rigid_translation_component
    readouts: [omega_star_<b>]
    weight: confidence
    delta: 0.5
    params: {component: <k>, omega: [omega_star_<b>], origin: fixed, origin0: &origin0 [0.0, 0.0, 0.0]}
  T<k>_mask_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: gate_<b>, field: closed, invert: true, to: T<k>_votes_<b>}
  T<k>_star_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: readout, from: T<k>_<b>, refine: centroid, radius: 1}
  member_votes_<b>:
    foreach: *bodies
    kind: constraint
    from: rec0
    fields: *record
    to: members_<b>.votes
    relation: rigid_membership
    readouts: [omega_star_<b>, Tx_star_<b>, Ty_star_<b>, Tz_star_<b>]
    weight: confidence
    delta: 0.5
    params: {omega: [omega_star_<b>], translation: [Tx_star_<b>, Ty_star_<b>, Tz_star_<b>], origin0: *origin0, tolerance: 0.25}
  # Backward masking: the records claimed by earlier bodies are no members of body <b>.
  member_mask_<b>: {foreach: *bodies, kind: mask, from: before_<b>, invert: true, to: member_votes_<b>}
  gate_in_<b>: {foreach: *bodies, kind: one_to_one, from: members_<b>, to: gate_<b>.marks}
  gate_prior_<b>: {foreach: *bodies, kind: one_to_one, from: speed, to: gate_<b>.prior}
  gate_exclude_<b>: {foreach: *bodies, kind: one_to_one, from: before_<b>, fields: [output], to: gate_<b>.exclude}
  segment_in_<b>: {foreach: *bodies, kind: one_to_one, from: gate_<b>, fields: [marks], to: segment_<b>.marks}
  segment_depth_<b>: {foreach: *bodies, kind: one_to_one, from: image, fields: [z0], to: segment_<b>.depth}
  # The chain: the records claimed by bodies 1 .. b mark body b + 1's masks.
  claimed_2: {kind: one_to_one, from: before_1, fields: [output], to: before_2.input}
  claimed_3: {kind: one_to_one, from: before_2, fields: [output], to: before_3.input}
  claimed_4: {kind: one_to_one, from: before_3, fields: [output], to: before_4.input}
  claimed_5: {kind: one_to_one, from: before_4, fields: [output], to: before_5.input}
  label_<b>: {foreach: {b: [2, 3, 4, 5]}, kind: one_to_one, from: before_<b>, fields: [output], to: labels.input}
  segment_1_claim: {kind: one_to_one, from: segment_1, fields: [output], to: before_2.input}
  segment_2_claim: {kind: one_to_one, from: segment_2, fields: [output], to: before_3.input}
  segment_3_claim: {kind: one_to_one, from: segment_3, fields: [output], to: before_4.input}
  segment_4_claim: {kind: one_to_one, from: segment_4, fields: [output], to: before_5.input}
  cut0: {kind: mask, from: labels, field: potential, rule: equal, to: avg0}
