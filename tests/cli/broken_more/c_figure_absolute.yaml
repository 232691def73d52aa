network: ../../../networks/horn_schunck.yaml
stimulus: {kind: sinusoid1, shape: [16, 16]}
input: {population: image, fields: [f0, f1]}
run: {steps: 1, progress: false}
figures:
  - {population: flow}
  - {population: flow, file: /tmp/netsim_escaped.png}
