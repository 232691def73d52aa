# yaml-language-server: $schema=../schemas/network.schema.json
# Focus of expansion from optic flow (Ballard & Kimball, Section 3, Figure 4): two
# constraint transforms in a pipeline.
#   level 1  <(x, y, u, v), (r, theta), theta = atan2(-u, v); r = x cos(theta) + y sin(theta)>
#   level 2  <(r, theta), (a, b), r/2 = a cos(theta) + b sin(theta)>, FOE at (2a, 2b)
# Angle convention: (cos, sin) of theta is the line's normal, so tan(theta) = -u/v (the
# paper's tan(theta) = u/v measures theta from the line's direction); see
# docs/constraint-transforms.md.  The FOE space is parametrised in pixels,
# (foe_x, foe_y) = origin + (2a, 2b) (relation parameter parametrisation: foe).
# Sized from the data (netsim.spec.quantities): r covers +-diagonal, the coarse FOE space the
# image and 1.25 image sizes beyond every edge, at bins that keep their count (so their size
# follows the image: 1.2 px for 128 px, 9.3 px for 1024 px); a finer space re-centred on the
# coarse maximum (the paper's rescaling, Figure 7b) takes every flow vector's line again
# (foe_from_flow) over +-3 % of the diagonal, and its readout foe_star reads the FOE as the
# coarse maximum plus the fine offset (offset_by).
# Pipeline: step 1 votes into (r, theta), step 2 its peaks, step 3 votes into the coarse FOE
# space, step 4 its peak, step 5 the fine votes; after 5 steps foe_star holds the FOE.
name: foe
description: Focus of expansion by two Hough levels, flow -> (r, theta) -> (foe_x, foe_y).
retina: input
populations:
  flow:
    kind: retinotopic
    fields: [u, v]            # set by the input schedule (exact flow) or a flow network
  lines:
    kind: parameter
    doc: H(r, theta); radial flow puts its maxima on a circle through the origin.
    axes:
      - {name: r, range: [-diagonal, diagonal], bins: 1025, units: px}
      - {name: theta, range: [-1.5707963267948966, 1.5620696805349010], bins: 360, units: rad}
    unit: {function: accumulator, mode: integrate}
    sites: {votes: {function: sum}}
  line_peaks:
    kind: parameter
    doc: Local maxima of C(r, theta) (winner-take-all); the other units fall silent.
    fields: [output]
    axes:
      - {name: r, range: [-diagonal, diagonal], bins: 1025, units: px}
      - {name: theta, range: [-1.5707963267948966, 1.5620696805349010], bins: 360, units: rad}
    unit: {function: winner_take_all, radius: 1}
    sites: {input: {function: sum}}
  foe:
    kind: parameter
    doc: H(foe_x, foe_y) from the lines; its maximum is the focus of expansion.
    axes:
      - {name: foe_x, range: [-1.25 * width, 2.25 * width], bins: 385, units: px}
      - {name: foe_y, range: [-1.25 * height, 2.25 * height], bins: 385, units: px}
    unit: {function: accumulator, mode: replace}   # re-voted from the current peaks
    sites: {votes: {function: sum}}
  foe_peaks:
    kind: parameter
    fields: [output]
    axes:
      - {name: foe_x, range: [-1.25 * width, 2.25 * width], bins: 385, units: px}
      - {name: foe_y, range: [-1.25 * height, 2.25 * height], bins: 385, units: px}
    unit: {function: winner_take_all, radius: 2}
    sites: {input: {function: sum}}
  foe_fine:
    kind: parameter
    doc: H(d_foe_x, d_foe_y) around the coarse maximum; every flow vector votes along its line.
    axes:
      - {name: d_foe_x, range: [-0.03 * diagonal, 0.03 * diagonal], bins: 121, units: px}
      - {name: d_foe_y, range: [-0.03 * diagonal, 0.03 * diagonal], bins: 121, units: px}
    unit: {function: accumulator, mode: replace}   # re-voted as the coarse readout settles
    sites: {votes: {function: sum}}
links:
  line_votes:
    kind: constraint
    from: flow
    fields: [u, v]
    to: lines.votes
    relation: flow_line
    delta: 0.5
    params: {origin: [0, 0], min_speed: 1.0e-6}
  line_wta: {kind: one_to_one, from: lines, to: line_peaks.input}
  foe_votes:
    kind: constraint
    from: line_peaks
    to: foe.votes
    relation: foe_from_lines
    weight: output            # each line votes with its confidence C(r, theta)
    delta: 0.5
    params: {origin: [0, 0], parametrisation: foe}
  foe_wta: {kind: one_to_one, from: foe, to: foe_peaks.input}
  foe_coarse_star:
    kind: readout
    from: foe_peaks
    values_from: foe          # refine on the accumulator, not the silent WTA neighbours
    refine: centroid
    radius: 2
  foe_fine_votes:
    kind: constraint
    from: flow
    fields: [u, v]
    to: foe_fine.votes
    relation: foe_from_flow
    readouts: [foe_coarse_star]
    delta: 0.5
    params: {min_speed: 1.0e-6, centre: [foe_coarse_star]}
  foe_star:                   # the FOE: the coarse maximum plus the fine offset
    kind: readout
    from: foe_fine
    offset_by: foe_coarse_star
    refine: centroid
    radius: 2
