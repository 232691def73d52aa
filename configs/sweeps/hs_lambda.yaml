# yaml-language-server: $schema=../../schemas/sweep.schema.json
# Horn-Schunck on Sinusoid 1 against lambda, both derivative variants, two frame sizes
# (the example of docs/sweeps.md): netsim sweep hs_lambda --out out/hs_lambda
name: hs_lambda                      # default: the file's stem
config: ../hs_sinusoid1.yaml         # the base config: a path relative to this file, or a shipped name
set: {run.steps: 100, figures: []}   # every point: key path -> value (as netsim run --set)
point: {function: run}               # what runs at a point (default: run, as netsim run does)
grid:                                # every combination, first key outermost
  populations.flow.unit.lambda: [0.25, 0.5, 1.0, 2.0]
  populations.gradient.unit.variant: [original, modified]
sample:                              # optional: n random draws (times the grid)
  n: 2
  seed: 1
  keys:
    stimulus.shape: {choices: [[64, 64], [100, 100]]}
seeds: [0]                           # innermost axis; each written to seed_key
seed_key: seed                       # default: the config's seed (null: the point function only)
imports: []                          # modules every worker imports first (names or .py files)
plot:                                # plot.png and summary.md in the output folder
  x: populations.flow.unit.lambda
  y: [metrics.epe, metrics.aae_deg]  # columns of results.csv, one panel each
  hue: populations.gradient.unit.variant # one line per value
  aggregate: median                  # over the points sharing x and hue (here the two shapes)
  worst: true                        # dotted: the largest value; summary.md: "median (worst)"
  x_label: lambda
