name: tiny
populations:
  a:
    kind: value
    axis: {name: x, range: [0, 1], bins: 2}
  b:
    kind: value
    axis: {name: y, range: [0, 1], bins: 2}
    sites: {input: {}}
links:
  ab:
    kind: weights
    from: a
    to: b.input
    matrix: [[1, 0, 0], [0, 1, 0]]
