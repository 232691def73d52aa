"""Packages for setuptools (the metadata is in pyproject.toml).

The shipped networks and configs go into the wheel as ``netsim/networks`` and
``netsim/configs``, so that a config's ``network: ../networks/NAME.yaml`` still resolves and
``netsim figures`` / ``netsim run NAME`` work outside a checkout
(:func:`netsim.shipped.shipped_dir`).
"""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["netsim", "netsim.*"]), "netsim.networks",
              "netsim.configs"],
    package_dir={"netsim.networks": "networks", "netsim.configs": "configs"},
    # configs/sweeps/*.yaml: the shipped sweep files (netsim sweep NAME), whose `config:
    # ../NAME.yaml` resolves beside them in the wheel as in a checkout; kernels/costs.json:
    # the measured per-kernel costs behind netsim validate's time estimate.
    package_data={"netsim.networks": ["*.yaml"], "netsim.configs": ["*.yaml", "sweeps/*.yaml"],
                  "netsim.kernels": ["costs.json"]},
)
