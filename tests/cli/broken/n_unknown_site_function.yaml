name: tiny
retina: [8, 8]
populations:
  pool:
    kind: retinotopic
    sites:
      input: {function: maen}
