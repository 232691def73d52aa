# yaml-language-server: $schema=../../schemas/sweep.schema.json
# combined_count_separate.yaml (the same scenes: solids that do not intersect) with
# combined_bodies_small.yaml: combined_bodies_signed whose bodies are found at 1.2 % of
# the records, not 2 % (docs/combined.md, "The confidence threshold and the smallest
# bodies").
#   netsim sweep combined_count_small --out out/combined_count_small --workers 2
name: combined_count_small
description: >-
  combined_bodies_small.yaml (combined_bodies_signed whose bodies
  are found at 1.2 % of the records, not 2 %) on
  20 random rendered scenes each of one, two and three bodies that do not intersect:
  found = true count, no duplicate, no phantom; the worst body's axis, |Omega|, v_T errors and IoU.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_small.yaml
point: {function: combined_count, texture: gravel, separate: true}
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
  file: combined_count_small.png
