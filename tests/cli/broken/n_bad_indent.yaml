name: tiny
retina: [8, 8]
populations:
  image:
    kind: retinotopic
   fields: [f0, f1]
