# yaml-language-server: $schema=../../schemas/sweep.schema.json
# combined_count_sequential.yaml on scenes solids can make: random_bodies(separate=true)
# draws each body again until its bounding sphere is 0.1 clear of the others', where
# the scenes of the other count sweeps let two solids pass through each other (14 of the
# 20 three-body scenes and 4 of the 20 two-body ones had a pair that surely did: their
# centres closer than the sum of their inscribed radii; docs/combined.md).  The same
# seeds; a seed's bodies differ from the other files' wherever a redraw was needed.
#   netsim sweep combined_count_separate --out out/combined_count_separate --workers 2
name: combined_count_separate
description: >-
  The several-bodies combined network (combined_bodies_sequential.yaml) on 20 random
  rendered scenes each of one, two and three bodies that do not intersect: found = true
  count, no duplicate, no phantom; the worst body's axis, |Omega|, v_T errors and IoU.
config: ../combined_three_bodies.yaml
set:
  figures: []
  network: ../networks/combined_bodies_sequential.yaml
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
  file: combined_count_separate.png
