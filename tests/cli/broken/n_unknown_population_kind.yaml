name: tiny
retina: [8, 8]
populations:
  image:
    kind: retinotopc
    fields: [f0, f1]
