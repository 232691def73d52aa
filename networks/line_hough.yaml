# yaml-language-server: $schema=../schemas/network.schema.json
# The Hough line transform as a constraint link (Section 2, "Hough Methodology"):
#   <(x, y), (r, theta), r = x cos(theta) + y sin(theta)>
# Edge pixels of a binary image vote along their sinusoids.  With sampling: bins, delta
# 0.5 and these axes (r: -D..D in 1 px steps with D = ceil(hypot(H, W)), theta: the 180
# angles of skimage.transform.hough_line) H(r, theta) equals hough_line's accumulator for
# a 128 x 128 image (tests/relations/test_hough_line.py).  Lines are the maxima: a winner-take-all
# population keeps them and a readout reports the best three.
name: line_hough
description: Straight-line Hough transform of a binary edge image.
retina: [128, 128]
populations:
  edges:
    kind: retinotopic
    fields: [edge]              # 1 at edge pixels (set from an image), 0 elsewhere
  lines:
    kind: parameter
    axes:
      - {name: r, range: [-182, 182], bins: 365, units: px}
      - {name: theta, range: [-1.5707963267948966, 1.5533430342749532], bins: 180, units: rad}
    unit: {function: accumulator, normalise: false}   # output H (counts), as hough_line
    sites: {votes: {function: sum}}
  line_peaks:
    kind: parameter
    fields: [output]
    axes:
      - {name: r, range: [-182, 182], bins: 365, units: px}
      - {name: theta, range: [-1.5707963267948966, 1.5533430342749532], bins: 180, units: rad}
    unit: {function: winner_take_all, radius: 5}
    sites: {input: {function: sum}}
links:
  edge_votes:
    kind: constraint
    from: edges
    to: lines.votes
    relation: line_through_point
    weight: edge
    delta: 0.5
    rounding: half_away
    params: {origin: [0, 0], sampling: bins}
  wta: {kind: one_to_one, from: lines, to: line_peaks.input}
  best_lines: {kind: readout, from: line_peaks, values_from: lines, k: 3, min_separation: 5,
               threshold: 10, refine: quadratic}
