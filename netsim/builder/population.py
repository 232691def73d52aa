"""Built populations: double-buffered state arrays and their sites."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from netsim.registry import UnitFunctionInfo


@dataclass
class Site:
    """A named input port: the links arriving there and how they are reduced.

    ``value`` is recomputed from the *previous* state each step the population runs.
    """

    name: str
    function: str
    links: list = field(default_factory=list)
    n_fields: int | None = None

    def evaluate(self) -> np.ndarray:
        """Reduce every incoming link family (see ``docs/architecture.md``, Sites)."""
        fn = self.function
        if len(self.links) == 1:
            return self.links[0].evaluate(fn, normalise=True)
        if fn == "mean":
            num = den = 0.0
            for link in self.links:
                n, d = link.evaluate("mean", normalise=False)
                num = num + n
                den = den + d
            den = np.asarray(den)
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.where(den > 0, num / np.where(den > 0, den, 1), 0.0)
        combine = {"sum": np.add, "max": np.maximum, "min": np.minimum,
                   "product": np.multiply}[fn]
        values = [link.evaluate(fn, normalise=True) for link in self.links]
        out = np.array(values[0], copy=True)
        for v in values[1:]:
            combine(out, v, out=out)
        return out


class Population:
    """An array of identical units: ``state[field_index, *unit_index]``.

    Two buffers are allocated once: ``state`` (what every link reads during a step) and
    ``next`` (what the unit function writes); they are swapped after every population
    has computed, which is the synchronous contract.
    """

    def __init__(self, name: str, kind: str, shape: tuple[int, ...], fields: tuple[str, ...],
                 output: str, dtype: np.dtype, unit: UnitFunctionInfo | None = None,
                 params: Mapping[str, Any] | None = None, axes: tuple = ()) -> None:
        self.name = name
        self.kind = kind
        self.shape = tuple(shape)
        self.fields = tuple(fields)
        self.index = {f: i for i, f in enumerate(fields)}
        self.output = output
        self.dtype = np.dtype(dtype)
        self.state = np.zeros((len(fields),) + self.shape, self.dtype)
        self.next = np.zeros_like(self.state)
        self.unit = unit
        self.params = dict(params or {})
        self.sites: dict[str, Site] = {}
        self.cache: dict[str, Any] = {}
        self.axes = tuple(axes)
        self.sources: set[str] = set()  # populations feeding any site
        self.kernels = "numpy"  # resolved by build(): how unit functions may compute

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def field(self, name: str) -> np.ndarray:
        """Read-only view of one field of the current state."""
        view = self.state[self.index[name]]
        view = view.view()
        view.flags.writeable = False
        return view

    def axis_centres(self) -> list[np.ndarray]:
        """Bin centres of each axis (parameter and value populations), read-only.

        Computed once per ``axes`` (a readout asks for them at every read: the rigid
        network's ten or so readouts, every step)."""
        held = self.__dict__.get("_centres")
        if held is None or held[0] is not self.axes:
            centres = [np.linspace(a["range"][0], a["range"][1], int(a["bins"]))
                       for a in self.axes]
            for c in centres:
                c.flags.writeable = False
            held = self._centres = (self.axes, centres)
        return list(held[1])

    def swap(self) -> None:
        self.state, self.next = self.next, self.state
