# yaml-language-server: $schema=../../schemas/sweep.schema.json
# combined_count.yaml with networks/combined_bodies_axis.yaml: the (|Omega|, v_Tk) votes
# only from the records whose velocity differences can have each body's found axis
# (docs/combined.md, "The magnitude stage from the records that can have the axis").
# The same 60 scenes (3 body counts x 20 seeds, the same draws).
#   netsim sweep combined_count_axis --out out/combined_count_axis --workers 2   (32 min on 2 cores)
name: combined_count_axis
description: >-
  The several-bodies combined network with the per-record axis test on the magnitude
  votes (combined_bodies_axis.yaml) on 20 random rendered scenes each of one, two and
  three bodies: found = true count, no duplicate, no phantom; the worst body's axis,
  |Omega|, v_T errors and IoU.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_axis.yaml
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
  file: combined_count_axis.png
