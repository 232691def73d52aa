"""Build layer: a validated :class:`~netsim.spec.network.NetworkSpec` becomes arrays.

Buffers, stencil slices, sparse matrices and enabled bits are allocated here, once, after
the size check; the simulator then only steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from netsim.builder.links import MaskLinks
from netsim.builder.population import Population, Site
from netsim.errors import NetsimError
from netsim.registry import LINK_KINDS, UNIT_FUNCTIONS, _ensure_builtins
from netsim.spec.network import DEFAULT_MAX_BYTES, NetworkSpec


@dataclass
class Model:
    """The built network: populations, link families, masks, in evaluation order."""

    spec: NetworkSpec
    populations: dict[str, Population]
    links: dict[str, object]
    masks: list[MaskLinks] = field(default_factory=list)
    readouts: dict[str, object] = field(default_factory=dict)

    def graph(self) -> nx.MultiDiGraph:
        """Populations as nodes, link families as edges (source -> target), with unit and
        link counts: :func:`netsim.builder.graph.network_graph` of the built model."""
        from netsim.builder.graph import network_graph

        return network_graph(self.spec, model=self)

    def pipeline_depth(self) -> dict[str, int]:
        """Steps after an input change before each population can reflect it.

        The synchronous contract makes a chain of k populations take k steps; this is the
        shortest such chain from a population without a unit function (an input).
        """
        g = self.graph()
        sources = [n for n, p in self.populations.items() if p.unit is None]
        depth = {}
        for s in sources:
            for node, d in nx.single_source_shortest_path_length(g, s).items():
                depth[node] = min(depth.get(node, d), d)
        return depth

    @property
    def n_units(self) -> int:
        return sum(p.size for p in self.populations.values())

    @property
    def n_links(self) -> int:
        return sum(link.n_links for link in self.links.values())

    @property
    def state_bytes(self) -> int:
        return sum(p.state.nbytes + p.next.nbytes for p in self.populations.values())


def build(spec: NetworkSpec, retina: tuple[int, int] | None = None,
          max_bytes: float = DEFAULT_MAX_BYTES, kernels: str = "auto") -> Model:
    """Allocate and wire the network.

    ``retina`` is the (H, W) of retinotopic populations when the network says
    ``retina: input`` (the simulator passes the stimulus's frame shape).  ``kernels``
    says how heavy loops run (:mod:`netsim.kernels`: ``auto``, ``numpy`` or ``numba``);
    the numbers are the same whichever runs.

    Examples
    --------
    >>> from netsim.spec.network import network_from_data
    >>> spec = network_from_data({"name": "t", "retina": [3, 3], "populations": {
    ...     "a": {"kind": "retinotopic", "fields": ["x"]}}})
    >>> build(spec).populations["a"].state.shape
    (1, 3, 3)
    """
    _ensure_builtins()
    from netsim.kernels import resolve

    kernels = resolve(kernels)
    retina = tuple(retina) if retina is not None else spec.retina
    needs_retina = any(p.kind == "retinotopic" and p.shape is None
                       for p in spec.populations.values())
    if needs_retina and retina is None:
        raise NetsimError("the network says retina: input but no input shape is known; give "
                          "a stimulus or set retina: [H, W]", file=spec.file, key="retina")
    from netsim.spec.network import check_size

    check_size(spec, retina, max_bytes)
    dtype = np.dtype(spec.dtype)
    pops: dict[str, Population] = {}
    for name, p in spec.populations.items():
        info = UNIT_FUNCTIONS[p.unit.function] if p.unit else None
        pop = Population(name, p.kind, spec.shape_of(name, retina), p.fields, p.output, dtype,
                         info, dict(p.unit.params) if p.unit else None, p.axes)
        pop.kernels = kernels
        for site, fn in p.sites.items():
            pop.sites[site] = Site(site, fn)
        pops[name] = pop
    links: dict[str, object] = {}
    masks: list[MaskLinks] = []
    readouts: dict[str, object] = {}
    for name, ls in spec.links.items():  # readouts first: constraint families read them
        if LINK_KINDS[ls.kind].no_target:
            vf = ls.params.get("values_from")
            readouts[name] = LINK_KINDS[ls.kind].cls(ls, pops[ls.source],
                                                     pops[vf] if vf else None)
    for name, ro in readouts.items():  # coarse-to-fine: a readout of offsets reads its base
        base = spec.links[name].params.get("offset_by")
        if base is not None:
            ro.offset_by = readouts[base]
    for name, ls in spec.links.items():
        if LINK_KINDS[ls.kind].targets_link or LINK_KINDS[ls.kind].no_target:
            continue
        src, tgt = pops[ls.source], pops[ls.target]
        cls = LINK_KINDS[ls.kind].cls
        c_order = ls.kind == "one_to_one" and "value" in (src.kind, tgt.kind) and \
            src.size == tgt.size  # one bin per record to a unit of another shape
        if ls.kind in ("one_to_one", "stencil") and src.shape != tgt.shape and not c_order:
            raise _located(NetsimError(f"shape mismatch: '{src.name}' has shape "
                                       f"{list(src.shape)} but '{tgt.name}' has shape "
                                       f"{list(tgt.shape)}"), spec, ("links", name))
        kwargs = {"network_file": spec.file} if ls.kind == "weights" else {}
        if ls.kind == "constraint":
            kwargs = {"readouts": readouts, "kernels": kernels}
        elif getattr(cls, "reads_readouts", False):  # e.g. rigid_estimate
            kwargs = {"readouts": readouts}
        try:
            family = cls(ls, src, tgt, **kwargs)
        except NetsimError as exc:
            raise _located(exc, spec, ("links", name)) from None
        site = tgt.sites[ls.site]
        n_out = getattr(family, "n_out", len(family.fields))  # constraint: 1 (the votes)
        if site.n_fields is not None and site.n_fields != n_out:
            raise _located(NetsimError(f"site '{tgt.name}.{ls.site}' receives {site.n_fields} "
                                       f"fields from another family but {n_out} "
                                       f"from this one"), spec, ("links", name, "fields"))
        site.n_fields = n_out
        site.links.append(family)
        tgt.sources.update(getattr(family, "upstream", {src.name}))
        links[name] = family
    for name, ls in spec.links.items():
        if LINK_KINDS[ls.kind].targets_link:
            try:
                masks.append(LINK_KINDS[ls.kind].cls(ls, pops[ls.source], links[ls.target]))
            except NetsimError as exc:
                raise _located(exc, spec, ("links", name)) from None
    for mask in masks:  # several masks onto one family AND their bits (MaskLinks.apply)
        mask.family.masks = tuple(m for m in masks if m.family is mask.family)
    return Model(spec, pops, links, masks, readouts)


def _located(exc: NetsimError, spec: NetworkSpec, path: tuple) -> NetsimError:
    """``exc`` with the network file, the line and the key path ``path`` filled in (an
    error about another file, e.g. a weight matrix, keeps its own)."""
    from netsim.spec.yamlio import format_path, parse_path

    if exc.file is not None and exc.file != spec.file:
        return exc
    if exc.key:
        try:
            path = parse_path(exc.key)
        except ValueError:
            pass
    file, line = spec.lines.where(path) if spec.lines else (spec.file, None)
    return NetsimError(exc.message, file=file or spec.file, line=exc.line or line,
                       key=exc.key or format_path(path))
