network: n_too_large.yaml
