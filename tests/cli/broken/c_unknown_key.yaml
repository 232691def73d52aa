network: ../../../networks/horn_schunck.yaml
stimuls: {kind: sinusoid1}
input: {population: image, fields: [f0, f1]}
