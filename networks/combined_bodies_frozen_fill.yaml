# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_frozen.yaml with filling-in at the cut (combined_bodies_fill.yaml's,
# beyond the paper): the records within reach (1) px of a change of the cut's labels send
# no brightness constraint, so Horn-Schunck fills their flow in from their own side.
# With the feedback off nothing is cut or masked: combined_bodies_frozen's flow.
extends: combined_bodies_frozen.yaml
name: combined_bodies_frozen_fill
description: combined_bodies_frozen whose records at the smoothing cut send no brightness constraint (filled in from their own side).
populations:
  edge:
    kind: retinotopic
    doc: "The records within reach px of a change of the cut's labels: 1 on both sides of every cut link."
    fields: [output]
    unit: {function: boundary_marks, reach: 1}
    sites: {labels: {function: sum}}
links:
  edge_in: {kind: one_to_one, from: labels, fields: [potential], to: edge.labels}
  trust0: {kind: mask, from: edge, field: output, invert: true, to: grad0}
