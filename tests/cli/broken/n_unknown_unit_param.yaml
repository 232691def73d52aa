name: tiny
retina: [8, 8]
populations:
  flow:
    kind: retinotopic
    fields: [u, v]
    unit:
      function: horn_schunck
      lamda: 1.0
    sites: {avg: {function: mean}, grad: {function: sum}}
