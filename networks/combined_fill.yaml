# yaml-language-server: $schema=../schemas/network.schema.json
# combined_warped.yaml with filling-in at the cut (beyond the paper): the records within
# reach px of the smoothing cut (edge: boundary_marks of segment, the cut's marks) send no
# brightness constraint (trust<k>: a mask on the grad<k> links, inverted), so that Horn-
# Schunck fills their flow in from their own side of the cut alone.  At an occluding
# boundary the derivatives (presmoothed, and frame k + 1 sampled at x + w) mix the body's
# texture with the wall's, and the wall's pixels ahead of the body are occluded in the next
# frame: the brightness constraint is wrong there on both sides, which cutting the smoothing
# links alone does not mend (the true cut lowers the band error by 17.5 % on one_body, the
# true cut with the band's constraints masked by 45 %; docs/combined.md, "Filling in at the
# cut").  With the feedback off the segment marks every record, nothing is cut and nothing
# masked: the flow is combined_warped's, bit for bit.
# The entries below add to the base's.
extends: combined_warped.yaml
name: combined_fill
description: The combined network (warped flow, velocity pairs) whose records at the smoothing cut send no brightness constraint (filled in from their own side).
populations:
  edge:
    kind: retinotopic
    doc: "The records within reach px of a change of the cut's marks (segment): 1 on both sides of every cut link."
    fields: [output]
    unit: {function: boundary_marks, reach: 2}
    sites: {labels: {function: sum}}
links:
  edge_in: {kind: one_to_one, from: segment, fields: [output], to: edge.labels}
  trust<k>: {foreach: {k: [0, 1, 2]}, kind: mask, from: edge, field: output, invert: true, to: grad<k>}
