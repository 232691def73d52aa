network: ../../../networks/horn_schunck.yaml
overrides:
  retina: [8, 8]
metrics:
  population: flow
