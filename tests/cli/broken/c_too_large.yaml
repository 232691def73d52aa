# The network is inline (as in config.resolved.yaml); its state is over limits.max_bytes.
network:
  name: small
  retina: [100, 100]
  populations:
    image: {kind: retinotopic, fields: [f0, f1]}
    flow:
      kind: retinotopic
      fields: [u, v, w]
limits:
  max_bytes: 100000
