# yaml-language-server: $schema=../schemas/config.schema.json
# Experiment 2 of Ballard & Kimball: the sphere of Experiment 1 with random 3-d noise
# vectors added, as many as the body's vectors (1:1), drawn afresh in every frame inside
# the body's position and velocity bounding boxes (netsim.stimuli.rigid).  Figures 9-11
# repeat Figures 6-8 with the noise; Figure 12 highlights the vectors that recursive
# filtering keeps: those satisfying (4.6) for the found parameters within the tolerance
# (networks/rigid_motion.yaml, links.member_votes.params.tolerance).
# Every choice the paper leaves open is a value here (see configs/experiment1.yaml).
# Run all figures with `netsim figures`; this config alone with `netsim run`.
network: ../networks/rigid_motion.yaml
description: Experiment 2, the sphere of Experiment 1 with as many random 3-d noise vectors (1:1).
paper_figure: Figures 9, 10, 11, 12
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
  noise_ratio: 1.0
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
