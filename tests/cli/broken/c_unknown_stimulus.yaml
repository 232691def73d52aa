network: ../../../networks/horn_schunck.yaml
stimulus:
  kind: sinusiod1
input: {population: image, fields: [f0, f1]}
