# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The noise study of docs/rigid-body.md, Gaussian velocity noise: every method on the same tracks of
# five random motions per noise level.  netsim sweep velocity_noise --out out/velocity_noise
name: velocity_noise
description: >-
  Rigid-body motion from 3-d flow tracks (rigid_tracks, 200 body points, 9 frames) with
  Gaussian velocity noise of 0 to 2 % of the RMS point speed: the pair, great-circle and velocity-pairs networks
  against least squares and RANSAC; errors at the last frame.
config: ../experiment1.yaml
point: {function: rigid_noise, scene: tracks, ratio: 0.0}
grid:
  point.sigma: [0.0, 0.0025, 0.005, 0.01, 0.02]
  point.method: [pair, great_circle, velocity_pairs, lstsq, ransac]
seeds: [0, 1, 2, 3, 4]
seed_key: null   # the seed picks the motion (netsim.paper.noise_study.scene_tracks)
plot:
  x: point.sigma
  y: [omega_deg, magnitude_rel, v_T_rel]
  hue: point.method
  aggregate: median
  worst: true
  log_y: true
  x_label: Gaussian velocity noise (% of RMS speed)
  x_scale: 100
  x_format: "{:.2%}"
  y_scale: {magnitude_rel: 100, v_T_rel: 100}
  y_label: {omega_deg: omega error (deg), magnitude_rel: abs(Omega) error (%),
            v_T_rel: v_T error (% of RMS speed)}
  file: velocity_noise.png
  width: 14
