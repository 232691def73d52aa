name: tiny
retina: [8, 8]
populations:
  image:
    kind: retinotopic
    feilds: [f0, f1]
