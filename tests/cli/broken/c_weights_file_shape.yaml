network: n_weights_file_shape.yaml
