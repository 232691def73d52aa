# yaml-language-server: $schema=../../schemas/sweep.schema.json
# combined_count_degraded.yaml's clean and noisy scenes (3 grey levels) with the moving
# prior's threshold raised from 0.1 to 0.4 px/frame, above what the noise gives a still
# wall: what the noise costs then, and what the higher threshold costs on clean scenes.
#   netsim sweep combined_count_noise_threshold --out out/combined_count_noise_threshold --workers 2
name: combined_count_noise_threshold
description: >-
  The several-bodies combined network (combined_bodies_sequential.yaml) with the moving
  prior at 0.4 px/frame on 8 random two-body scenes, clean and with frame noise: found =
  true count, no duplicate, no phantom.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_sequential.yaml
point: {function: combined_count, texture: gravel, separate: true, n_bodies: 2}
grid:
  populations.moving.unit.threshold: [0.4]
  point.depth_holes: [0.0]
  point.noise: [0.0, 3.0]
seeds: [0, 1, 2, 3, 4, 5, 6, 7]
plot:
  x: point.noise
  y: count_ok
  aggregate: mean
  log_y: false
  x_label: noise on the frames (grey levels)
  y_label: {count_ok: share of two-body scenes counted right}
  file: combined_count_noise_threshold.png
