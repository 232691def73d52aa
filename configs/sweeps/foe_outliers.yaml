# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The FOE outlier study of docs/constraint-transforms.md: the same corrupted flow through
# the two-level Hough network, least squares and RANSAC, five seeds per cell.
#   netsim sweep foe_outliers --out out/foe_outliers
name: foe_outliers
description: >-
  FOE error against the fraction of flow vectors replaced by random vectors, for the
  plane approach, the random-depth points and the motorcycle (exact flow): the network
  (networks/foe.yaml), a least-squares line intersection and RANSAC (1 px, 1000 trials).
config: ../foe_plane.yaml
grid:
  config: [../foe_plane.yaml, ../foe_points.yaml, ../foe_motorcycle.yaml]
  point.fraction: [0.0, 0.25, 0.5, 0.75]
  point.method: [network, least_squares, ransac]
point: {function: foe_outliers, flow: truth}
seeds: [0, 1, 2, 3, 4]
seed_key: null   # the seed picks the outliers (netsim.analysis.foe.with_outliers)
plot:
  x: point.fraction
  y: error_px
  facet: config
  hue: point.method
  aggregate: median
  worst: true
  log_y: true
  x_scale: 100
  x_label: flow vectors replaced by random vectors (%)
  x_format: "{:.0%}"
  y_label: {error_px: FOE error (px)}
  title: FOE error vs outliers (5 seeds per point)
  file: foe_outliers.png
  width: 13
