# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The FOE of the motorcycle from the network's own Horn-Schunck flow (205 steps), and the
# two baselines on the same flow vectors (RANSAC once per seed).
#   netsim sweep foe_outliers_hs --out out/foe_outliers_hs
name: foe_outliers_hs
description: >-
  FOE error of the network, least squares and RANSAC on the Horn-Schunck flow of the
  motorcycle (configs/foe_motorcycle_hs.yaml), no outliers added.
config: ../foe_motorcycle_hs.yaml
point: {function: foe_outliers, flow: network}
grid:
  point.method: [network, least_squares, ransac]
seeds: [0, 1, 2, 3, 4]
seed_key: null   # the seed is RANSAC's
plot:
  x: point.method
  y: error_px
  aggregate: median
  worst: true
  x_label: method
  y_label: {error_px: FOE error (px)}
  file: foe_outliers_hs.png
