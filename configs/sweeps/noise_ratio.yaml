# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The noise study of docs/rigid-body.md, noise vectors: every method on the same tracks of
# five random motions per noise ratio.  netsim sweep noise_ratio --out out/noise_ratio
name: noise_ratio
description: >-
  Rigid-body motion from 3-d flow tracks (rigid_tracks, 200 body points, 9 frames) with
  0 to 4 noise vectors per body point: the pair, great-circle and velocity-pairs networks
  against least squares and RANSAC; errors at the last frame.
config: ../experiment1.yaml
point: {function: rigid_noise, scene: tracks, sigma: 0.0}
grid:
  point.ratio: [0.0, 0.5, 1.0, 2.0, 4.0]
  point.method: [pair, great_circle, velocity_pairs, lstsq, ransac]
seeds: [0, 1, 2, 3, 4]
seed_key: null   # the seed picks the motion (netsim.paper.noise_study.scene_tracks)
plot:
  x: point.ratio
  y: [omega_deg, magnitude_rel, v_T_rel]
  hue: point.method
  aggregate: median
  worst: true
  log_y: true
  x_label: noise vectors per body point
  x_format: "{:g}:1"
  y_scale: {magnitude_rel: 100, v_T_rel: 100}
  y_label: {omega_deg: omega error (deg), magnitude_rel: abs(Omega) error (%),
            v_T_rel: v_T error (% of RMS speed)}
  file: noise_ratio.png
  width: 14
