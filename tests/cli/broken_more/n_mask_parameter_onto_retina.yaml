name: mask_shapes
retina: input
populations:
  image: {kind: retinotopic, fields: [f0, f1]}
  marks:
    kind: parameter
    axes: [{name: a, range: [0, 1], bins: 5}]
  flow:
    kind: retinotopic
    fields: [u, v]
    unit: {function: horn_schunck, lambda: 10.0}
    sites: {avg: {function: mean}, grad: {function: sum}}
links:
  avg: {kind: stencil, from: flow, fields: [u, v], to: flow.avg, offsets: [[0, 1]], weights: [1]}
  cut: {kind: mask, from: marks, to: avg}
