"""Looking inside a network from the command line: any step, any unit, in axis units.

``netsim inspect`` and ``netsim plot`` take a run folder or a config, and ``--step K``: a
config is stepped to K; a run folder is replayed from its own ``config.resolved.yaml`` to K
(the run is deterministic, seeds included, so the replay is the state the run had), or
restored from its checkpoint when K is the checkpoint's step.  Units are named by index,
``flow[50,50]``, or by parameter value, ``foe[foe_x=80.0, foe_y=55.0]`` (the nearest bin
centres).  ``netsim step --show`` prints the winners of the readouts of a shown population
in its axis units.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from netsim.errors import NetsimError, closest

_INDEX = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*\[\s*(-?\d+(?:\s*,\s*-?\d+)*)\s*,?\s*\]\s*$")
_VALUES = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*\[(.*)\]\s*$")
_PAIR = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*=\s*([-+0-9.eE]+)\s*$")


def open_target(target: str, step: int | None = None, overrides=()):
    """A simulator for a run folder (at its checkpoint, or replayed to ``step``) or for a
    config (at step 0, or stepped to ``step``).

    Examples
    --------
    >>> sim = open_target("configs/hs_sinusoid1.yaml", 3, ["stimulus.shape=[20, 24]"])
    >>> sim.n_steps
    3
    """
    from netsim import shipped
    from netsim.experiment import simulator_for
    from netsim.spec.config import load_config

    d = Path(target)
    if d.is_dir():
        cfg = d / "config.resolved.yaml"
        if not cfg.is_file() or not (d / "checkpoint.npz").is_file():
            raise NetsimError("not a run directory: expected config.resolved.yaml and "
                              "checkpoint.npz (written by netsim run)", file=target)
        exp = load_config(cfg, overrides)
        restored = simulator_for(exp)
        restored.restore(d / "checkpoint.npz")
        if step is None or step == restored.n_steps:
            return restored
        if step > restored.n_steps:
            raise NetsimError(f"the run reached step {restored.n_steps}; expected --step "
                              f"from 0 to {restored.n_steps}", key="--step", file=target)
        sim = simulator_for(exp)
        sim.step(step)  # replayed from the run's own resolved config: the same states
        return sim
    sim = simulator_for(load_config(shipped.resolve(target, ("configs",)), overrides))
    if step:
        sim.step(step)
    return sim


def parse_unit(text: str, sim) -> tuple[str, tuple[int, ...]]:
    """``(population, index)`` of ``POP[i,j]`` or ``POP[axis=value, ...]`` (the nearest
    bin centre on each named axis).

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/foe_plane.yaml", ["stimulus.size=64"])
    >>> parse_unit("flow[10, 20]", sim)
    ('flow', (10, 20))
    >>> pop, index = parse_unit("foe[foe_x=30.0, foe_y=20.0]", sim)
    >>> centres = sim.model.populations["foe"].axis_centres()
    >>> pop, [round(float(c[i]), 1) for c, i in zip(centres, index)]
    ('foe', [30.2, 19.8])
    """
    m = _INDEX.match(text)
    if m:
        return m.group(1), tuple(int(x) for x in m.group(2).split(",") if x.strip())
    m = _VALUES.match(text)
    if not m or "=" not in m.group(2):
        raise NetsimError(f"expected POP[i,j] or POP[axis=value, ...], found '{text}'",
                          key="--unit")
    name = m.group(1)
    sim[name]  # unknown names: the simulator's one-line error
    pop = sim.model.populations[name]
    axes = [a["name"] for a in pop.axes]
    if not axes:
        raise NetsimError(f"population '{name}' is {pop.kind}: name its units by index, "
                          f"e.g. {name}[0,0]", key="--unit")
    wanted: dict[str, float] = {}
    for part in m.group(2).split(","):
        if not part.strip():
            continue
        pm = _PAIR.match(part)
        if not pm:
            raise NetsimError(f"expected axis=value, found '{part.strip()}'", key="--unit")
        if pm.group(1) not in axes:
            raise NetsimError(f"population '{name}' has no axis '{pm.group(1)}'; expected "
                              f"{', '.join(axes)}" + closest(pm.group(1), axes), key="--unit")
        wanted[pm.group(1)] = float(pm.group(2))
    missing = [a for a in axes if a not in wanted]
    if missing:
        raise NetsimError(f"give a value for every axis of '{name}'; missing "
                          f"{', '.join(missing)}", key="--unit")
    index = []
    for a, centres in zip(pop.axes, pop.axis_centres()):
        v = wanted[a["name"]]
        lo, hi = a["range"]
        if not lo <= v <= hi:
            raise NetsimError(f"{a['name']}={v:g} is outside the axis range [{lo:g}, {hi:g}]",
                              key="--unit")
        index.append(int(np.argmin(np.abs(centres - v))))
    return name, tuple(index)


def winners(sim, population: str) -> list[str]:
    """Lines naming the winners of every readout of ``population`` in its axis units.

    Examples
    --------
    >>> import netsim
    >>> sim = netsim.load("configs/foe_points.yaml")
    >>> sim.step(5)
    >>> winners(sim, "foe_peaks")
    ['foe_coarse_star: foe_x=49.9826 px, foe_y=74.7104 px (confidence 0.00212)']
    """
    lines = []
    for name, ro in sim.model.readouts.items():
        if population not in (ro.source.name, ro.values_pop.name):
            continue
        r = ro.read()
        if not r.found:
            lines.append(f"{name}: no winner")
            continue
        units = [a.get("units", "") or "" for a in ro.base.source.axes]
        vals = ", ".join(f"{a}={v:.6g}{' ' + u if u else ''}"
                         for a, v, u in zip(r.axes, r.values[0], units))
        lines.append(f"{name}: {vals} (confidence {r.confidence[0]:.3g})")
    return lines
