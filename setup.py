"""Packages for setuptools (the metadata is in pyproject.toml).

The shipped networks and configs go into the wheel as ``netsim/networks`` and
``netsim/configs``, so that a config's ``network: ../networks/NAME.yaml`` still resolves and
``netsim figures`` / ``netsim run NAME`` work outside a checkout
(:func:`netsim.shipped.shipped_dir`).
"""

from setuptools import find_namespace_packages, setup

setup(
    # Namespace packages too: netsim/spec and netsim/build have no __init__.py.
    packages=[*find_namespace_packages(include=["netsim", "netsim.*"]), "netsim.networks",
              "netsim.configs"],
    package_dir={"netsim.networks": "networks", "netsim.configs": "configs"},
    package_data={"netsim.networks": ["*.yaml"], "netsim.configs": ["*.yaml"]},
)
