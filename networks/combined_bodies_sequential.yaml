# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_axis.yaml with the bodies searched one after another (Section 6: the
# records of a found body are masked out, the spaces re-accumulate from the residue, and
# then the next body is found): body b's gate admits voters only while body b - 1 is
# found (gate_<b>.prior is the product of the moving records' speed and gate_<b-1>'s
# found, links after_<b>).  Without it bodies 2 .. 4 vote from the same unclaimed
# records while body 2 is not found, so their spaces are the same and two of them can
# be found on the same step as the same body (three bodies, seed 10 of the count sweep:
# bodies 3 and 4 both found the 618 px sphere at step 210 and again at 300).  Once a
# body is held its gate keeps its voters whatever the earlier bodies do (hold, freeze).
extends: combined_bodies_axis.yaml
name: combined_bodies_sequential
description: combined_bodies_axis with each body's gate open only while the body before it is found (the bodies searched one after another).
populations:
  gate_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Body <b>'s masks: output, who votes (frozen once held; before body <b> is found, none while body <b> - 1 is not found); marks, its members' surface (0 when not found); closed = 1 - output; found, the confidence threshold; held, 1 while closed on its marks."
    fields: [output, marks, closed, found, held]
    unit: {function: body_gate, prior_threshold: 0.005, min_marks: 0.2, min_found: 0.02, hold: true, freeze: true, enabled: true}
    sites: {marks: {function: sum}, prior: {function: product}, exclude: {function: sum}}
links:
  after_2: {kind: one_to_one, from: gate_1, fields: [found], to: gate_2.prior}
  after_3: {kind: one_to_one, from: gate_2, fields: [found], to: gate_3.prior}
  after_4: {kind: one_to_one, from: gate_3, fields: [found], to: gate_4.prior}
