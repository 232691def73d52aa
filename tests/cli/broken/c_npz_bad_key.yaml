network: ../../../networks/horn_schunck.yaml
stimulus:
  kind: npz
  path: bad_key.npz
input: {population: image, fields: [f0, f1]}
