"""Estimated time per step and memory of a built network, from measured per-kernel costs.

``costs.json`` beside this module is a small calibration table written by
``python bench/scaling.py --calibrate`` on the machine named inside it: nanoseconds per
pixel of one Horn-Schunck relaxation (float32, the fused kernel under numba, the two
numpy stages otherwise), nanoseconds per vote of a constraint link (the line transform),
and the copy bandwidth.  :func:`estimate` combines them with a model's sizes:

* every ``horn_schunck`` population: pixels x ns per pixel (x 2 in float64, which streams
  twice the bytes);
* every constraint family: the votes it stands for (``n_links``) x ns per vote;
* every other population with a unit function: its state read and written once at the
  copy bandwidth;

so the estimate is for a step in which every population runs (the most a step costs;
the engine skips populations whose inputs did not change).  Memory is what the model
holds: every array of its populations and link families, counted once.  ``netsim
validate`` prints both, so a user knows before running whether a size fits.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

COSTS = Path(__file__).with_name("costs.json")


@lru_cache(maxsize=1)
def load_costs() -> dict[str, Any]:
    """The shipped calibration table (``costs.json``).

    Examples
    --------
    >>> costs = load_costs()
    >>> sorted(costs["constraint_ns_per_vote"])[-1]
    'numpy'
    >>> costs["made_by"]
    'python bench/scaling.py --calibrate'
    """
    return json.loads(COSTS.read_text(encoding="utf-8"))


def _arrays(obj, seen: set[int], depth: int = 0) -> int:
    """Bytes of the numpy arrays reachable from ``obj`` (attributes, dict values and
    sequence items, two levels down), each buffer counted once."""
    if isinstance(obj, np.ndarray):
        base = obj
        while isinstance(base.base, np.ndarray):
            base = base.base
        if id(base) in seen:
            return 0
        seen.add(id(base))
        return int(base.nbytes)
    if depth > 2:
        return 0
    if isinstance(obj, dict):
        items = obj.values()
    elif isinstance(obj, (list, tuple)):
        items = obj
    elif hasattr(obj, "__dict__") and not isinstance(obj, type):
        items = vars(obj).values()
    else:
        return 0
    return sum(_arrays(v, seen, depth + 1) for v in items)


def model_bytes(model) -> int:
    """Bytes of every array held by the model's populations and link families.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> m = build(network_from_data({"name": "m", "populations": {"a": {
    ...     "kind": "value", "axis": {"name": "b", "range": [0, 9], "bins": 10}}}}))
    >>> model_bytes(m) == m.state_bytes == 2 * 2 * 10 * 8  # two fields, two buffers
    True
    """
    seen: set[int] = set()
    total = 0
    for pop in model.populations.values():
        total += _arrays(pop.state, seen) + _arrays(pop.next, seen) + _arrays(pop.cache, seen)
    for link in model.links.values():
        total += _arrays(link, seen)
    return total


def estimate(model, costs: dict[str, Any] | None = None) -> dict[str, Any]:
    """Estimated seconds for one step in which every population runs, by part, and the
    model's bytes.

    Examples
    --------
    The Horn-Schunck network at 256 x 256: the relaxation dominates.

    >>> from netsim.builder.builder import build
    >>> from netsim.spec.config import load_network
    >>> m = build(load_network("networks/horn_schunck.yaml"), retina=(256, 256))
    >>> e = estimate(m)
    >>> e["parts"]["horn_schunck"] > e["parts"]["other"], e["kernels"] in ("numba", "numpy")
    (True, True)
    >>> e["bytes"] >= m.state_bytes
    True
    """
    costs = load_costs() if costs is None else costs
    kernels = next((p.kernels for p in model.populations.values()), "numpy")
    hs_ns = costs["horn_schunck_ns_per_pixel_float32"]
    vote_ns = costs["constraint_ns_per_vote"]
    hs = hs_ns.get(kernels) or hs_ns["numpy"]
    vote = vote_ns.get(kernels) or vote_ns["numpy"]
    gbs = float(costs["copy_bandwidth_GBps"])
    parts = {"horn_schunck": 0.0, "constraint": 0.0, "other": 0.0}
    for pop in model.populations.values():
        if pop.unit is None:
            continue
        if pop.unit.name == "horn_schunck":
            parts["horn_schunck"] += pop.size * hs * 1e-9 * (pop.dtype.itemsize / 4)
        else:
            parts["other"] += 2 * pop.state.nbytes / (gbs * 1e9)
    for link in model.links.values():
        if type(link).__name__ == "ConstraintLinks":
            parts["constraint"] += link.n_links * vote * 1e-9
    return {"seconds": sum(parts.values()), "parts": parts, "kernels": kernels,
            "bytes": model_bytes(model), "machine": costs.get("machine", {}).get("cpu", "?")}


def describe(model) -> str:
    """One line for ``netsim validate``: the estimate and where its costs come from.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.config import load_network
    >>> m = build(load_network("networks/horn_schunck.yaml"), retina=(64, 64))
    >>> describe(m).startswith("estimated ")
    True
    """
    e = estimate(model)
    shown = ", ".join(f"{k} {_seconds(v)}" for k, v in e["parts"].items() if v)
    return (f"estimated {_seconds(e['seconds'])} per step with every population running "
            f"({shown or 'nothing to run'}; kernels {e['kernels']}), {e['bytes'] / 2**20:,.1f} "
            f"MiB of arrays; costs measured on {e['machine']} (netsim/kernels/costs.json)")


def _seconds(s: float) -> str:
    if s >= 1.0:
        return f"{s:.2f} s"
    if s >= 1e-3:
        return f"{1e3 * s:.2f} ms"
    return f"{1e6 * s:.0f} us"
