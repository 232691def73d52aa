name: tiny
retina: [8, 8]
populations:
  a: {kind: retinotopic, fields: [output]}
  b: {kind: retinotopic, fields: [output], sites: {input: {}}}
links:
  ab:
    kind: stencill
    from: a
    to: b.input
    offsets: [[0, 1]]
