network: ../../../networks/horn_schunck.yaml
stimulus:
  kind: sinusoid1
  shape: [32, -4]
input: {population: image, fields: [f0, f1]}
