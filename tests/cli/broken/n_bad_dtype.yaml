name: tiny
dtype: float16
retina: [8, 8]
populations:
  a: {kind: retinotopic, fields: [output]}
