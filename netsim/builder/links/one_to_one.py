"""``one_to_one``: unit i of the source to unit i of the target (same shape)."""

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
    link there).

    Example (YAML)::

        grad_in: {kind: one_to_one, from: gradient, fields: [fx, fy, ft], to: flow.grad}
    """

    @staticmethod
    def check_spec(spec, link, error):
        LinkFamily.check_fields(spec, link, error)
        LinkFamily.same_shape(spec, link, error)

    def __init__(self, spec, source, target):
        super().__init__(spec, source, target)
        self.weight = float(spec.params.get("weight", 1.0))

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
        on = self.enabled
        if function in ("sum", "mean"):
            value = np.where(on, self.weight * x, 0.0).astype(x.dtype)
            if function == "sum":
                return value
            if normalise:  # the mean of one link, or of none (0, as a mean site's rule)
                return np.where(on, x, 0.0).astype(x.dtype)
            return value, (self.weight * on).astype(x.dtype)
        return np.where(on, self.weight * x, IDENTITY[function]).astype(x.dtype)

    def incoming(self, index):
        x = self.source.state[(self._rows,) + tuple(index)]
        return [IncomingLink(self.name, self.site, self.source.name, tuple(index),
                             self.weight, bool(self.enabled[tuple(index)]),
                             tuple(np.atleast_1d(x).tolist()), per_source=True)]
