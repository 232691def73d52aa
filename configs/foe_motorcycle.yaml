# yaml-language-server: $schema=../schemas/config.schema.json
# Focus of expansion on the Middlebury motorcycle (skimage.data.stereo_motorcycle,
# 125 x 185 after 4x reduction): depth from its disparity, exact flow of a camera
# translating 20 mm per frame toward the FOE (80, 55) px.
network: ../networks/foe.yaml
description: FOE of the motorcycle scene from exact flow.
paper_figure: Figure 4
seed: 0
stimulus: {kind: motorcycle, foe: [80.0, 55.0], speed: 20.0, scale: 4}
input: {population: flow, fields: [u, v], source: flow}
run: {steps: 5, progress: false}      # pipeline depth 5: lines, peaks, coarse FOE votes, its peak, fine votes
figures:
  - {population: flow}
  - {population: foe, field: output}
