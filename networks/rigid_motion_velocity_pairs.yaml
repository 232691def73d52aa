# yaml-language-server: $schema=../schemas/network.schema.json
# rigid_motion.yaml with the axis from velocity differences within one frame (beyond the
# paper): for two points of one body v_i - v_j = Omega x (x_i - x_j) is perpendicular to
# omega, so random pairs of records vote as accelerations do, from the first frame on.
# The entries below replace the base's entries of the same names.
#   omega   <(v_i - v_j), (omega_y, omega_z), rotation_axis_from_velocity_differences>
extends: rigid_motion.yaml
name: rigid_motion_velocity_pairs
description: Rigid body motion, the axis from velocity differences within a frame (beyond the paper), then (4.7).
populations:
  accel_late:
    kind: retinotopic
    doc: The velocities one step later, so that omega_fine sees them with omega's update.
    fields: [vx, vy, vz]
    unit: {function: delay}
    sites: {input: {function: sum}}
links:
  omega_votes: &pairs
    kind: constraint
    from: records
    fields: [vx, vy, vz]
    to: omega.votes
    relation: rotation_axis_from_velocity_differences
    weight: 1.0
    delta: 0.5
    params: {pairs: 2, seed: 0}
  accel_delay: {kind: one_to_one, from: records, fields: [vx, vy, vz], to: accel_late.input}
  omega_fine_votes:
    <<: *pairs
    from: accel_late
    to: omega_fine.votes
    readouts: [omega_star]
    params: {pairs: 2, seed: 0, centre: [omega_star]}
