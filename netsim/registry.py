"""Registries: unit functions, link kinds, site functions (relations: netsim.relations).

A registry maps the name written in YAML to the Python object that implements it and to
the schema of its parameters, so the spec layer can validate a user-registered unit
function exactly like a built-in one.

Examples
--------
Register a unit function that doubles the sum of its sites and name it in YAML as
``unit: {function: _example_doubler, gain: 2.0}``:

>>> import numpy as np
>>> from netsim.registry import unit_function
>>> from netsim.spec.schema import Scalar
>>> @unit_function("_example_doubler", fields=("output",),
...                params={"gain": Scalar("float", default=2.0)})
... def doubler(ctx):
...     '''Output = gain * (sum of all sites).'''
...     ctx.out[ctx.index("output")] = ctx.params["gain"] * ctx.total_input()
>>> "_example_doubler" in UNIT_FUNCTIONS
True
>>> del UNIT_FUNCTIONS["_example_doubler"]  # (a real module keeps it registered)
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from netsim.spec.schema import Node


@dataclass(frozen=True)
class UnitFunctionInfo:
    """What the builder and validator know of a unit function.

    ``fields``: fields the population must have; ``sites``: sites it must have;
    ``stateless``: skippable while every population feeding its sites is quiescent (did
    not run in the previous step); ``pure``: its next state is a function of its site
    values and parameters alone, so evaluating it again on bit-identical site values gives
    bit-identical state (a bool, or a function of the validated parameters: the
    ``accumulator`` is pure in ``mode: replace`` only; a function of two arguments gets
    the population's site names too: ``winner_take_all`` is pure with an ``input`` site,
    not while it competes on its own output); the engine then skips the
    evaluation, not the step, while its inputs keep their values; ``params``: schema of its
    parameters; ``site_fields``: for sites that must receive a fixed list of fields, their
    names in order (the builder checks the links into the site carry that many);
    ``held``: optional ``held(params, step) -> bool``, true at the steps at which the unit
    holds its state (its next state is its state, bit for bit, whatever its sites: a
    clocked unit between its phases): the engine then skips the evaluation and the swap,
    not the step (the population still counts as run, as a skipped pure one does).
    """

    name: str
    fn: Callable
    fields: tuple[str, ...] = ()
    sites: tuple[str, ...] = ()
    params: Mapping[str, Node] = field(default_factory=dict)
    stateless: bool = False
    doc: str = ""
    site_fields: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    pure: bool | Callable[..., bool] = False
    held: Callable[[Mapping[str, Any], int], bool] | None = None

    def is_pure(self, params: Mapping[str, Any], sites: Sequence[str] = ()) -> bool:
        """Whether a population with these parameters and sites is pure (see the class
        docstring).

        Examples
        --------
        >>> import netsim  # registers the built-in unit functions
        >>> info = UNIT_FUNCTIONS["accumulator"]
        >>> info.is_pure({"mode": "replace"}), info.is_pure({"mode": "integrate"})
        (True, False)
        >>> wta = UNIT_FUNCTIONS["winner_take_all"]
        >>> wta.is_pure({"radius": 1}, ["input"]), wta.is_pure({"radius": 1}, [])
        (True, False)
        """
        if not callable(self.pure):
            return bool(self.pure)
        try:
            takes_sites = len(inspect.signature(self.pure).parameters) >= 2
        except (TypeError, ValueError):
            takes_sites = False
        return bool(self.pure(params, tuple(sites)) if takes_sites else self.pure(params))


@dataclass(frozen=True)
class LinkKindInfo:
    """A link family kind: its builder class and the schema of its YAML keys."""

    name: str
    cls: type
    params: Mapping[str, Node] = field(default_factory=dict)
    targets_link: bool = False  # True for `mask`: `to` names a link family, not a site
    doc: str = ""
    no_target: bool = False  # True for `readout`: no `to`; consumers name the family


UNIT_FUNCTIONS: dict[str, UnitFunctionInfo] = {}
LINK_KINDS: dict[str, LinkKindInfo] = {}
SITE_FUNCTIONS = ("sum", "mean", "max", "min", "product")


def _doc(obj: Any) -> str:
    return inspect.cleandoc(obj.__doc__ or "")


def unit_function(
    name: str,
    *,
    fields: tuple[str, ...] = (),
    sites: tuple[str, ...] = (),
    params: Mapping[str, Node] | None = None,
    stateless: bool = False,
    site_fields: Mapping[str, Sequence[str]] | None = None,
    pure: bool | Callable[..., bool] = False,
    held: Callable[[Mapping[str, Any], int], bool] | None = None,
) -> Callable:
    """Decorator: register ``fn(ctx)`` as unit function ``name``.

    ``fn`` receives a :class:`netsim.builder.context.UnitContext` and must write every field
    of ``ctx.out`` (the next state) from ``ctx.prev`` and ``ctx.site(name)``; it must not
    write anything else.  ``stateless`` and ``pure`` say when the engine may skip it
    (:class:`UnitFunctionInfo`); declare ``pure`` only if equal site values always give
    equal bits (no ``ctx.rng``, ``ctx.step`` or dependence on ``ctx.prev``), and ``held``
    only for steps at which ``fn`` writes ``ctx.out[...] = ctx.prev`` and nothing else.

    Examples
    --------
    A unit function doubling its ``input`` site, run in a two-population network:

    >>> from netsim.builder.builder import build
    >>> from netsim.registry import UNIT_FUNCTIONS, unit_function
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> @unit_function("_example_double", fields=("output",), sites=("input",), stateless=True)
    ... def double(ctx):
    ...     '''Output = 2 * input.'''
    ...     ctx.out[ctx.index("output")] = 2.0 * ctx.site("input")[0]
    >>> spec = network_from_data({"name": "ex", "retina": [1, 3], "populations": {
    ...     "a": {"kind": "retinotopic", "fields": ["output"]},
    ...     "b": {"kind": "retinotopic", "fields": ["output"],
    ...           "unit": {"function": "_example_double"},
    ...           "sites": {"input": {"function": "sum"}}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "a", "to": "b.input"}}})
    >>> model = build(spec)
    >>> model.populations["a"].state[0] = [1.0, 2.0, 3.0]
    >>> sim = Simulator(model)
    >>> sim.step(1)
    >>> sim["b"].output.tolist()
    [[2.0, 4.0, 6.0]]
    >>> del UNIT_FUNCTIONS["_example_double"]
    """

    def deco(fn: Callable) -> Callable:
        UNIT_FUNCTIONS[name] = UnitFunctionInfo(
            name, fn, tuple(fields), tuple(sites), dict(params or {}), stateless, _doc(fn),
            {k: tuple(v) for k, v in (site_fields or {}).items()}, pure, held,
        )
        return fn

    return deco


def link_kind(name: str, *, params: Mapping[str, Node] | None = None,
              targets_link: bool = False, no_target: bool = False) -> Callable:
    """Class decorator: register a link family kind (see ``docs/architecture.md``).

    ``no_target``: the family has no ``to`` (a ``readout``: later families name it).

    Examples
    --------
    >>> from netsim.builder.links.one_to_one import OneToOneLinks
    >>> from netsim.registry import LINK_KINDS, link_kind, link_kind_names
    >>> @link_kind("_example_copy", params=LINK_KINDS["one_to_one"].params)
    ... class CopyLinks(OneToOneLinks):
    ...     '''Unit i of the source to unit i of the target.'''
    >>> info = LINK_KINDS["_example_copy"]
    >>> info.cls is CopyLinks, info.doc, info.targets_link, info.no_target
    (True, 'Unit i of the source to unit i of the target.', False, False)
    >>> "_example_copy" in link_kind_names()
    True
    >>> del LINK_KINDS["_example_copy"]
    """

    def deco(cls: type) -> type:
        LINK_KINDS[name] = LinkKindInfo(name, cls, dict(params or {}), targets_link, _doc(cls),
                                        no_target)
        return cls

    return deco


def unit_function_names() -> list[str]:
    """Registered unit function names, sorted (built-ins included).

    Examples
    --------
    >>> from netsim.registry import unit_function_names
    >>> names = unit_function_names()
    >>> "p_unit" in names and "accumulator" in names and "winner_take_all" in names
    True
    >>> names == sorted(names)
    True
    """
    _ensure_builtins()
    return sorted(UNIT_FUNCTIONS)


def link_kind_names() -> list[str]:
    """Registered link family kinds, sorted (built-ins included).

    Examples
    --------
    >>> from netsim.registry import link_kind_names
    >>> [name for name in link_kind_names()
    ...  if name in {"weights", "stencil", "readout", "one_to_one", "mask", "constraint"}]
    ['constraint', 'mask', 'one_to_one', 'readout', 'stencil', 'weights']
    """
    _ensure_builtins()
    return sorted(LINK_KINDS)


def _ensure_builtins() -> None:
    # Built-ins register themselves on import; import lazily so that the spec layer does
    # not depend on the build layer at import time.
    import netsim.builder.links  # noqa: F401
    import netsim.builder.units  # noqa: F401
    import netsim.relations  # noqa: F401
