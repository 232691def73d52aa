name: tiny
retina: [8, 8]
populations:
  flow: {kind: retinotopic, fields: [u, v], sites: {avg: {function: mean}}}
  marks: {kind: retinotopic, fields: [output]}
links:
  avg: {kind: stencil, from: flow, to: flow.avg, offsets: [[0, 1], [0, -1]]}
  cut:
    kind: mask
    from: marks
    to: avg
    rule: smae
