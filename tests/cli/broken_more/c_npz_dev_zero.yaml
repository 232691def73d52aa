network: ../../../networks/horn_schunck.yaml
stimulus: {kind: npz, path: /dev/zero}
input: {population: image, fields: [f0, f1]}
run: {steps: 1, progress: false}
