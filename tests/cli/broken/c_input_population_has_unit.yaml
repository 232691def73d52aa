network: ../../../networks/horn_schunck.yaml
stimulus: {kind: sinusoid1}
input:
  population: flow
