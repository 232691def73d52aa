"""netsim: a Feldman-Ballard connectionist network simulator.

Declare populations and link families in YAML, step them with a synchronous engine, and
inspect every unit.  The three layers: :mod:`netsim.spec` (YAML to validated, immutable
specs), :mod:`netsim.builder` (specs to arrays) and :mod:`netsim.simulate` (stepping).

Examples
--------
Horn-Schunck on Sinusoid 1 (a small frame; the true u is 1.585, see the README on the
derivative stencils' bias):

>>> import netsim
>>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
>>> sim.step(10)
>>> round(float(sim["flow"].field("u")[10, 12]), 3)
1.734
>>> print(sim.inspect("flow", (10, 12)))  # fields, sites and the incoming links
flow[10, 12] after step 10
  fields: u=1.73375, v=1.25555
  ...
  incoming links (9):
    avg -> avg: from flow[9, 12] weight=0.166667 enabled=1 source=(1.74244, 1.24829)
    ...
"""

__version__ = "0.1.0"

from netsim.errors import NetsimError  # noqa: E402


def load(config, overrides=()):
    """Load a config and return a :class:`~netsim.simulate.Simulator` at step 0.

    See :func:`netsim.experiment.load`.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/hs_sinusoid1.yaml", ["stimulus.shape=[20, 24]"])
    >>> sim["flow"].shape, sim.n_steps, sim.stimulus.name
    ((20, 24), 0, 'sinusoid1')
    >>> sim.step(3)
    >>> sim.n_steps
    3
    """
    from netsim.experiment import load as _load

    return _load(config, overrides)


def __getattr__(name):
    # The registry's decorators are imported on first use, so that ``import netsim`` (the
    # first thing the ``netsim`` command does) is only the errors module, and the command's
    # early Ctrl-C handler (netsim.cli) is in place before anything heavy is imported.
    if name in ("link_kind", "unit_function"):
        from netsim import registry

        return getattr(registry, name)
    # netsim.sweep is a package that is also callable (netsim.sweep(path, ...) runs a
    # sweep file: netsim.sweep.runner.sweep); imported on first use.
    if name == "sweep":
        import importlib

        return importlib.import_module("netsim.sweep")
    raise AttributeError(f"module 'netsim' has no attribute {name!r}")


__all__ = ["NetsimError", "__version__", "link_kind", "load", "sweep", "unit_function"]
