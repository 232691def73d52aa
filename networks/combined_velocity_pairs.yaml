# yaml-language-server: $schema=../schemas/network.schema.json
# combined.yaml with the axis from velocity differences within frame pair 0 (beyond the
# paper, as rigid_motion_velocity_pairs.yaml): for two points of one body
# v_i - v_j = Omega x (x_i - x_j) is perpendicular to omega, so each record and a random
# partner vote along a great circle.  One difference of velocities instead of the
# acceleration method's two differences in time and a cross product: far less sensitive
# to the flow's errors.  The entries below replace the base's entries of the same names.
extends: combined.yaml
name: combined_velocity_pairs
description: The combined network, the axis from velocity differences within a frame pair (beyond the paper).
links:
  omega_votes:
    kind: constraint
    from: rec0
    fields: [vx, vy, vz]
    to: omega.votes
    relation: rotation_axis_from_velocity_differences
    weight: confidence
    delta: 0.5
    params: {pairs: 2, seed: 0}
