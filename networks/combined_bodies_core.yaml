# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_fine.yaml with the fine axis (omega_fine_<b>) voted by the interior of
# gate_<b>'s records only: core_<b> keeps a record when every record within 2 px (a 5 x 5
# window, the stencil's offsets) is one of gate_<b>'s, so the records at an occluding
# boundary, whose flow and v_z are the edge's, do not refine the axis.  The coarse axis,
# the (|Omega|, v_Tk) spaces, the estimate and the members are combined_bodies_fine.yaml's.
# The entries below replace the base's entries of the same names.
extends: combined_bodies_fine.yaml
name: combined_bodies_core
description: combined_bodies_fine.yaml with the fine axis voted by the interior (2 px eroded) of each body's gate.
populations:
  core_<b>:
    foreach: &bodies {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "1 where every record within the 5 x 5 window is one of gate_<b>'s voters (the mean of their output is 1): the voters eroded by 2 px."
    fields: [potential, output]
    unit: {function: threshold, theta: 0.999}
    sites: {input: {function: mean}}
links:
  core_in_<b>:
    foreach: *bodies
    kind: stencil
    from: gate_<b>
    fields: [output]
    to: core_<b>.input
    offsets: [[-2, -2], [-2, -1], [-2, 0], [-2, 1], [-2, 2], [-1, -2], [-1, -1], [-1, 0], [-1, 1], [-1, 2], [0, -2], [0, -1], [0, 0], [0, 1], [0, 2], [1, -2], [1, -1], [1, 0], [1, 1], [1, 2], [2, -2], [2, -1], [2, 0], [2, 1], [2, 2]]
  omega_fine_mask_<b>: {foreach: *bodies, kind: mask, from: core_<b>, field: output, to: omega_fine_votes_<b>}
