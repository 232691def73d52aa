name: tiny
retina: [8, 8]
populations:
  image: {kind: retinotopic, fields: [f0, f1]}
  pool: {kind: retinotopic, fields: [output], sites: {input: {}}}
links:
  feed:
    kind: one_to_one
    from: image
    to: pool.inptu
