# yaml-language-server: $schema=../schemas/config.schema.json
# The combined flow-and-motion network (networks/combined.yaml) on scenes3d's two_bodies: a
# brick box (3.7 deg per frame) partly hidden by a gravel sphere (3.7 deg per frame about
# another axis) before a static wall with the camera picture, 128 x 128, focal 128 px, four
# frames.  One body is found (the network keeps one peak; several bodies by backward
# masking: --set network=../networks/combined_bodies.yaml, docs/combined.md).  Feedback
# off: --set populations.gate.unit.enabled=false
network: ../networks/combined.yaml
description: The combined network on two overlapping rigid bodies (feedback on).
paper_figure: Figure 5 (its counterpart, netsim figures --combined)
seed: 0
stimulus: {kind: two_bodies, n_frames: 4}
input: {population: image, fields: [f0, f1, f2, f3], depth_fields: [z0, z1, z2, z3]}
run: {steps: 300, progress: false}
