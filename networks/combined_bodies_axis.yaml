# yaml-language-server: $schema=../schemas/network.schema.json
# combined_bodies_frozen_fill.yaml with Section 6's second step ("all v(x) which cannot
# have the parameter omega have their confidences set to zero") per record: only the
# records that can have body b's found axis vote in its (|Omega|, v_Tk) spaces
# (docs/combined.md, "Random scenes", the magnitude stage):
#   axis_ok_<b>    pair_axis_consistency: 1 for a record whose velocity differences to
#                  8 seeded partners within 24 px of its own depth region are, at the
#                  median, within tolerance (0.2, a sine) of the plane perpendicular to
#                  omega_<b> (coarse and fine readouts, an axis-only rigid_estimate);
#                  0 for all while no axis is found
#   T<k>_axis_<b>, T<k>_fine_axis_<b>
#                  masks from it onto the coarse and fine T votes, ANDed with the gate's
#   axis_late_<b>  axis_ok_<b> one step late, masking the estimate links as gate_late_<b>
#                  does, so the estimate's centroid is the T votes' records'
# The feedback switch (netsim.paper.combined.feedback_off) also sets axis_ok_<b>'s
# enabled: false, so with the feedback off every record votes in every space.
# Without it every unclaimed moving record of every body votes in each body's
# (|Omega|, v_Tk) spaces, and with three bodies the found axis's lines do not win.  A
# region-wise test (region_axis_consistency, combined_bodies_regions.yaml) passed no
# record where two bodies touch at continuous depth (one region, two axes).
extends: combined_bodies_frozen_fill.yaml
name: combined_bodies_axis
description: combined_bodies_frozen_fill with (|Omega|, v_T) votes only from the records whose velocity differences can have each body's found axis (Section 6).
populations:
  axis_ok_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "Backward masking: 1 for the records that can have body <b>'s axis (their velocity differences to partners of their region perpendicular to it); 0 while none is found."
    fields: [potential, output]
    unit: {function: pair_axis_consistency, tolerance: 0.2, pairs: 8, radius: 24.0, seed: 0}
    sites: {records: {function: sum}, motion: {function: sum}, exclude: {function: sum}}
  axis_late_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: retinotopic
    doc: "axis_ok_<b> one step late: the records the T spaces' current votes came from."
    fields: [output]
    unit: {function: delay}
    sites: {input: {function: sum}}
links:
  axis_est_<b>:
    foreach: {b: [1, 2, 3, 4]}
    kind: rigid_estimate
    from: rec0
    to: axis_ok_<b>.motion
    readouts: [omega_star_<b>, omega_fine_star_<b>]
    omega: [omega_star_<b>, omega_fine_star_<b>]
  axis_rec_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: rec0, fields: [vx, vy, vz, confidence, region], to: axis_ok_<b>.records}
  axis_exclude_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: before_<b>, fields: [output], to: axis_ok_<b>.exclude}
  T<k>_axis_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: axis_ok_<b>, field: output, to: T<k>_votes_<b>}
  T<k>_fine_axis_<b>: {foreach: {k: [x, y, z], b: [1, 2, 3, 4]}, kind: mask, from: axis_ok_<b>, field: output, to: T<k>_fine_votes_<b>}
  axis_late_in_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: one_to_one, from: axis_ok_<b>, fields: [output], to: axis_late_<b>.input}
  motion_est_axis_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: mask, from: axis_late_<b>, field: output, to: motion_est_<b>}
  motion_hold_axis_<b>: {foreach: {b: [1, 2, 3, 4]}, kind: mask, from: axis_late_<b>, field: output, to: motion_hold_<b>}
