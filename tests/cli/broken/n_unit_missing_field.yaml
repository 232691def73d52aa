name: tiny
retina: [8, 8]
populations:
  flow:
    kind: retinotopic
    fields: [u, w]
    unit: {function: horn_schunck}
    sites: {avg: {function: mean}, grad: {function: sum}}
