"""Network files: schema, immutable spec objects, and the cross-reference checks.

A network file declares populations (with their fields, unit function and sites) and
link families.  Loading it gives a :class:`NetworkSpec`; nothing numeric happens here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from netsim.errors import closest
from netsim.registry import (
    LINK_KINDS,
    SITE_FUNCTIONS,
    UNIT_FUNCTIONS,
    _ensure_builtins,
    link_kind_names,
)
from netsim.spec.expand import expand_network
from netsim.spec.schema import (
    Context,
    List,
    Map,
    Obj,
    Scalar,
    Tagged,
    check,
    frozen,
)
from netsim.spec.yamlio import LineMap

DTYPES = ("float64", "float32")
#: How to make a user's own unit function or link kind known (netsim.plugins).
PLUGIN_HINT = ("; a function of your own: register it with @netsim.unit_function (or "
               "@netsim.link_kind) in a module and load it with --import MODULE (or "
               "NETSIM_IMPORT=MODULE)")
DEFAULT_MAX_BYTES = 2 * 1024**3

# ----------------------------------------------------------------------------- schema

NAME = Scalar("str", doc="A name: letters, digits and _.")
RANGE = List(Scalar("quantity", doc="A number, or an expression over stimulus quantities "
                                     "(width, height, diagonal, focal_length, n_frames, "
                                     "n_records, speed_max, distance_max), e.g. "
                                     "2 * width, resolved when the network is built for a "
                                     "stimulus."),
             min_items=2, max_items=2,
             doc="[low, high] of the axis; bin centres run from low to high inclusive. "
                 "Either may be an expression over stimulus quantities "
                 "(docs/your-data.md): the space then follows the data.")
AXIS = Obj(
    {
        "name": Scalar("str", doc="Axis name, e.g. omega_y (used in plots and readouts)."),
        "range": RANGE,
        "bins": Scalar("int_quantity", exclusive_minimum=0,
                       doc="Number of bins (units) along the axis; a positive whole number, "
                           "or an expression over stimulus quantities (e.g. n_records: one "
                           "bin per record), rounded to a whole number when resolved."),
        "units": Scalar("str", default="", doc="Physical unit for plots, e.g. px or rad/s."),
    },
    doc="One quantised axis of a parameter space.",
)


def _unit_variants() -> dict:
    _ensure_builtins()
    return {name: dict(info.params) for name, info in UNIT_FUNCTIONS.items()}


def _link_variants() -> dict:
    _ensure_builtins()
    return {name: dict(info.params) for name, info in LINK_KINDS.items()}


UNIT = Tagged(
    "function",
    _unit_variants,
    doc="The unit function every unit of the population runs each step, and its parameters.",
    tag_doc="Name of a registered unit function.",
    default=None,
    nullable=True,
    unknown_hint=PLUGIN_HINT,
)
SITE = Obj(
    {
        "function": Scalar("str", default="sum", choices=SITE_FUNCTIONS,
                           doc="How the links arriving at the site are reduced: sum, mean "
                               "(weighted mean over enabled links), max, min or product."),
        "doc": Scalar("str", default="", doc="Free text."),
    },
    doc="A named input port of the units.",
)
# foreach and extends are resolved before validation (netsim.spec.expand); they are in the
# schema so that editors know them.
FOREACH = Map(List(Scalar("any", doc="A value: a name or a number."), min_items=1),
              default=None, nullable=True,
              doc="Repeat this entry once per value (per combination of values, for several "
                  "variables): <var> in its name and in its strings is replaced by the value, "
                  "e.g. foreach: {k: [x, y, z]} with the name T<k>.")
TEMPLATE_NAME = r"^([A-Za-z_]|<[A-Za-z_][A-Za-z0-9_]*>)([A-Za-z0-9_]|<[A-Za-z_][A-Za-z0-9_]*>)*$"
_POP_COMMON = {
    "fields": List(NAME, default=None, min_items=1, nullable=True,
                   doc="Named state fields of each unit (a variable record). Default: "
                       "[potential, output]."),
    "output": Scalar("str", default=None, nullable=True,
                     doc="Field that links read when they name no fields. Default: 'output' "
                         "if present, else the first field."),
    "unit": UNIT,
    "sites": Map(SITE, default={}, doc="Named sites (input ports)."),
    "doc": Scalar("str", default="", doc="Free text."),
    "foreach": FOREACH,
}
POPULATION = Tagged(
    "kind",
    lambda: {
        "retinotopic": {
            "shape": List(Scalar("int", exclusive_minimum=0), default=None, min_items=2,
                          max_items=2, nullable=True,
                          doc="[H, W]; default: the network's retina."),
        },
        "parameter": {"axes": List(AXIS, min_items=1, doc="The quantised axes.")},
        "value": {"axis": AXIS},
    },
    common=_POP_COMMON,
    doc="An array of identical units.",
    tag_doc="retinotopic (one unit per image position), parameter (one unit per quantised "
            "value of named axes) or value (one unit per value of a scalar).",
)
LINK = Tagged(
    "kind",
    _link_variants,
    common={
        "from": Scalar("str", doc="Source population."),
        "to": Scalar("str", default=None, nullable=True,
                     doc="Target 'population.site' (for mask: a link family name; a readout "
                         "has none)."),
        "doc": Scalar("str", default="", doc="Free text."),
        "foreach": FOREACH,
    },
    doc="A family of links declared once.",
    tag_doc="Name of a registered link kind.",
    unknown_hint=PLUGIN_HINT,
)
NETWORK = Obj(
    {
        "name": Scalar("str", doc="Network name."),
        "description": Scalar("str", default="", doc="Free text."),
        "dtype": Scalar("str", default="float64", choices=DTYPES,
                        doc="Floating type of every state buffer."),
        "retina": Scalar("any", default="input",
                         doc="[H, W] of retinotopic populations, or 'input' to take it from "
                             "the stimulus."),
        "extends": Scalar("str", default=None, nullable=True,
                          doc="A network file (read from this file's folder) that this one "
                              "extends: an entry here replaces the base's entry of that name "
                              "whole, null removes one, other keys replace the base's."),
        "populations": Map(POPULATION, doc="The populations, by name.",
                           editor_key_pattern=TEMPLATE_NAME),
        "links": Map(LINK, default={}, doc="The link families, by name.",
                     editor_key_pattern=TEMPLATE_NAME),
    },
    doc="A netsim network file.",
)

# --------------------------------------------------------------------------- spec objects


@dataclass(frozen=True)
class UnitSpec:
    function: str
    params: Mapping[str, Any]


@dataclass(frozen=True)
class PopulationSpec:
    name: str
    kind: str
    shape: tuple[int, ...] | None  # None: the retina, resolved at build time
    fields: tuple[str, ...]
    output: str
    unit: UnitSpec | None
    sites: Mapping[str, str]  # site name -> site function
    axes: tuple[Mapping[str, Any], ...] = ()

    @property
    def ndim(self) -> int:
        return 2 if self.kind == "retinotopic" else len(self.axes)


@dataclass(frozen=True)
class LinkSpec:
    name: str
    kind: str
    source: str
    target: str  # population (or, for masks, link family)
    site: str | None
    params: Mapping[str, Any]


@dataclass(frozen=True)
class NetworkSpec:
    """A validated, immutable network.  ``raw`` keeps the resolved data for output."""

    name: str
    dtype: str
    retina: tuple[int, int] | None
    populations: Mapping[str, PopulationSpec]
    links: Mapping[str, LinkSpec]
    raw: Mapping[str, Any]
    file: str | None = None
    # Line numbers of the network's keys, so build-time errors can name a line too.
    lines: LineMap | None = field(default=None, compare=False, repr=False)
    # The data as declared (foreach and extends expanded, overrides applied, no defaults
    # filled in): what `netsim validate --expand` prints.
    declared: Mapping[str, Any] | None = field(default=None, compare=False, repr=False)

    @property
    def sized_from_data(self) -> list[tuple[str, int]]:
        """``(population, axis index)`` of every axis whose range is an expression over
        stimulus quantities, still to be resolved (:func:`resolve_network`)."""
        return [(name, i) for name, p in self.populations.items()
                for i, a in enumerate(p.axes)
                if any(isinstance(v, str) for v in a["range"]) or isinstance(a["bins"], str)]

    @property
    def params_from_data(self) -> list[tuple]:
        """Key paths of every parameter given as an expression over stimulus quantities
        (a ``"quantity"`` slot of a unit function, link kind or relation, e.g. a vote's
        ``velocity_noise: velocity_noise``), still to be resolved (:func:`resolve_network`):
        ``("populations", name, "unit", key)`` or ``("links", name, key)`` or, for a
        relation's parameter, ``("links", name, "params", key)``."""
        out: list[tuple] = []
        for name, p in self.populations.items():
            if p.unit is None:
                continue
            slots = UNIT_FUNCTIONS[p.unit.function].params
            out += [("populations", name, "unit", k) for k, v in p.unit.params.items()
                    if _is_expression(slots.get(k), v)]
        for name, link in self.links.items():
            info = LINK_KINDS[link.kind]
            out += [("links", name, k) for k, v in link.params.items()
                    if _is_expression(info.params.get(k), v)]
            nested = getattr(info.cls, "quantity_params", None)  # a relation's (constraint)
            if nested is not None:
                out += [("links", name) + tuple(k) for k in nested(link)]
        return out

    def shape_of(self, pop: str, retina: tuple[int, int] | None = None) -> tuple[int, ...]:
        p = self.populations[pop]
        if p.kind == "retinotopic":
            shape = p.shape or retina or self.retina
            if shape is None:
                raise ValueError("retina shape not known yet")
            return tuple(shape)
        return tuple(axis_bins(a) for a in p.axes)

    def unit_count(self, retina: tuple[int, int] | None = None) -> int:
        # math.prod on Python ints: np.prod would overflow int64 silently for the huge
        # parameter spaces the size check exists to refuse.
        return sum(math.prod(self.shape_of(p, retina)) for p in self.populations)

    def state_bytes(self, retina: tuple[int, int] | None = None) -> int:
        """Bytes of the double-buffered state: 2 x units x fields x itemsize."""
        item = np.dtype(self.dtype).itemsize
        return sum(
            2 * item * len(p.fields) * math.prod(self.shape_of(name, retina))
            for name, p in self.populations.items()
        )


# ------------------------------------------------------------------------- the checks


def network_from_data(data: Any, lines: LineMap | None = None, file: str | None = None
                      ) -> NetworkSpec:
    """Validate parsed YAML data and build the :class:`NetworkSpec`.

    Examples
    --------
    >>> spec = network_from_data({"name": "tiny", "retina": [4, 4], "populations": {
    ...     "a": {"kind": "retinotopic", "fields": ["x"]}}})
    >>> spec.shape_of("a")
    (4, 4)
    """
    data, lines = expand_network(data, lines, file)
    ctx = Context(lines, file)
    d = check(data, NETWORK, (), ctx)
    # Resolved above: not part of the network any more.
    d.pop("extends", None)
    for section in ("populations", "links"):
        for entry in d[section].values():
            entry.pop("foreach", None)
    retina = d["retina"]
    if retina != "input":
        if (not isinstance(retina, list) or len(retina) != 2
                or not all(isinstance(n, int) and not isinstance(n, bool) and n > 0
                           for n in retina)):
            raise ctx.error(("retina",), f"expected [H, W] with positive whole numbers or "
                            f"'input', found {retina!r}")
        retina = tuple(retina)
    else:
        retina = None

    pops: dict[str, PopulationSpec] = {}
    for name, p in d["populations"].items():
        path = ("populations", name)
        fields = tuple(p["fields"] or ("potential", "output"))
        if len(set(fields)) != len(fields):
            raise ctx.error(path + ("fields",), f"duplicate field name in {list(fields)}")
        output = p["output"] or ("output" if "output" in fields else fields[0])
        if output not in fields:
            raise ctx.error(path + ("output",), f"'{output}' is not a field of this population;"
                            f" expected one of {', '.join(fields)}" + closest(output, fields))
        unit = None
        sites = {s: v["function"] for s, v in p["sites"].items()}
        if p["unit"] is not None:
            fn = p["unit"]["function"]
            info = UNIT_FUNCTIONS[fn]
            missing = [f for f in info.fields if f not in fields]
            if missing:
                raise ctx.error(path + ("fields",), f"unit function '{fn}' needs fields "
                                f"{', '.join(info.fields)}; missing {', '.join(missing)}")
            missing = [s for s in info.sites if s not in sites]
            if missing:
                raise ctx.error(path + ("sites",), f"unit function '{fn}' needs sites "
                                f"{', '.join(info.sites)}; missing {', '.join(missing)}")
            params = {k: v for k, v in p["unit"].items() if k != "function"}
            unit = UnitSpec(fn, MappingProxyType(params))
        axes: tuple = ()
        shape = None
        if p["kind"] == "retinotopic":
            shape = tuple(p["shape"]) if p["shape"] else None
        elif p["kind"] == "parameter":
            axes = tuple(frozen(a) for a in p["axes"])
        else:
            axes = (frozen(p["axis"]),)
        for i, a in enumerate(axes):
            apath = path + (("axes", i) if p["kind"] == "parameter" else ("axis",))
            lo, hi = a["range"]
            if isinstance(lo, str) or isinstance(hi, str):
                continue  # sized from the data: checked when resolved (resolve_network)
            if not hi > lo:
                raise ctx.error(apath + ("range",), f"expected low < high, found [{lo}, {hi}]")
        names = [a["name"] for a in axes]
        if len(set(names)) != len(names):
            raise ctx.error(path + ("axes",), f"duplicate axis name in {names}")
        pops[name] = PopulationSpec(name, p["kind"], shape, fields, output, unit,
                                    MappingProxyType(sites), axes)

    links: dict[str, LinkSpec] = {}
    for name, link in d["links"].items():
        path = ("links", name)
        info = LINK_KINDS[link["kind"]]
        src = link["from"]
        if src not in pops:
            raise ctx.error(path + ("from",), f"no population named '{src}'; expected one of "
                            f"{', '.join(pops)}" + closest(src, pops))
        to = link["to"]
        if info.no_target or to is None:
            if not info.no_target:
                raise ctx.error(path + ("to",), "missing required key")
            if to is not None:
                raise ctx.error(path + ("to",), f"a {link['kind']} family has no target; "
                                f"later families name it instead")
            target, site = None, None
        elif info.targets_link:
            target, site = to, None
            if target not in d["links"]:
                raise ctx.error(path + ("to",), f"no link family named '{target}'; expected "
                                f"one of {', '.join(d['links'])}" + closest(target, d["links"]))
        else:
            if to.count(".") != 1:
                raise ctx.error(path + ("to",), f"expected 'population.site', found '{to}'")
            target, site = to.split(".")
            if target not in pops:
                raise ctx.error(path + ("to",), f"no population named '{target}'; expected "
                                f"one of {', '.join(pops)}" + closest(target, pops))
            if site not in pops[target].sites:
                have = list(pops[target].sites)
                raise ctx.error(path + ("to",), f"population '{target}' has no site '{site}'; "
                                f"expected one of {', '.join(have) or '(none declared)'}"
                                + closest(site, have))
        params = {k: v for k, v in link.items() if k not in ("kind", "from", "to", "doc")}
        links[name] = LinkSpec(name, link["kind"], src, target, site, frozen(params))

    spec = NetworkSpec(d["name"], d["dtype"], retina, MappingProxyType(pops),
                       MappingProxyType(links), frozen(d), file, lines, frozen(data))
    # Kind-specific checks (field names, shapes, weight lengths) belong to each link kind.
    for name, link in links.items():
        cls = LINK_KINDS[link.kind].cls
        check_fn = getattr(cls, "check_spec", None)
        if check_fn is not None:
            check_fn(spec, link, lambda key, msg, _n=name: ctx.error(("links", _n) + key, msg))
    _check_site_fields(spec, ctx)
    return spec


def axis_bins(axis: Mapping[str, Any]) -> int:
    """The bins of an axis; 1 while they are an expression still to be resolved
    (:func:`resolve_network`), so that counts before sizing stay defined.

    Examples
    --------
    >>> axis_bins({"bins": 5}), axis_bins({"bins": "n_records"})
    (5, 1)
    """
    b = axis["bins"]
    return 1 if isinstance(b, str) else int(b)


def _is_expression(node: Any, value: Any) -> bool:
    """Whether ``value`` in the slot ``node`` is an expression over stimulus quantities
    still to be resolved (not a number, nor a fraction such as ``"1/6"``)."""
    from netsim.spec.schema import to_float

    return isinstance(node, Scalar) and node.type in ("quantity", "int_quantity") \
        and isinstance(value, str) and to_float(value) is None


def resolve_network(spec: NetworkSpec, quantities: Mapping[str, float | None]
                    ) -> NetworkSpec:
    """``spec`` with every axis range that names stimulus quantities evaluated for
    ``quantities`` (:mod:`netsim.spec.quantities`), and every parameter given as such an
    expression (:attr:`NetworkSpec.params_from_data`: a declared ``velocity_noise``
    carried into each link that votes with it); ``spec`` itself when there are none.

    An expression that names a quantity the stimulus lacks, or a range that comes out
    empty, is a one-line error naming the axis's (or the parameter's) line.

    Examples
    --------
    >>> spec = network_from_data({"name": "n", "populations": {"foe": {
    ...     "kind": "parameter", "axes": [
    ...         {"name": "x", "range": ["-width", "2 * width"], "bins": 5}]}}})
    >>> spec.sized_from_data
    [('foe', 0)]
    >>> resolve_network(spec, {"width": 64}).populations["foe"].axes[0]["range"]
    (-64.0, 128.0)
    >>> resolve_network(spec, {"width": 0})
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: populations.foe.axes.0.range: sized from the data as ...

    A parameter slot declared as a quantity takes the number the same way:

    >>> spec = network_from_data({"name": "n", "retina": [1, 2], "populations": {
    ...     "g": {"kind": "retinotopic", "fields": ["a", "member"],
    ...           "unit": {"function": "member_gate", "gate": "2 * velocity_noise"},
    ...           "sites": {"input": {}, "members": {}}}}})
    >>> spec.params_from_data
    [('populations', 'g', 'unit', 'gate')]
    >>> resolve_network(spec, {"velocity_noise": 0.01}).populations["g"].unit.params["gate"]
    0.02
    """
    from netsim.spec.quantities import evaluate, names_in
    from netsim.spec.schema import thawed

    todo = spec.sized_from_data
    params = spec.params_from_data
    if not todo and not params:
        return spec
    data = thawed(spec.declared if spec.declared is not None else spec.raw)
    ctx = Context(spec.lines, spec.file)
    for path in params:
        holder = data
        for key in path[:-1]:
            holder = holder[key]
        text = holder[path[-1]]
        try:
            holder[path[-1]] = evaluate(text, quantities)
        except ValueError as exc:
            raise ctx.error(path, f"given from the data as {text!r}: {exc}") from None
    for pop, i in todo:
        p = spec.populations[pop]
        path = ("populations", pop) + (("axes", i) if p.kind == "parameter" else ("axis",))
        axis = data["populations"][pop]["axes"][i] if p.kind == "parameter" \
            else data["populations"][pop]["axis"]
        exprs = list(p.axes[i]["range"])
        bins = p.axes[i]["bins"]
        if isinstance(bins, str):
            try:
                n = evaluate(bins, quantities)
            except ValueError as exc:
                raise ctx.error(path + ("bins",), f"sized from the data as {bins!r}: "
                                f"{exc}") from None
            if not 1 <= round(n) <= 2**31:
                raise ctx.error(path + ("bins",), f"sized from the data as {bins!r} = {n:g} "
                                f"for this stimulus; expected a positive number of bins")
            axis["bins"] = int(round(n))
        if not any(isinstance(e, str) for e in exprs):
            continue
        try:
            values = [evaluate(e, quantities) if isinstance(e, str) else float(e)
                      for e in exprs]
        except ValueError as exc:
            raise ctx.error(path + ("range",), f"sized from the data as {exprs}: "
                            f"{exc}") from None
        if not values[1] > values[0]:
            used = sorted({n for e in exprs if isinstance(e, str) for n in names_in(e)})
            given = ", ".join(f"{n}={quantities.get(n)!r}" for n in used)
            raise ctx.error(path + ("range",), f"sized from the data as {exprs} = "
                            f"{values} for this stimulus ({given}); expected low < high")
        axis["range"] = values
    return network_from_data(data, spec.lines, spec.file)


def _check_site_fields(spec: NetworkSpec, ctx: Context) -> None:
    """Sites whose unit function reads a fixed list of fields (``site_fields`` of
    :func:`netsim.registry.unit_function`) get that many from every link into them; a link
    that names no ``fields`` carries the source's output field only.  (Constraint links
    carry one value, the votes, whatever fields their relation reads; a kind with a
    ``carries`` attribute, e.g. ``rigid_estimate``, that many.)"""
    for name, link in spec.links.items():
        if link.site is None or link.kind == "constraint":
            continue
        unit = spec.populations[link.target].unit
        want = UNIT_FUNCTIONS[unit.function].site_fields.get(link.site) if unit else None
        carries = getattr(LINK_KINDS[link.kind].cls, "carries", None)  # a fixed count
        got = carries if carries is not None else len(link.params.get("fields") or (None,))
        if want is not None and got != len(want):
            raise ctx.error(("links", name, "fields"), (
                f"site '{link.target}.{link.site}' of unit function '{unit.function}' takes "
                f"{len(want)} fields ({', '.join(want)}, in this order) but this link "
                f"carries {got}; name them in fields"))


def check_size(spec: NetworkSpec, retina: tuple[int, int] | None, max_bytes: float,
               ctx: Context | None = None) -> None:
    """Refuse networks whose state would not fit ``max_bytes``, before allocating.

    The error names the largest population (file, line and key ``populations.<name>``
    of the network, unless ``ctx`` says otherwise).

    Examples
    --------
    >>> spec = network_from_data({"name": "tiny", "retina": "input", "populations": {
    ...     "a": {"kind": "retinotopic", "fields": ["x"]}}})
    >>> check_size(spec, (4, 4), max_bytes=1000)  # 2 x 16 units x 1 field x 8 bytes = 256
    >>> check_size(spec, (100, 100), max_bytes=1000)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: populations.a: network too large: 10,000 units need 160,000 \
bytes of state, over the limit of 1,000 bytes (limits.max_bytes)...
    """
    units = spec.unit_count(retina)
    nbytes = spec.state_bytes(retina)
    if nbytes > max_bytes:
        biggest = max(spec.populations, key=lambda p: math.prod(spec.shape_of(p, retina)))
        ctx = ctx or Context(spec.lines, spec.file)
        raise ctx.error(
            ("populations", biggest),
            f"network too large: {units:,} units need {nbytes:,} bytes of state, over the "
            f"limit of {int(max_bytes):,} bytes (limits.max_bytes); the largest population "
            f"is '{biggest}' with shape {list(spec.shape_of(biggest, retina))}: use fewer "
            f"bins or decompose the parameter space",
        )


def link_kinds_doc() -> str:  # pragma: no cover - used by docs
    """The registered link kinds, sorted, as one comma-separated line (for the docs).

    Examples
    --------
    >>> link_kinds_doc()
    'constraint, mask, one_to_one, readout, rigid_estimate, stencil, weights'
    """
    return ", ".join(link_kind_names())


def parameter_unit_counts(spec: NetworkSpec) -> tuple[int, int]:
    """Units of the parameter and value populations as declared, and in one space.

    The second number is the size of the single undecomposed space over every distinct
    axis (by name) of those populations: what a Hough decomposition (Section 4) saves.
    The paper's example: eight parameters of 100 values need 100^8 units in one space.

    Examples
    --------
    >>> axes = lambda *n: [{"name": a, "range": [0, 1], "bins": 100} for a in n]
    >>> spec = network_from_data({"name": "d", "populations": {
    ...     "p": {"kind": "parameter", "axes": axes("a", "b")},
    ...     "q": {"kind": "parameter", "axes": axes("c", "d")}}})
    >>> parameter_unit_counts(spec)
    (20000, 100000000)
    """
    declared = 0
    bins: dict[str, int] = {}
    for p in spec.populations.values():
        if p.kind == "retinotopic":
            continue
        declared += math.prod(axis_bins(a) for a in p.axes)
        for a in p.axes:
            bins.setdefault(a["name"], axis_bins(a))
    return declared, math.prod(bins.values()) if bins else 0
