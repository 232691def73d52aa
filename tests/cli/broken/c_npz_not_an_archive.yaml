network: ../../../networks/horn_schunck.yaml
stimulus:
  kind: npz
  path: not_an_archive.npz
input: {population: image, fields: [f0, f1]}
