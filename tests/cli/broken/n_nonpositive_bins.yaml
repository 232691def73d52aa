name: tiny
populations:
  omega:
    kind: parameter
    axes:
      - {name: omega_y, range: [-1, 1], bins: 65}
      - {name: omega_z, range: [-1, 1], bins: 0}
