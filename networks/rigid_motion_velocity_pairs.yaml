# yaml-language-server: $schema=../schemas/network.schema.json
# rigid_motion.yaml with the axis from velocity differences within one frame (beyond the
# paper): for two points of one body v_i - v_j = Omega x (x_i - x_j) is perpendicular to
# omega, so random pairs of records vote as accelerations do, from the first frame on.
# The entries below replace the base's entries of the same names.
#   omega   <(v_i - v_j), (omega_y, omega_z), rotation_axis_from_velocity_differences>
#   omega_first  the coarse space held while its maximum stays put (axis_latch): the one
#                centre of omega_fine, which integrates over frames
#   omega_fine   voted (with velocity noise declared) by the records that recursive
#                filtering kept in the previous frame (weight: member, a member_gate whose
#                gate is the declared noise: backward masking across frames, off at 0);
#                a clock, as the gate runs every step
# Votes carry the declared velocity noise (the quantity velocity_noise: the config's
# measurement.velocity_noise or the npz archive's) as bands around the great circles
# (params velocity_noise of omega_votes and omega_fine_votes, with spin_votes and
# member_votes): docs/rigid-body.md, "Votes that carry their uncertainty".
extends: rigid_motion.yaml
name: rigid_motion_velocity_pairs
description: Rigid body motion, the axis from velocity differences within a frame (beyond the paper), then (4.7).
populations:
  accel_late:
    kind: retinotopic
    doc: The velocities one step later, so that omega_fine sees them with omega's update, and each record's membership of the body found in the previous frame (backward masking; every record while none is found).
    fields: [vx, vy, vz, member]
    unit: {function: member_gate, gate: velocity_noise}   # masking on with noise declared
    sites: {input: {function: sum}, members: {function: sum}}
  omega_first:
    kind: parameter
    doc: H(omega_y, omega_z) held while its maximum stays within 0.15 rad of the held one (a latch), so that omega_fine, which integrates over frames, keeps one centre.
    axes:
      - {name: omega_y, range: [-1.0, 1.0], bins: 129}
      - {name: omega_z, range: [-1.0, 1.0], bins: 129}
    unit: {function: axis_latch, max_angle: 0.15}
    sites: {input: {function: sum}}
  omega_fine:
    kind: parameter
    doc: The omega space rescaled around its maximum (gnomonic tangent coordinates, ~radians), taking its votes once per frame (a clock, as accel_late's membership is held every step).
    axes:
      - {name: d1, range: [-0.2, 0.2], bins: 257, units: rad}
      - {name: d2, range: [-0.2, 0.2], bins: 257, units: rad}
    unit: {function: frame_accumulator, every: 7, phase: 1, mode: integrate}
    sites: {votes: {function: sum}}
links:
  omega_votes: &pairs
    kind: constraint
    from: records
    fields: [vx, vy, vz]
    to: omega.votes
    relation: rotation_axis_from_velocity_differences
    weight: 1.0
    delta: 0.5
    params: {pairs: 2, seed: 0, velocity_noise: velocity_noise}
  omega_latch: {kind: one_to_one, from: omega, fields: [potential], to: omega_first.input}
  omega_star: {kind: readout, from: omega_first, refine: none}   # the held bin centre: one centre for omega_fine
  accel_delay: {kind: one_to_one, from: records, fields: [vx, vy, vz], to: accel_late.input}
  member_gate: {kind: one_to_one, from: members, fields: [potential], to: accel_late.members}
  omega_fine_votes:
    <<: *pairs
    from: accel_late
    to: omega_fine.votes
    weight: member   # the previous frame's members only while noise is declared (gate), else 1
    readouts: [omega_star]
    params: {pairs: 2, seed: 0, centre: [omega_star], max_band: 0.3, velocity_noise: velocity_noise}
