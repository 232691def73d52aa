name: tiny
retina: input
populations:
  image: {kind: retinotopic, fields: [output]}
  votes:
    kind: parameter
    axes: [{name: a, range: [0, 1], bins: 4}]
links:
  best:
    kind: readout
    from: votes
    values_from: image
