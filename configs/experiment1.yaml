# yaml-language-server: $schema=../schemas/config.schema.json
# Experiment 1 of Ballard & Kimball: 3-d flow vectors generated from a rigid body with
# known parameters (Figure 6), no noise, nine frames.  Figure 7: H(omega_y, omega_z) after
# the first three frames (7a) and nine frames in the rescaled space (7b); Figure 8: the
# three (|Omega|, v_Tk) spaces at the third frame (8a) and summed over nine frames (8b).
# Every choice the paper leaves open is a value here: body (a sphere of 200 points, radius
# 1, centre 4 focal lengths in front of the eye), motion (the paper's description: the
# body's origin at the viewer at t = 0, (4.2)), dt = 1 frame, exact trajectories, and in
# the network the bins, ranges and tolerances (networks/rigid_motion.yaml).
# Run all figures with `netsim figures`; this config alone with `netsim run`.
network: ../networks/rigid_motion.yaml
description: Experiment 1, noise-free 3-d flow of a rotating and translating sphere, 9 frames.
paper_figure: Figures 6, 7, 8
seed: 0
stimulus:
  kind: rigid_tracks
  shape: sphere
  size: 1.0
  n_points: 200
  centre: [0.0, 0.0, -3.0]
  x_b: viewer
  v_b: [0.02, -0.01, 0.03]
  angular_velocity: [0.03, 0.05, 0.04]
  n_frames: 9
  dt: 1.0
  sampling: exact
  noise_ratio: 0.0
  velocity_noise: 0.0
  rng: 1
# The measurement noise of the records' velocities, declared once for the data: the
# quantity velocity_noise that every vote carrying it takes (docs/your-data.md; null:
# an npz archive's velocity_noise, else 0, the paper's exact votes).  The stimulus's
# velocity_noise above adds noise to the generated tracks; this says how noisy they are.
measurement: {velocity_noise: null}
input: {population: records, fields: [x, y, z, vx, vy, vz, t], every: 7}
run: {steps: 63, progress: false}
probes:
  - {population: members, fields: [potential], every: 7}
