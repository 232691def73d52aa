# yaml-language-server: $schema=../schemas/config.schema.json
# Focus of expansion from the exact flow of 2,000 points at random depths (500-2000).
network: ../networks/foe.yaml
description: FOE of translation through random-depth points, exact flow.
paper_figure: Figure 4
seed: 0
stimulus: {kind: random_points, n_points: 2000, size: 128, foe: [50.0, 75.0], seed: 0}
input: {population: flow, fields: [u, v], source: flow}
run: {steps: 5, progress: false}      # pipeline depth 5: lines, peaks, coarse FOE votes, its peak, fine votes
figures:
  - {population: lines, field: output}
  - {population: foe, field: output}
