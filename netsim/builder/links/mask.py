"""``mask``: a population's marks set the ``enabled`` bits of a stencil family.

This is recursive filtering (Section 4, Figure 5): once records are marked as belonging
to one rigid body, "if v(x) corresponding to the point x', y' satisfies (4.6) but that
defined by link k does not, then the link k is deleted".
"""

from __future__ import annotations

import numpy as np

from netsim.builder.links.stencil import StencilLinks
from netsim.registry import link_kind
from netsim.spec.schema import Scalar

RULES = ("same", "both", "target", "source")
PARAMS = {
    "field": Scalar("str", default=None, nullable=True,
                    doc="Field of the source read as the mark; default: its output."),
    "threshold": Scalar("float", default=0.5,
                        doc="A unit is marked when its field is >= threshold."),
    "rule": Scalar("str", default="same", choices=RULES,
                   doc="same: a link is enabled iff both ends are marked or both unmarked "
                       "(the paper's rule: cut links between a marked record and an unmarked "
                       "neighbour); both: iff both ends are marked; target / source: iff "
                       "that end is marked."),
}


@link_kind("mask", params=PARAMS, targets_link=True)
class MaskLinks:
    """Sets the enabled bits of the stencil family named by ``to`` from marks in ``from``.

    Applied at the end of each step from the *previous* state of ``from``, so the links
    evaluated in step t+1 see the marks of step t: masking is synchronous like the rest.

    Example (YAML)::

        cut: {kind: mask, from: rigid, field: member, to: avg, rule: same}
    """

    @staticmethod
    def check_spec(spec, link, error):
        from netsim.errors import closest

        target = spec.links[link.target]
        if target.kind != "stencil":
            raise error(("to",), f"link family '{link.target}' is a {target.kind} family; "
                        f"masks act on stencil families")
        src = spec.populations[link.source]
        f = link.params.get("field")
        if f is not None and f not in src.fields:
            raise error(("field",), f"population '{src.name}' has no field '{f}'; expected one"
                        f" of {', '.join(src.fields)}" + closest(f, src.fields))
        tgt_pop = spec.populations[target.target]
        known = all(q.kind != "retinotopic" or q.shape or spec.retina for q in (src, tgt_pop))
        if known and spec.shape_of(src.name) != spec.shape_of(tgt_pop.name):
            raise error((), f"shape mismatch: '{src.name}' has shape "
                        f"{list(spec.shape_of(src.name))} but the units of '{link.target}' "
                        f"have shape {list(spec.shape_of(tgt_pop.name))}")

    def __init__(self, spec, source, family: StencilLinks):
        self.name = spec.name
        self.spec = spec
        self.source = source
        self.family = family
        self.field = source.index[spec.params.get("field") or source.output]
        self.threshold = float(spec.params.get("threshold", 0.5))
        self.rule = spec.params.get("rule", "same")

    @property
    def reads(self):
        return (f"{self.source.name}.{self.source.fields[self.field]}",)

    @property
    def writes(self):
        return f"{self.family.name}.enabled"

    @property
    def n_links(self) -> int:
        return self.family.n_links

    def compute(self) -> np.ndarray:
        """New enabled bits from the current (previous-step) marks."""
        fam = self.family
        marked = self.source.state[self.field] >= self.threshold
        padded = np.zeros(tuple(n + 2 * p for n, p in zip(marked.shape, fam.pad)), bool)
        padded[tuple(slice(p, p + n) for n, p in zip(marked.shape, fam.pad))] = marked
        out = np.empty_like(fam.enabled)
        for k, src in enumerate(fam._src):
            m_src = padded[src]
            if self.rule == "same":
                out[k] = marked == m_src
            elif self.rule == "both":
                out[k] = marked & m_src
            elif self.rule == "target":
                out[k] = marked
            else:
                out[k] = m_src
        return out

    def apply(self) -> bool:
        return self.family.set_enabled(self.compute())
