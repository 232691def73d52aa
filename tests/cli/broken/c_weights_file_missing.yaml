network: n_weights_file_missing.yaml
