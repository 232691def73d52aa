"""What a unit function sees: its previous state, its sites, and where to write."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from netsim.builder.population import Population


class UnitContext:
    """The argument of every unit function.

    Attributes
    ----------
    prev : ndarray, read-only
        The population's state before this step, ``(n_fields, *shape)``.
    out : ndarray
        Where the next state goes; the unit function must write every field.
    params : Mapping
        The unit function's parameters from YAML, validated, defaults filled.
    cache : dict
        Kept across steps for derived quantities (never part of the state).
    rng : numpy.random.Generator
        The simulator's generator (seeded, checkpointed).
    step : int
        Number of steps completed before this one.
    """

    __slots__ = ("pop", "prev", "out", "params", "cache", "rng", "step", "_sites",
                 "_changed")

    def __init__(self, pop: Population, rng: np.random.Generator, step: int,
                 changed: set[str]) -> None:
        self.pop = pop
        self.prev = pop.state
        self.out = pop.next
        self.params: Mapping[str, Any] = pop.params
        self.cache = pop.cache
        self.rng = rng
        self.step = step
        self._sites: dict[str, np.ndarray] = {}
        self._changed = changed

    def index(self, field: str) -> int:
        """Row of ``field`` in ``prev`` and ``out``."""
        return self.pop.index[field]

    def site(self, name: str) -> np.ndarray:
        """Value of site ``name``: ``(n_fields_read, *shape)``, from the previous state
        (zeros when no link arrives there: e.g. a variant network that removed it)."""
        value = self._sites.get(name)
        if value is None:
            site = self.pop.sites[name]
            value = self._sites[name] = site.evaluate() if site.links else np.zeros(
                (site.n_fields or 1,) + self.pop.shape, self.pop.dtype)
        return value

    def site_changed(self, name: str) -> bool:
        """Whether any population feeding site ``name`` changed in the previous step."""
        return any(link.source.name in self._changed for link in self.pop.sites[name].links)

    def total_input(self) -> np.ndarray:
        """Sum over all sites of their first field read (0 when there are no sites)."""
        total = np.zeros(self.pop.shape, self.pop.dtype)
        for name in self.pop.sites:
            total += self.site(name)[0]
        return total

    def scratch(self, name: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
        """A buffer kept in the cache, allocated once (contents undefined)."""
        key = ("scratch", name)
        buf = self.cache.get(key)
        shape = self.pop.shape if shape is None else shape
        if buf is None or buf.shape != tuple(shape):
            buf = self.cache[key] = np.empty(shape, self.pop.dtype)
        return buf
