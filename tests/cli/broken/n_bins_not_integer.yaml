name: tiny
populations:
  depth:
    kind: value
    axis:
      name: z
      range: [0, 10]
      bins: 12.5
