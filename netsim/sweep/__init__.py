"""Parameter sweeps: one sweep file, many runs, on local cores or a Dask cluster.

- :mod:`netsim.sweep.spec`: the sweep file (its schema :data:`~netsim.sweep.spec.SWEEP`)
  and its expansion into points;
- :mod:`netsim.sweep.points`: point functions (what runs at a point) and the worker side;
- :mod:`netsim.sweep.runner`: serial, local process pool and Dask runners, restartable;
- :mod:`netsim.sweep.results`: results.csv, results.json, the plot and summary.md;
- :mod:`netsim.sweep.studies`: the point functions of the docs' studies.

``netsim sweep SWEEP.yaml`` (``docs/sweeps.md``) and :func:`sweep` run one.

Examples
--------
>>> from netsim.sweep import point_function, POINT_FUNCTIONS
>>> "run" in POINT_FUNCTIONS
True
"""

import sys
import types

from netsim.sweep.points import POINT_FUNCTIONS, point_function
from netsim.sweep.runner import run_sweep, sweep
from netsim.sweep.spec import expand, load_sweep

__all__ = ["POINT_FUNCTIONS", "expand", "load_sweep", "point_function", "run_sweep", "sweep"]


class _CallableModule(types.ModuleType):
    """The package is also the function: ``netsim.sweep(path, ...)`` is
    :func:`netsim.sweep.runner.sweep` (``import netsim.sweep`` would otherwise replace a
    function of that name in ``netsim``)."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
