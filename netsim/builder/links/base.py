"""The link-family interface every kind implements."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from netsim.builder.population import Population
from netsim.spec.network import LinkSpec, NetworkSpec
from netsim.spec.schema import List, Scalar

FIELDS_PARAM = List(Scalar("str"), default=None, nullable=True, min_items=1,
                    doc="Source fields carried by the links; default: the source's output.")
WEIGHT_PARAM = Scalar("float", default=1.0, doc="Weight of every link of the family.")

IDENTITY = {"sum": 0.0, "mean": 0.0, "max": -np.inf, "min": np.inf, "product": 1.0}


@dataclass(frozen=True)
class IncomingLink:
    """One link arriving at a unit, as :meth:`netsim.Simulator.inspect` reports it."""

    family: str
    site: str
    source: str
    source_index: tuple[int, ...]
    weight: float
    enabled: bool
    source_output: tuple[float, ...]
    #: True when ``enabled`` is the bit of the source unit (constraint, one_to_one and
    #: weights families), False when it is the bit of this one link (stencil families).
    per_source: bool = False
    #: Names of the values in ``source_output`` (fields, or for a parameter source whose
    #: relation reads its position, the axis names then the weight field); empty: unnamed.
    source_labels: tuple[str, ...] = ()


class LinkFamily:
    """A family of links from ``source`` (fields ``fields``) to ``target.site``.

    Subclasses implement :meth:`evaluate` (reading only ``source.state``, the previous
    state) and :meth:`incoming`.  ``reads`` and ``writes`` declare what the family touches,
    as a Nengo operator does.

    ``enabled`` holds the family's enabled bits, which a ``mask`` sets.  By default there
    is one bit per *source unit* (``enabled.shape == source.shape``, ``per_source``): a
    disabled source sends nothing along any of its links (a constraint source casts no
    vote).  :class:`~netsim.builder.links.stencil.StencilLinks` overrides this with one
    bit per link.
    """

    #: Whether ``enabled`` has one bit per source unit (False: one per link).
    per_source = True

    def __init__(self, spec: LinkSpec, source: Population, target: Population) -> None:
        self.name = spec.name
        self.spec = spec
        self.source = source
        self.target = target
        self.site = spec.site
        names = spec.params.get("fields") or (source.output,)
        self.fields = tuple(names)
        self.field_index = [source.index[f] for f in self.fields]
        # A contiguous slice keeps the source rows a view (no copy per step).
        idx = self.field_index
        if idx == list(range(idx[0], idx[0] + len(idx))):
            self._rows = slice(idx[0], idx[0] + len(idx))
        else:
            self._rows = idx
        self.enabled = np.ones(source.shape, bool)
        self.masked = False  # True once a mask has cleared any bit

    @property
    def reads(self) -> tuple[str, ...]:
        return tuple(f"{self.source.name}.{f}" for f in self.fields)

    @property
    def writes(self) -> str:
        return f"{self.target.name}.{self.site}"

    @property
    def n_links(self) -> int:
        raise NotImplementedError

    def set_enabled(self, enabled: np.ndarray) -> bool:
        """Replace the enabled bits; return whether any changed.

        Examples
        --------
        >>> from netsim.builder.builder import build
        >>> from netsim.spec.network import network_from_data
        >>> axis = {"name": "a", "range": [0, 2], "bins": 3}
        >>> model = build(network_from_data({"name": "t", "populations": {
        ...     "x": {"kind": "value", "axis": axis, "fields": ["output"]},
        ...     "y": {"kind": "value", "axis": axis, "fields": ["output"],
        ...           "sites": {"input": {}}}},
        ...     "links": {"xy": {"kind": "one_to_one", "from": "x", "to": "y.input"}}}))
        >>> family = model.links["xy"]
        >>> family.set_enabled(np.array([True, False, True])), family.masked
        (True, True)
        >>> family.set_enabled(np.array([True, False, True]))  # no change
        False
        """
        enabled = np.asarray(enabled, bool).reshape(self.enabled.shape)
        if np.array_equal(enabled, self.enabled):
            return False
        self.enabled[...] = enabled
        self.masked = not bool(self.enabled.all())
        self._bits_changed()
        return True

    def _bits_changed(self) -> None:
        """Hook for families that cache something derived from ``enabled``."""

    def x(self) -> np.ndarray:
        """The source fields read, ``(n_fields, *source.shape)`` (a view when possible)."""
        return self.source.state[self._rows]

    def evaluate(self, function: str, normalise: bool):
        """Reduce this family's links at every target unit.

        ``function`` is the site function.  For ``mean`` with ``normalise=False`` return
        ``(numerator, denominator)`` so several families can share one site.
        """
        raise NotImplementedError

    def incoming(self, index: tuple[int, ...]) -> list[IncomingLink]:
        raise NotImplementedError

    @staticmethod
    def check_fields(spec: NetworkSpec, link: LinkSpec, error: Callable) -> None:
        src = spec.populations[link.source]
        for i, f in enumerate(link.params.get("fields") or ()):
            if f not in src.fields:
                from netsim.errors import closest

                raise error(("fields", i), f"population '{src.name}' has no field '{f}'; "
                            f"expected one of {', '.join(src.fields)}" + closest(f, src.fields))

    @staticmethod
    def check_readouts(spec: NetworkSpec, link: LinkSpec, error: Callable) -> list[str]:
        """The link's ``readouts`` (names of readout families), each checked to be one;
        returned as a list."""
        from netsim.errors import closest

        names = list(link.params.get("readouts") or ())
        for i, name in enumerate(names):
            if name not in spec.links:
                raise error(("readouts", i), f"no link family named '{name}'; expected a "
                            f"readout family" + closest(name, spec.links))
            if spec.links[name].kind != "readout":
                raise error(("readouts", i), f"link family '{name}' is a "
                            f"{spec.links[name].kind} family; expected a readout family")
        return names

    @staticmethod
    def same_shape(spec: NetworkSpec, link: LinkSpec, error: Callable) -> None:
        a, b = spec.populations[link.source], spec.populations[link.target]
        if a.kind == "retinotopic" and b.kind == "retinotopic" and (a.shape is None or
                                                                    b.shape is None):
            if a.shape == b.shape or spec.retina is None:
                return
        sa = spec.shape_of(a.name) if (a.kind != "retinotopic" or a.shape or spec.retina) \
            else None
        sb = spec.shape_of(b.name) if (b.kind != "retinotopic" or b.shape or spec.retina) \
            else None
        if sa is not None and sb is not None and sa != sb:
            raise error((), f"shape mismatch: '{a.name}' has shape {list(sa)} but "
                        f"'{b.name}' has shape {list(sb)}; {link.kind} links need equal shapes")
