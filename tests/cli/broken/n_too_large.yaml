name: huge
populations:
  hough:
    kind: parameter
    axes:
      - {name: a, range: [0, 1], bins: 100000}
      - {name: b, range: [0, 1], bins: 100000}
      - {name: c, range: [0, 1], bins: 100000}
      - {name: d, range: [0, 1], bins: 100000}
