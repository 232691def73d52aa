"""``one_to_one``: unit i of the source to unit i of the target (same shape)."""

from __future__ import annotations

import numpy as np

from netsim.builder.links.base import FIELDS_PARAM, WEIGHT_PARAM, IncomingLink, LinkFamily
from netsim.registry import link_kind


@link_kind("one_to_one", params={"fields": FIELDS_PARAM, "weight": WEIGHT_PARAM})
class OneToOneLinks(LinkFamily):
    """One link from each source unit to the unit at the same index of the target.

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
        # The previous state is not written during a step, so a view is safe: no copy.
        value = x if self.weight == 1.0 else self.weight * x
        if function == "mean":
            if normalise:
                return x
            return value, self.weight
        return value

    def incoming(self, index):
        x = self.source.state[(self._rows,) + tuple(index)]
        return [IncomingLink(self.name, self.site, self.source.name, tuple(index),
                             self.weight, True, tuple(np.atleast_1d(x).tolist()))]
