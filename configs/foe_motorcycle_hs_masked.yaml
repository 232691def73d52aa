# yaml-language-server: $schema=../schemas/config.schema.json
# configs/foe_motorcycle_hs.yaml on networks/foe_hs_masked.yaml: the same scene and
# Horn-Schunck flow, but flow vectors slower than 0.25 px/frame (about a quarter of
# them) cast no line vote (a mask on the constraint family line_votes).  FOE error 0.47 px
# against the unmasked network's 0.66 px (docs/constraint-transforms.md).  Compare with
#   netsim run foe_motorcycle_hs --out runs/foe_hs
#   netsim run foe_motorcycle_hs_masked --out runs/foe_hs_masked
network: ../networks/foe_hs_masked.yaml
description: FOE of the motorcycle scene from Horn-Schunck flow, slow vectors masked out.
paper_figure: Figure 4
seed: 0
overrides:
  populations.gradient.unit.variant: modified
  populations.flow.unit.lambda: 10.0
stimulus: {kind: motorcycle, foe: [80.0, 55.0], speed: 20.0, scale: 4}
input: {population: image, fields: [f0, f1]}
run: {steps: 206, progress: false}   # one step more than foe_hs: the speed units
metrics: {population: flow, fields: [u, v], border: 5}
figures:
  - {population: flow}
  - {population: speed}
  - {population: foe, field: output}
