name: tiny
retina: [8, 8]
populations:
  a: {kind: retinotopic, shape: [4, 4], fields: [output]}
  b: {kind: retinotopic, shape: [4, 5], fields: [output], sites: {input: {}}}
links:
  ab:
    kind: one_to_one
    from: a
    to: b.input
