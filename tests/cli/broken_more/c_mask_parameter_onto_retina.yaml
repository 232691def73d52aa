network: n_mask_parameter_onto_retina.yaml
stimulus: {kind: sinusoid1, shape: [16, 16]}
input: {population: image, fields: [f0, f1]}
run: {steps: 1, progress: false}
