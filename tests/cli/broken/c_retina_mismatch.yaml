network: ../../../networks/horn_schunck.yaml
overrides:
  retina: [10, 10]
stimulus: {kind: sinusoid1}
input: {population: image, fields: [f0, f1]}
