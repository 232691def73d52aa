name: tiny
retina: [8, 8]
populatoins:
  image: {kind: retinotopic, fields: [f0, f1]}
