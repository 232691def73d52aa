# yaml-language-server: $schema=../schemas/config.schema.json
# The combined flow-and-motion network (networks/combined.yaml) on scenes3d's one_body: a
# brick-textured box 4 units away rotating 3.5 deg per frame (|Omega| = 0.0616 rad/frame)
# before a static wall with the camera picture, 128 x 128, focal length 128 px, four
# frames.  Feedback off, the network otherwise unchanged:
#   netsim run combined_one_body --set populations.gate.unit.enabled=false
network: ../networks/combined.yaml
description: The combined network on one rigid body before a static wall (feedback on).
paper_figure: Figure 5 (its counterpart, netsim figures --combined)
seed: 0
stimulus: {kind: one_body, n_frames: 4}
input: {population: image, fields: [f0, f1, f2, f3], depth_fields: [z0, z1, z2, z3]}
run: {steps: 300, progress: false}
