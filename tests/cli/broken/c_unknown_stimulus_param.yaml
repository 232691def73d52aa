network: ../../../networks/horn_schunck.yaml
stimulus:
  kind: sinusoid1
  shpae: [32, 32]
input: {population: image, fields: [f0, f1]}
