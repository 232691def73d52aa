# yaml-language-server: $schema=../schemas/network.schema.json
# The combined flow-and-motion network (Ballard & Kimball, Sections 2, 4 and 6; issue 10
# item 5): frames and depth -> brightness derivatives -> Horn-Schunck flow -> 3-d flow per
# pixel (2.2), (4.1) -> accelerations by point-following inside the network -> the omega
# space (4.5) -> the (|Omega|, v_Tk) spaces (4.7) -> the records that satisfy (4.6) ->
# masks back onto the Horn-Schunck smoothing links (recursive filtering, Figure 5) and onto
# the records' votes.  The paper did not implement this ("this part is currently not
# implemented"); every population here steps synchronously from step 1, nothing is run to
# convergence before the next stage starts.
#
# Four frames and their depth maps (input.fields + input.depth_fields) feed three
# Horn-Schunck relaxations in parallel, one per frame pair (flow0: frames 0-1, flow1:
# 1-2, flow2: 2-3).  A point at pixel x is followed by units that sample a field at
# displaced positions (sample_displaced, bilinear):
#   v1 = rec0(x),  v2 = rec1(x + d1),  v3 = rec2(x + d1 + d2),  d1 = flow0(x),
#   d2 = flow1(x + d1)                       (the paper's v2 = v(x + v1 dt, t + dt))
# and a1 = v2 - v1, a2 = v3 - v2 (4.3) vote for omega (4.4)-(4.5).  The (|Omega|, v_Tk)
# spaces take the records of frame pair 0 (rho = x - origin0, origin0 the viewer's
# origin (4.2)); members holds, one bin per pixel of flow0 in C order, the records that
# satisfy (4.6) for the readouts' estimate (rigid_membership).
#
# Feedback: the gate population (open_until_marked) passes the members on or, while no
# record is a member, marks the records that move (speed >= prior_threshold: a static
# background has no rotation to find).  Its marks cut the smoothing links of all three flow
# populations between a member and a non-member (rule same: Figure 5's deleted links; the
# bodies move 1-2 px per frame, flow1 and flow2 are cut with frame 0's marks) and let only
# the members vote in the omega and (|Omega|, v_Tk) spaces.
# The feedback switch: populations.gate.unit.enabled = false holds the gate open (every
# link and every vote enabled), the network otherwise unchanged.
# Sizes from the stimulus: members has one bin per pixel (bins: width * height) and the
# 3-d flow units take its focal length (focal_length: focal_length), so a scene of any
# size and focal length needs no override.
name: combined
description: Frames and depth to flow, 3-d flow, rigid motion and recursive filtering, with feedback.
retina: input
populations:
  image:
    kind: retinotopic
    doc: Four frames and their depth maps (set by the input schedule).
    fields: [f0, f1, f2, f3, z0, z1, z2, z3]
  gradient0: &gradient
    kind: retinotopic
    doc: Brightness derivatives (2.9) of frames 0-1.
    fields: [fx, fy, ft]
    unit: {function: brightness_derivatives, variant: modified, sigma: 1.0}
    sites: {frames: {function: sum}}
  gradient1: {<<: *gradient, doc: Brightness derivatives of frames 1-2.}
  gradient2: {<<: *gradient, doc: Brightness derivatives of frames 2-3.}
  flow0: &flow
    kind: retinotopic
    doc: Horn-Schunck flow (2.16)-(2.17) of frames 0-1, px per frame.
    fields: [u, v]
    unit: {function: horn_schunck, lambda: 10.0}
    sites: {avg: {function: mean}, grad: {function: sum}}
  flow1: {<<: *flow, doc: Horn-Schunck flow of frames 1-2.}
  flow2: {<<: *flow, doc: Horn-Schunck flow of frames 2-3.}
  rec0: &rec
    kind: retinotopic
    doc: 3-d flow records of frame pair 0 by (2.2) and (4.1), depth given (t = 0).
    fields: [x, y, z, vx, vy, vz, confidence, t]
    unit: {function: flow3d, focal_length: focal_length}
    sites: {depth: {function: sum}, flow: {function: sum}}
  rec1: {<<: *rec, doc: 3-d flow records of frame pair 1.}
  rec2: {<<: *rec, doc: 3-d flow records of frame pair 2.}
  follow1:
    kind: retinotopic
    doc: v2 = rec1 at x + d1, d1 = flow0(x) (bilinear); confidence 0 outside the image.
    fields: [vx, vy, vz, confidence, inside]
    unit: {function: sample_displaced}
    sites: {at: {function: sum}, field: {function: sum}}
  path1:
    kind: retinotopic
    doc: d2 = flow1 at x + d1, the point's second displacement.
    fields: [u, v, inside]
    unit: {function: sample_displaced}
    sites: {at: {function: sum}, field: {function: sum}}
  follow2:
    kind: retinotopic
    doc: v3 = rec2 at x + d1 + d2 (the 'at' site sums flow0 and path1).
    fields: [vx, vy, vz, confidence, inside]
    unit: {function: sample_displaced}
    sites: {at: {function: sum}, field: {function: sum}}
  accel:
    kind: retinotopic
    doc: a1 = v2 - v1, a2 = v3 - v2 of the point followed from each pixel (4.3).
    fields: [a1x, a1y, a1z, a2x, a2y, a2z, valid]
    unit: {function: point_accelerations}
    sites: {v1: {function: sum}, v2: {function: sum}, v3: {function: sum}}
  omega:
    kind: parameter
    doc: H(omega_y, omega_z), folded onto omega_x >= 0, re-voted every step from the current flow.
    axes:
      - {name: omega_y, range: [-1.0, 1.0], bins: 129}
      - {name: omega_z, range: [-1.0, 1.0], bins: 129}
    unit: {function: accumulator, mode: replace}
    sites: &votes {votes: {function: sum}}
  T<k>:
    foreach: &xyz {k: [x, y, z]}
    kind: parameter
    doc: H(|Omega|, v_T<k>) of frame pair 0, rho = x - origin0 (4.7).
    axes:
      - {name: magnitude, range: [-0.16, 0.16], bins: 129, units: rad/frame}
      - {name: v_T<k>, range: [-0.4, 0.4], bins: 161, units: per frame}
    unit: {function: accumulator, mode: replace}
    sites: *votes
  members:
    kind: value
    doc: 1 for the records (pixels of flow0, C order) that satisfy (4.6) for the found parameters.
    axis: {name: record, range: [0, width * height - 1], bins: width * height}
    unit: {function: accumulator, mode: replace, normalise: false}
    sites: *votes
  speed:
    kind: retinotopic
    doc: "The speed of the records of frame pair 0 (length per frame): the gate's prior."
    fields: [output]
    unit: {function: norm}
    sites: {input: {function: sum}}
  gate:
    kind: retinotopic
    doc: "The masks' marks: output, who votes (the members, or the moving records while they are too few), and closed = 1 - output; marks, the members (the smoothing cut); the feedback switch."
    fields: [output, marks, closed]
    unit: {function: open_until_marked, prior_threshold: 0.03, min_marks: 0.5, enabled: true}
    sites: {marks: {function: sum}, prior: {function: sum}}
links:
  frames0: {kind: one_to_one, from: image, fields: [f0, f1], to: gradient0.frames}
  frames1: {kind: one_to_one, from: image, fields: [f1, f2], to: gradient1.frames}
  frames2: {kind: one_to_one, from: image, fields: [f2, f3], to: gradient2.frames}
  grad<k>: {foreach: &k012 {k: [0, 1, 2]}, kind: one_to_one, from: gradient<k>, fields: [fx, fy, ft], to: flow<k>.grad}
  avg<k>:
    foreach: *k012
    kind: stencil
    from: flow<k>
    fields: [u, v]
    to: flow<k>.avg
    offsets: [[-1, 0], [1, 0], [0, -1], [0, 1], [-1, -1], [-1, 1], [1, -1], [1, 1]]
    weights: [1/6, 1/6, 1/6, 1/6, 1/12, 1/12, 1/12, 1/12]
  depth0: {kind: one_to_one, from: image, fields: [z0, z1], to: rec0.depth}
  depth1: {kind: one_to_one, from: image, fields: [z1, z2], to: rec1.depth}
  depth2: {kind: one_to_one, from: image, fields: [z2, z3], to: rec2.depth}
  flow3d<k>: {foreach: *k012, kind: one_to_one, from: flow<k>, fields: [u, v], to: rec<k>.flow}
  follow1_at: {kind: one_to_one, from: flow0, fields: [u, v], to: follow1.at}
  follow1_field: {kind: one_to_one, from: rec1, fields: [vx, vy, vz, confidence], to: follow1.field}
  path1_at: {kind: one_to_one, from: flow0, fields: [u, v], to: path1.at}
  path1_field: {kind: one_to_one, from: flow1, fields: [u, v], to: path1.field}
  follow2_at0: {kind: one_to_one, from: flow0, fields: [u, v], to: follow2.at}
  follow2_at1: {kind: one_to_one, from: path1, fields: [u, v], to: follow2.at}
  follow2_field: {kind: one_to_one, from: rec2, fields: [vx, vy, vz, confidence], to: follow2.field}
  accel_v1: {kind: one_to_one, from: rec0, fields: [vx, vy, vz, confidence], to: accel.v1}
  accel_v2: {kind: one_to_one, from: follow1, fields: [vx, vy, vz, confidence], to: accel.v2}
  accel_v3: {kind: one_to_one, from: follow2, fields: [vx, vy, vz, confidence], to: accel.v3}
  omega_votes:
    kind: constraint
    from: accel
    fields: [a1x, a1y, a1z, a2x, a2y, a2z]
    to: omega.votes
    relation: rotation_axis_from_accelerations
    weight: valid
    delta: 0.5
    params: {min_conditioning: 0.0, max_conditioning: 0.5}
  omega_star: {kind: readout, from: omega, refine: centroid, radius: 1}
  T<k>_votes:
    foreach: *xyz
    kind: constraint
    from: rec0
    fields: &record [x, y, z, vx, vy, vz, t]
    to: T<k>.votes
    relation: rigid_translation_component
    readouts: [omega_star]
    weight: confidence
    delta: 0.5
    params: {component: <k>, omega: [omega_star], origin: fixed, origin0: &origin0 [0.0, 0.0, 0.0]}
  T<k>_star: {foreach: *xyz, kind: readout, from: T<k>, refine: centroid, radius: 1}
  member_votes:
    kind: constraint
    from: rec0
    fields: *record
    to: members.votes
    relation: rigid_membership
    readouts: [omega_star, Tx_star, Ty_star, Tz_star]
    weight: confidence
    delta: 0.5
    params: {omega: [omega_star], translation: [Tx_star, Ty_star, Tz_star], origin0: *origin0, tolerance: 0.25}
  speed_in: {kind: one_to_one, from: rec0, fields: [vx, vy, vz], to: speed.input}
  gate_in: {kind: one_to_one, from: members, to: gate.marks}   # bin i to pixel divmod(i, W)
  gate_prior: {kind: one_to_one, from: speed, to: gate.prior}
  cut<k>: {foreach: *k012, kind: mask, from: gate, field: marks, to: avg<k>, rule: same}
  omega_mask: {kind: mask, from: gate, field: closed, invert: true, to: omega_votes}
  T<k>_mask: {foreach: *xyz, kind: mask, from: gate, field: closed, invert: true, to: T<k>_votes}
