network: 42
