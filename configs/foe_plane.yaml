# yaml-language-server: $schema=../schemas/config.schema.json
# Focus of expansion (Section 3, Figure 4) from the exact flow of an approach to a
# fronto-parallel textured plane; result.json scores the readout foe_star against the
# true FOE (meta truth foe_x, foe_y).
network: ../networks/foe.yaml
description: FOE of the plane approach from exact flow (two Hough levels).
paper_figure: Figure 4
seed: 0
stimulus: {kind: plane_approach, size: 128, depth: 1000.0, speed: 20.0, foe: [70.0, 58.0]}
input: {population: flow, fields: [u, v], source: flow}
run: {steps: 5, progress: false}      # pipeline depth 5: lines, peaks, coarse FOE votes, its peak, fine votes
figures:
  - {population: flow}
  - {population: lines, field: output}
  - {population: foe, field: output}
