description: the network file is not there
network: ../../../networks/no_such_network.yaml
