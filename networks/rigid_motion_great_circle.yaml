# yaml-language-server: $schema=../schemas/network.schema.json
# rigid_motion.yaml with the alternative axis constraint: every acceleration is perpendicular
# to omega (a . omega = 0, (4.3)), so each a1 votes along a great circle of the omega space
# instead of the pair method's one point (4.4).  Everything after omega is the base network;
# the two links below replace the base's links of the same names.
#   omega   <(a1, a2), (omega_y, omega_z), rotation_axis_great_circle>, coarse, all frames
extends: rigid_motion.yaml
name: rigid_motion_great_circle
description: Rigid body motion with the alternative axis constraint a . omega = 0, then (4.7).
links:
  omega_votes: &great_circle
    kind: constraint
    from: accel
    fields: [a1x, a1y, a1z, a2x, a2y, a2z]
    to: omega.votes
    relation: rotation_axis_great_circle
    weight: valid
    delta: 0.5
    params: {}
  omega_fine_votes:
    <<: *great_circle
    from: accel_late
    to: omega_fine.votes
    readouts: [omega_star]
    params: {centre: [omega_star]}
