name: tiny
populations:
  depth:
    kind: value
    axis:
      name: z
      range: [0, .inf]
      bins: 12
