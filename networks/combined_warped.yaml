# yaml-language-server: $schema=../schemas/network.schema.json
# combined_velocity_pairs.yaml with Horn-Schunck linearised about a slowly following copy
# of its own flow (warping, beyond the paper; netsim/builder/units/warping.py).  The
# bodies of docs/combined.md move 1-2 px per frame, where the first-order constraint
# f_x u + f_y v + f_t = 0 about u = 0 fails: each gradient<k> now samples frame k + 1 at
# x + w<k> (cubic, after the presmoothing) and writes f_t for the whole flow, f_t^w - f_x w_u - f_y w_v, and
# w<k> follows flow<k> at rate 0.01 per step (leaky_follow), so warping runs at the same
# time as the relaxation.  Smaller lambda (3): with warping the data term is trusted
# further.  The axis votes are rim-weighted (rim_weight: the coarse (omega_y, omega_z)
# disc's bins near its rim span more of the sphere, so random circles cross them more
# often and pull a blurred body peak outward: on one_body with the gravel texture the
# axis error falls from 12.3 to 0.2 deg, docs/combined.md).  radius (partners within that
# many pixels) is 0, over the whole image: 12 finds two_bodies' sphere, but loses
# one_body's accuracy (docs/combined.md, "Closer to the acceptance").
# The smoothing cut reads segment, the gate's marks (the members, 1 everywhere with the
# feedback switch off) grown up to 3 px over continuous depth (grow_marks): the records
# that satisfy (4.6) stop 1-3 px inside the occluding boundary (the flow and v_z there
# are the edge's), so the members' own cut lay inside the body (84-91 % of its deleted
# links) and left the fringe; grown, it lies on the depth discontinuity (docs/combined.md).
# The votes stay the members'.
# The entries below replace the base's entries of the same names.
extends: combined_velocity_pairs.yaml
name: combined_warped
description: The combined network (velocity pairs), Horn-Schunck linearised about a following copy of its flow (warping).
populations:
  gradient0: &gradient
    kind: retinotopic
    doc: Brightness derivatives (2.9) of frame 0 and frame 1 sampled at x + w0, f_t linearised about w0.
    fields: [fx, fy, ft, residual]
    unit: {function: warped_derivatives, variant: modified, sigma: 1.0}
    sites: {frames: {function: sum}, at: {function: sum}}
  gradient1: {<<: *gradient, doc: "The same for frames 1-2, about w1."}
  gradient2: {<<: *gradient, doc: "The same for frames 2-3, about w2."}
  flow0: &flow
    kind: retinotopic
    doc: Horn-Schunck flow (2.16)-(2.17) of frames 0-1 (px per frame), derivatives linearised about w0.
    fields: [u, v]
    unit: {function: horn_schunck, lambda: 3.0}
    sites: {avg: {function: mean}, grad: {function: sum}}
  flow1: {<<: *flow, doc: Horn-Schunck flow of frames 1-2 about w1.}
  flow2: {<<: *flow, doc: Horn-Schunck flow of frames 2-3 about w2.}
  w<k>:
    foreach: {k: [0, 1, 2]}
    kind: retinotopic
    doc: The flow the derivatives of frame pair <k> are linearised about, a slow copy of flow<k>.
    fields: [u, v]
    unit: {function: leaky_follow, rate: 0.01}
    sites: {input: {function: sum}}
  segment:
    kind: retinotopic
    doc: "The smoothing cut's marks: the gate's marks grown up to reach px to neighbours of continuous depth (to the occluding boundary), holes filled."
    fields: [output]
    unit: {function: grow_marks, reach: 3, tolerance: 0.1}
    sites: {marks: {function: sum}, depth: {function: sum}}
links:
  omega_votes:
    kind: constraint
    from: rec0
    fields: [vx, vy, vz]
    to: omega.votes
    relation: rotation_axis_from_velocity_differences
    weight: confidence
    delta: 0.5
    params: {pairs: 2, seed: 0, rim_weight: true, radius: 0.0}
  w<k>_in: {foreach: {k: [0, 1, 2]}, kind: one_to_one, from: flow<k>, fields: [u, v], to: w<k>.input}
  warp<k>: {foreach: {k: [0, 1, 2]}, kind: one_to_one, from: w<k>, fields: [u, v], to: gradient<k>.at}
  segment_in: {kind: one_to_one, from: gate, fields: [marks], to: segment.marks}
  segment_depth: {kind: one_to_one, from: image, fields: [z0], to: segment.depth}
  cut<k>: {foreach: {k: [0, 1, 2]}, kind: mask, from: segment, field: output, to: avg<k>, rule: same}
