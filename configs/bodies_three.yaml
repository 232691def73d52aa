# yaml-language-server: $schema=../schemas/config.schema.json
# Three rigid bodies found one after the other by backward masking (Section 6,
# networks/rigid_bodies.yaml): random motions of the documented texture
# (netsim/stimuli/bodies.py: spheres of 150 points, 1.7 to 5.7 degrees per frame, axes at
# least 20 degrees apart), exact 3-d flow, three frames (the accelerations of the third).
# The network is not told how many bodies there are: `netsim run` prints each body it
# found, its parameters, screw axis and members, and the errors against the labels.
network: ../networks/rigid_bodies.yaml
description: Three rigid bodies with different motions, found by backward masking.
seed: 0
stimulus: {kind: rigid_bodies, n_bodies: 3, n_frames: 3, rng: 3}
input: {population: records, fields: [x, y, z, vx, vy, vz, t], every: 28}
run: {steps: 84, progress: false}
