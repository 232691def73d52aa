name: tiny
populations:
  depth:
    kind: value
    axis:
      name: z
      range: [10, 0]
      bins: 12
