# yaml-language-server: $schema=../schemas/config.schema.json
# Time to adjacency (Section 3) for the approach to a fronto-parallel plane at 1000 mm,
# 20 mm per frame: every vector predicts t = (1000 - 20) / 20 = 49 frames.
network: ../networks/time_to_adjacency.yaml
description: Time to adjacency of the plane approach, exact flow.
paper_figure: Section 3 (time to adjacency)
seed: 0
stimulus: {kind: plane_approach, size: 128, depth: 1000.0, speed: 20.0, foe: [70.0, 58.0]}
input: {population: flow, fields: [u, v], source: flow}
run: {steps: 7, progress: false}      # 5 for the FOE, 1 for the coarse t votes, 1 for the fine
figures:
  - {population: tta, field: output}
