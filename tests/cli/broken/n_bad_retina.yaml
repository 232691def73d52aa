name: tiny
retina: [8, -8]
populations:
  a: {kind: retinotopic, fields: [output]}
