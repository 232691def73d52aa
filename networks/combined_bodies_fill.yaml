# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies.yaml with filling-in at the cut (combined_fill.yaml's, beyond the paper):
# the records within reach px of a change of the cut's labels (every found body's outline,
# also where two bodies touch) send no brightness constraint, so that Horn-Schunck fills
# their flow in from their own side of the cut.  With the feedback off the labels are one
# value everywhere, nothing is cut and nothing masked: combined_bodies' flow, bit for bit.
# The entries below add to the base's.
extends: combined_bodies.yaml
name: combined_bodies_fill
description: The several-bodies combined network whose records at the smoothing cut send no brightness constraint (filled in from their own side).
populations:
  edge:
    kind: retinotopic
    doc: "The records within reach px of a change of the cut's labels: 1 on both sides of every cut link."
    fields: [output]
    unit: {function: boundary_marks, reach: 1}   # 2 loses two_bodies gravel's box (docs/combined.md)
    sites: {labels: {function: sum}}
links:
  edge_in: {kind: one_to_one, from: labels, fields: [potential], to: edge.labels}
  trust0: {kind: mask, from: edge, field: output, invert: true, to: grad0}
