name: tiny
retina: [8, 8]
populations:
  flow: {kind: retinotopic, fields: [u, v], sites: {avg: {function: mean}}}
links:
  avg:
    kind: stencil
    from: flow
    to: flow.avg
    offsets:
      - [0, 1]
      - [1, 0, 0]
