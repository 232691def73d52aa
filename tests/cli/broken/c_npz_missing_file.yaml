network: ../../../networks/horn_schunck.yaml
stimulus:
  kind: npz
  path: no_such_file.npz
input: {population: image, fields: [f0, f1]}
