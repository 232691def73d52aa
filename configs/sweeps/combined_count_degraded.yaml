# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The count on data the networks were not made for: combined_count_separate.yaml's first
# 8 two-body scenes with noise on the frames (Gaussian, 3 grey levels of 255) and 10 %
# of the depth unknown (NaN blobs of scale 3 px, the same in every frame), each alone
# and both (netsim.stimuli.degrade; the clean scenes are the grid's first points), at
# the moving prior's default threshold (0.1 px/frame): noise gives a static wall's
# Horn-Schunck flow 0.2 px/frame, so the wall "moves" and votes (the threshold raised:
# combined_count_noise_threshold.yaml).
#   netsim sweep combined_count_degraded --out out/combined_count_degraded --workers 2
name: combined_count_degraded
description: >-
  The several-bodies combined network (combined_bodies_sequential.yaml) on 8 random
  two-body scenes, clean, with frame noise, with holes in the depth, and both: found =
  true count, no duplicate, no phantom.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_sequential.yaml
point: {function: combined_count, texture: gravel, separate: true, n_bodies: 2}
grid:
  populations.moving.unit.threshold: [0.1]
  point.depth_holes: [0.0, 0.1]
  point.noise: [0.0, 3.0]
seeds: [0, 1, 2, 3, 4, 5, 6, 7]
plot:
  x: point.noise
  hue: point.depth_holes
  y: count_ok
  aggregate: mean
  log_y: false
  x_label: noise on the frames (grey levels)
  y_label: {count_ok: share of two-body scenes counted right}
  file: combined_count_degraded.png
