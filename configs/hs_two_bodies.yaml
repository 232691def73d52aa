# yaml-language-server: $schema=../schemas/config.schema.json
# Horn-Schunck on a textured 3-d scene with truth (netsim/stimuli/scenes3d.py): a brick box
# and a gravel sphere with different rigid motions (about 3.7 deg per frame each), the
# sphere partly hiding the box, before a static wall; exact flow, depth and labels.
network: ../networks/horn_schunck.yaml
description: Horn-Schunck (modified variant) on two overlapping rigid bodies.
seed: 0
overrides:
  populations.gradient.unit.variant: modified
  populations.flow.unit.lambda: 0.5
stimulus: {kind: two_bodies}
input: {population: image, fields: [f0, f1]}
run: {steps: 101, progress: false}
metrics: {population: flow, fields: [u, v], border: 5, gradient_threshold: 5.0}
figures:
  - {population: flow}
