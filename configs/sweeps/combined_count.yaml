# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Issue 10's count line: the number of bodies found equals the truth in at least 19 of 20
# random scenes each for one, two and three bodies, no duplicate, no phantom.  Each point
# draws random_bodies(n_bodies) from its seed (redrawn until every body covers 3 % of the
# image), gravel on every body, before the camera-picture wall; 128 x 128, focal 128 px,
# four frames, 300 steps, feedback on, networks/combined_bodies_frozen_fill.yaml.
#   netsim sweep combined_count --out out/combined_count --workers 2     (45 min on 2 cores)
name: combined_count
description: >-
  The several-bodies combined network (combined_bodies_frozen_fill.yaml) on 20 random
  rendered scenes each of one, two and three bodies: found = true count, no duplicate, no
  phantom; the worst body's axis, |Omega|, v_T errors and IoU.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_frozen_fill.yaml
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
  file: combined_count.png
