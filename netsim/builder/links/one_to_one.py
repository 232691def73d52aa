"""``one_to_one``: unit i of the source to unit i of the target (same shape, or the same
number of units when one side is a one-axis value population: unit i in C order)."""

from __future__ import annotations

import numpy as np

from netsim.builder.links.base import (
    FIELDS_PARAM,
    IDENTITY,
    WEIGHT_PARAM,
    IncomingLink,
    LinkFamily,
)
from netsim.registry import link_kind


@link_kind("one_to_one", params={"fields": FIELDS_PARAM, "weight": WEIGHT_PARAM})
class OneToOneLinks(LinkFamily):
    """One link from each source unit to the unit at the same index of the target.

    A ``mask`` sets one enabled bit per source unit: a disabled unit sends nothing (its
    target sees the site function's identity: 0 for ``sum``, and a ``mean`` counts no
    link there).  A value population (one bin per record) and a population of another
    shape with as many units are linked in C order, as a mask's marks are
    (:func:`netsim.builder.links.mask.marks_fit`): bin i of ``members`` to pixel
    ``divmod(i, W)`` (``networks/combined.yaml``).

    Example (YAML)::

        grad_in: {kind: one_to_one, from: gradient, fields: [fx, fy, ft], to: flow.grad}
    """

    @staticmethod
    def check_spec(spec, link, error):
        LinkFamily.check_fields(spec, link, error)
        a, b = spec.populations[link.source], spec.populations[link.target]
        if "value" in (a.kind, b.kind) and a.kind != b.kind:
            return  # equal numbers of units, checked when built (retina: input)
        LinkFamily.same_shape(spec, link, error)

    def __init__(self, spec, source, target):
        super().__init__(spec, source, target)
        self.weight = float(spec.params.get("weight", 1.0))
        self._reshape = None
        if source.shape != target.shape:
            from netsim.errors import NetsimError

            if "value" not in (source.kind, target.kind) or source.size != target.size:
                raise NetsimError(f"shape mismatch: '{source.name}' has shape "
                                  f"{list(source.shape)} but '{target.name}' has shape "
                                  f"{list(target.shape)}; one_to_one links need equal shapes "
                                  f"(or as many units, one side a value population)",
                                  key=f"links.{spec.name}")
            self._reshape = (len(self.fields),) + tuple(target.shape)

    def x(self):
        x = self.source.state[self._rows]
        return x if self._reshape is None else x.reshape(self._reshape)

    @property
    def n_links(self) -> int:
        return self.target.size

    def evaluate(self, function, normalise):
        x = self.x()
        if self.masked:
            return self._masked(x, function, normalise)
        # The previous state is not written during a step, so a view is safe: no copy.
        value = x if self.weight == 1.0 else self.weight * x
        if function == "mean":
            if normalise:
                return x
            return value, self.weight
        return value

    def _masked(self, x, function, normalise):
        on = self.enabled if self._reshape is None else \
            self.enabled.reshape(self._reshape[1:])
        if function in ("sum", "mean"):
            value = np.where(on, self.weight * x, 0.0).astype(x.dtype)
            if function == "sum":
                return value
            if normalise:  # the mean of one link, or of none (0, as a mean site's rule)
                return np.where(on, x, 0.0).astype(x.dtype)
            return value, (self.weight * on).astype(x.dtype)
        return np.where(on, self.weight * x, IDENTITY[function]).astype(x.dtype)

    def incoming(self, index):
        index = tuple(int(i) for i in index)
        if self._reshape is not None:  # the source unit of the same C-order position
            flat = np.ravel_multi_index(index, self.target.shape)
            index = tuple(int(i) for i in np.unravel_index(flat, self.source.shape))
        x = self.source.state[(self._rows,) + index]
        return [IncomingLink(self.name, self.site, self.source.name, index,
                             self.weight, bool(self.enabled[index]),
                             tuple(np.atleast_1d(x).tolist()), per_source=True)]
