network: ../../../networks/horn_schunck.yaml
stimulus: {kind: sinusoid1}
input: {population: image, fields: [f0, f1]}
overrides:
  populations.gradient.unit.variant: modifed
