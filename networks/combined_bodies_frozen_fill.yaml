# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_frozen.yaml with filling-in at the cut (combined_bodies_fill.yaml's,
# beyond the paper): the records within reach (1) px of a change of the cut's labels send
# no brightness constraint, so Horn-Schunck fills their flow in from their own side.
# With the feedback off nothing is cut or masked: combined_bodies_frozen's flow.
# And a region moves when half (fraction 0.5) of its records' image flow (flow0, px per
# frame) is at least moving's threshold (0.1 px/frame), not a quarter of their 3-d speeds
# at least 0.03 length units per frame: the flow's noise is in pixels, while a 3-d speed
# threshold is a property of the scene's scale.  A slow body (random_bodies(1) of
# seed 8: 3-d speeds 0.016 median, image flow 0.47 px/frame, 97 % of its records at
# 0.1 px/frame) did not move under the 3-d threshold and was never found; beside a large
# fast body Horn-Schunck carries 0.1 px/frame onto 30 % of the wall (two bodies, seed 1,
# step 100), which a quarter let vote for the second body (docs/combined.md, "Random
# scenes").
extends: combined_bodies_frozen.yaml
name: combined_bodies_frozen_fill
description: combined_bodies_frozen whose records at the smoothing cut send no brightness constraint (filled in from their own side), and whose regions move by their image flow.
populations:
  image_speed:
    kind: retinotopic
    doc: "The image speed of flow0 (px per frame): which depth regions move."
    fields: [output]
    unit: {function: norm}
    sites: {input: {function: sum}}
  moving:
    kind: retinotopic
    doc: "The image speed of the records of the depth regions that move as a whole (0 elsewhere): the gates' prior; still, 1 for the other regions' records."
    fields: [potential, output, still]
    unit: {function: region_moving, threshold: 0.1, fraction: 0.5}
    sites: {speed: {function: sum}, region: {function: sum}}
  edge:
    kind: retinotopic
    doc: "The records within reach px of a change of the cut's labels: 1 on both sides of every cut link."
    fields: [output]
    unit: {function: boundary_marks, reach: 1}
    sites: {labels: {function: sum}}
links:
  image_speed_in: {kind: one_to_one, from: flow0, fields: [u, v], to: image_speed.input}
  moving_speed: {kind: one_to_one, from: image_speed, fields: [output], to: moving.speed}
  edge_in: {kind: one_to_one, from: labels, fields: [potential], to: edge.labels}
  trust0: {kind: mask, from: edge, field: output, invert: true, to: grad0}
