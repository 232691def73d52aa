# yaml-language-server: $schema=../schemas/config.schema.json
# The combined flow-and-motion network (networks/combined.yaml) on scenes3d's three_bodies:
# a brick box (3.7 deg per frame), a gravel sphere (3.7 deg) and a grass ellipsoid
# (3.3 deg), each partly overlapping another, before the camera-picture wall; 128 x 128,
# focal 128 px, four frames.  One body is found (the network keeps one peak).
# Feedback off: --set populations.gate.unit.enabled=false
network: ../networks/combined.yaml
description: The combined network on three overlapping rigid bodies (feedback on).
paper_figure: Figure 5 (its counterpart, netsim figures --combined)
seed: 0
stimulus: {kind: three_bodies, n_frames: 4}
input: {population: image, fields: [f0, f1, f2, f3], depth_fields: [z0, z1, z2, z3]}
run: {steps: 300, progress: false}
