"""``mask``: a population's marks set the ``enabled`` bits of another link family.

Two kinds of bit (``docs/architecture.md``, "Masks"):

* a ``stencil`` family has one bit per *link* (unit and offset).  This is recursive
  filtering (Section 4, Figure 5): once records are marked as belonging to one rigid body,
  "if v(x) corresponding to the point x', y' satisfies (4.6) but that defined by link k
  does not, then the link k is deleted" (``rule: same``).
* ``constraint``, ``one_to_one`` and ``weights`` families have one bit per *source unit*:
  a disabled source casts no vote (constraint) and sends nothing (one_to_one, weights).
  This is how records are masked out of the votes (backward masking, Section 6) or weak
  flow vectors silenced (``rule: source``, ``invert``).

The marks are ``state[field] >= threshold`` of the mask's ``from`` population, which may be
any population of the right shape: a retinotopic map, a winner-take-all population (its
surviving units are the winners), or a value population that a constraint family fills
from readouts' winning values (e.g. the records consistent with a found motion).
"""

from __future__ import annotations

import numpy as np

from netsim.errors import NetsimError
from netsim.registry import link_kind
from netsim.spec.schema import Scalar

RULES = ("same", "both", "target", "source", "equal")
PER_SOURCE_KINDS = ("constraint", "one_to_one", "weights", "rigid_estimate")
PARAMS = {
    "field": Scalar("str", default=None, nullable=True,
                    doc="Field of the source read as the mark; default: its output."),
    "threshold": Scalar("float", default=0.5,
                        doc="A unit is marked when its field is >= threshold."),
    "rule": Scalar("str", default=None, nullable=True, choices=RULES,
                   doc="Which marks enable a bit.  Stencil families (a bit per link): same "
                       "(default): a link is enabled iff both ends are marked or both "
                       "unmarked (the paper's rule: cut links between a marked record and an "
                       "unmarked neighbour); both: iff both ends are marked; target / "
                       "source: iff that end is marked; equal: iff the field's values at "
                       "the two ends are equal (no threshold: labels, e.g. which of several "
                       "bodies claimed a record, so links between two bodies are cut too).  "
                       "Constraint, one_to_one and weights families (a bit per source unit): "
                       "source (default and only rule): a source is enabled iff it is "
                       "marked."),
    "invert": Scalar("bool", default=False,
                     doc="Negate the bits the rule gives: with rule source, marked sources "
                         "are the ones disabled (masked out of the votes)."),
}


def _known(spec, pop) -> bool:
    return pop.kind != "retinotopic" or bool(pop.shape) or spec.retina is not None


def _one_axis_value(pop) -> bool:
    return pop.kind == "value"


def marks_fit(mask_pop, mask_shape, unit_pop, unit_shape, family: str) -> str | None:
    """Why a mask from ``mask_pop`` cannot mark the units of ``unit_pop`` whose bits family
    ``family`` holds (None: it can).

    Equal shapes fit; so do equal numbers of units when one side is a (one-axis) value
    population, unit i of it marking unit i of the other in C order (one bin per record).
    A shape that is not known yet (``retina: input``) fits a retinotopic population or a
    value population; it is checked again when the network is built.

    Examples
    --------
    >>> from types import SimpleNamespace as P
    >>> ret, par = P(name="flow", kind="retinotopic"), P(name="peaks", kind="parameter")
    >>> val = P(name="members", kind="value")
    >>> marks_fit(ret, (4, 5), ret, (4, 5), "votes") is None
    True
    >>> marks_fit(val, (20,), ret, (4, 5), "votes") is None  # one bin per unit, C order
    True
    >>> marks_fit(par, (3, 3), ret, (4, 5), "avg")
    "'peaks' has shape [3, 3] but the units of 'avg' have shape [4, 5]"
    >>> marks_fit(par, (3, 3), ret, None, "avg")  # a parameter space never marks pixels
    "'peaks' is a parameter population but the units of 'avg' are retinotopic"
    """
    if mask_shape is None or unit_shape is None:
        if mask_pop.kind == unit_pop.kind or "value" in (mask_pop.kind, unit_pop.kind):
            return None
        return (f"'{mask_pop.name}' is a {mask_pop.kind} population but the units of "
                f"'{family}' are {unit_pop.kind}")
    if tuple(mask_shape) == tuple(unit_shape):
        return None
    if (_one_axis_value(mask_pop) or _one_axis_value(unit_pop)) and \
            int(np.prod(mask_shape)) == int(np.prod(unit_shape)):
        return None
    return (f"'{mask_pop.name}' has shape {list(mask_shape)} but the units of '{family}' have "
            f"shape {list(unit_shape)}")


@link_kind("mask", params=PARAMS, targets_link=True)
class MaskLinks:
    """Sets the enabled bits of the link family named by ``to`` from marks in ``from``.

    Applied at the end of each step from the *previous* state of ``from``, so the links
    evaluated in step t+1 see the marks of step t: masking is synchronous like the rest.
    For a stencil family the marks are compared at both ends of each link (``rule``); for
    a constraint, one_to_one or weights family each mark enables or disables one source
    unit of the family (``from`` has the shape of the family's source).

    Example (YAML)::

        cut: {kind: mask, from: rigid, field: member, to: avg, rule: same}
        quiet: {kind: mask, from: speed, to: line_votes, threshold: 0.5}   # rule: source
    """

    @staticmethod
    def check_spec(spec, link, error):
        from netsim.errors import closest

        target = spec.links[link.target]
        kind = target.kind
        if kind != "stencil" and kind not in PER_SOURCE_KINDS:
            raise error(("to",), f"link family '{link.target}' is a {kind} family; masks "
                        f"act on stencil, constraint, one_to_one and weights families")
        src = spec.populations[link.source]
        f = link.params.get("field")
        if f is not None and f not in src.fields:
            raise error(("field",), f"population '{src.name}' has no field '{f}'; expected one"
                        f" of {', '.join(src.fields)}" + closest(f, src.fields))
        rule = link.params.get("rule")
        if kind == "stencil":
            units = spec.populations[target.target]
        else:
            if rule not in (None, "source"):
                raise error(("rule",), f"rule '{rule}' compares the two ends of a link, but "
                            f"'{link.target}' is a {kind} family with one bit per source "
                            f"unit; use rule: source (invert: true to disable marked units)")
            units = spec.populations[target.source]
        why = marks_fit(src, spec.shape_of(src.name) if _known(spec, src) else None,
                        units, spec.shape_of(units.name) if _known(spec, units) else None,
                        link.target)
        if why:
            raise error((), "shape mismatch: " + why)

    def __init__(self, spec, source, family):
        self.name = spec.name
        self.spec = spec
        self.source = source
        self.family = family
        self.field = source.index[spec.params.get("field") or source.output]
        self.threshold = float(spec.params.get("threshold", 0.5))
        self.per_source = bool(getattr(family, "per_source", False))
        self.rule = spec.params.get("rule") or ("source" if self.per_source else "same")
        self.invert = bool(spec.params.get("invert", False))
        units = family.source if self.per_source else family.target
        why = marks_fit(source, source.shape, units, units.shape, family.name)
        if why:
            raise NetsimError("shape mismatch: " + why, key=f"links.{spec.name}")

    @property
    def reads(self):
        return (f"{self.source.name}.{self.source.fields[self.field]}",)

    @property
    def writes(self):
        return f"{self.family.name}.enabled"

    @property
    def n_links(self) -> int:
        return self.family.n_links

    def marks(self) -> np.ndarray:
        """The marked units from the current (previous-step) state, shaped as the units
        whose bits they set (the family's source, or a stencil's target)."""
        marked = self.source.state[self.field] >= self.threshold
        units = self.family.source if self.per_source else self.family.target
        return marked.reshape(units.shape)

    def compute(self) -> np.ndarray:
        """New enabled bits from the current (previous-step) marks."""
        marked = self.marks()
        if self.per_source:
            return marked ^ self.invert
        fam = self.family
        if self.rule == "equal":  # labels: compare the values themselves
            marked = self.source.state[self.field].reshape(fam.target.shape)
        padded = np.zeros(tuple(n + 2 * p for n, p in zip(marked.shape, fam.pad)),
                          marked.dtype)
        padded[tuple(slice(p, p + n) for n, p in zip(marked.shape, fam.pad))] = marked
        out = np.empty_like(fam.enabled)
        for k, src in enumerate(fam._src):
            m_src = padded[src]
            if self.rule in ("same", "equal"):
                out[k] = marked == m_src
            elif self.rule == "both":
                out[k] = marked & m_src
            elif self.rule == "target":
                out[k] = marked
            else:
                out[k] = m_src
        return out ^ self.invert if self.invert else out

    def apply(self) -> bool:
        """Set the family's bits from the marks; with several masks onto one family
        (``family.masks``, set by the builder) a bit is enabled only where every one of
        them enables it (AND), whichever mask's source changed."""
        bits = self.compute()
        for other in getattr(self.family, "masks", ()):
            if other is not self:
                bits = bits & other.compute()
        return self.family.set_enabled(bits)
