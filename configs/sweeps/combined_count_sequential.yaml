# yaml-language-server: $schema=../../schemas/sweep.schema.json
# combined_count.yaml with networks/combined_bodies_sequential.yaml: the per-record axis
# test on the (|Omega|, v_Tk) votes (combined_bodies_axis.yaml) and the bodies searched one
# after another (body b's gate open only while body b - 1 is found; docs/combined.md,
# "The bodies one after another").  The same 60 scenes (3 body counts x 20 seeds).
#   netsim sweep combined_count_sequential --out out/combined_count_sequential --workers 2   (18 min on 2 cores)
name: combined_count_sequential
description: >-
  The several-bodies combined network with the per-record axis test on the magnitude
  votes and the bodies searched one after another (combined_bodies_sequential.yaml) on 20
  random rendered scenes each of one, two and three bodies: found = true count, no
  duplicate, no phantom; the worst body's axis, |Omega|, v_T errors and IoU.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_sequential.yaml
# separate: false, the scenes as drawn before 2026-12-18 (solids could intersect), which
# the numbers recorded for this file are of; combined_count_separate.yaml draws solids.
point: {function: combined_count, texture: gravel, separate: false}
grid:
  point.n_bodies: [1, 2, 3]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
plot:
  x: point.n_bodies
  y: [count_ok, worst_axis_deg, min_iou]
  aggregate: mean
  log_y: false
  x_label: bodies in the scene
  y_label: {count_ok: share of scenes counted right, worst_axis_deg: worst body's axis error (deg),
            min_iou: smallest body IoU}
  file: combined_count_sequential.png
