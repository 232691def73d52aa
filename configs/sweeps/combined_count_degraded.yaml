# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The count on data the networks were not made for: combined_count_separate.yaml's first
# 10 one- and two-body scenes with noise on the frames (Gaussian, 3 grey levels of 255)
# and 10 % of the depth unknown (NaN blobs of scale 3 px, the same in every frame), each
# alone and both (netsim.stimuli.degrade; the clean scenes are the grid's first column).
#   netsim sweep combined_count_degraded --out out/combined_count_degraded --workers 2
name: combined_count_degraded
description: >-
  The several-bodies combined network (combined_bodies_sequential.yaml) on 10 random
  one- and two-body scenes, clean, with frame noise, with holes in the depth, and both:
  found = true count, no duplicate, no phantom; the worst body's axis error and IoU.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_sequential.yaml
point: {function: combined_count, texture: gravel, separate: true}
grid:
  point.n_bodies: [1, 2]
  point.noise: [0.0, 3.0]
  point.depth_holes: [0.0, 0.1]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
plot:
  x: point.depth_holes
  hue: point.noise
  facet: point.n_bodies
  y: count_ok
  aggregate: mean
  log_y: false
  x_label: share of the depth unknown
  y_label: {count_ok: share of scenes counted right}
  file: combined_count_degraded.png
