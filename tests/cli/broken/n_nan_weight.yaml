name: tiny
retina: [8, 8]
populations:
  a: {kind: retinotopic, fields: [output]}
  b: {kind: retinotopic, fields: [output], sites: {input: {}}}
links:
  ab:
    kind: one_to_one
    from: a
    to: b.input
    weight: .nan
