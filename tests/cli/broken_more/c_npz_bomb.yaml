network: ../../../networks/horn_schunck.yaml
stimulus: {kind: npz, path: bomb.npz}
input: {population: image, fields: [f0, f1]}
run: {steps: 1, progress: false}
limits: {max_bytes: 5.0e7}
