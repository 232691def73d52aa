"""A network as a graph: populations as nodes, link families as edges (networkx).

:func:`network_graph` reads the spec alone, so a network whose retina comes from its input
has a graph before any stimulus is known; given the built :class:`~netsim.builder.builder.Model`
it adds unit and link counts.  :meth:`Model.graph() <netsim.builder.builder.Model.graph>` is
this graph.  :func:`unit_graph` is the graph of units and single links of a small built
network, and :func:`graph_report` names its cycles and the populations nothing feeds or reads
(``netsim validate`` prints it; ``netsim graph`` writes the graph).

Edges, keyed by the family's name:

* a family with a target population (``stencil``, ``one_to_one``, ``weights``,
  ``constraint``) is an edge from its source to its target;
* a ``mask`` acts on another family's links: an edge from the mask's source to that
  family's target (the state that decides which links carry), attribute ``masks``;
* a ``readout`` has no target of its own: its values reach every constraint family that
  names it in ``readouts`` (decomposition, Section 4), an edge ``READOUT>FAMILY`` from the
  readout's source to that family's target for each (and ``READOUT(POP)>FAMILY`` from
  each population of the coarser readouts it is an offset from, ``offset_by``).
"""

from __future__ import annotations

import math
from itertools import islice
from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

from netsim.errors import NetsimError
from netsim.registry import LINK_KINDS, _ensure_builtins
from netsim.spec.network import NetworkSpec

if TYPE_CHECKING:
    from netsim.builder.builder import Model

#: ``netsim graph --units`` refuses networks with more units than this (``--max-units``).
DEFAULT_MAX_UNITS = 2000
#: Link kinds whose ``readouts`` param names readout families they read.
READS_READOUTS = ("constraint", "rigid_estimate")


def _shape(spec: NetworkSpec, name: str, retina, model: Model | None
           ) -> tuple[int, ...] | None:
    if model is not None:
        return tuple(model.populations[name].shape)
    try:
        return spec.shape_of(name, retina)
    except ValueError:  # retina: input, and no input yet
        return None


def network_graph(spec: NetworkSpec, retina: tuple[int, int] | None = None,
                  model: Model | None = None) -> nx.MultiDiGraph:
    """Populations as nodes, link families as edges (see the module docstring).

    Node attributes: ``kind``, ``function`` (the unit function, ``""`` for an input),
    ``fields``, ``sites``, ``readouts`` (the readout families reading it, if any) and, once
    the shape is known (a retina in the network, ``retina`` or ``model``), ``shape``
    (``"HxW"``) and ``units``.  Edge attributes: ``name``, ``kind``, ``relation``
    (constraint families), ``site`` (``target.site``), ``masked`` (a mask acts on the
    family) and, given ``model``, ``links`` (the links the family stands for).

    Examples
    --------
    >>> from netsim.spec.config import load_network
    >>> g = network_graph(load_network("networks/horn_schunck.yaml"), retina=(20, 24))
    >>> sorted(g.nodes), g.number_of_edges()
    (['flow', 'gradient', 'image'], 3)
    >>> g.nodes["flow"]["function"], g.nodes["flow"]["units"]
    ('horn_schunck', 480)
    >>> sorted((a, b, k) for a, b, k in g.edges(keys=True))
    [('flow', 'flow', 'avg'), ('gradient', 'flow', 'grad_in'), ('image', 'gradient', 'frames_in')]
    """
    _ensure_builtins()
    g = nx.MultiDiGraph(name=spec.name)
    for name, p in spec.populations.items():
        attrs = {"kind": p.kind, "function": p.unit.function if p.unit else "",
                 "fields": ",".join(p.fields), "sites": ",".join(p.sites)}
        readouts = [n for n, ls in spec.links.items()
                    if LINK_KINDS[ls.kind].no_target and ls.source == name]
        if readouts:
            attrs["readouts"] = ",".join(readouts)
        shape = _shape(spec, name, retina, model)
        if shape is not None:
            attrs["shape"] = "x".join(map(str, shape))
            attrs["units"] = math.prod(shape)
        g.add_node(name, **attrs)
    masked = {ls.target for ls in spec.links.values() if LINK_KINDS[ls.kind].targets_link}
    for name, ls in spec.links.items():
        info = LINK_KINDS[ls.kind]
        if info.no_target:
            continue  # a readout: its edges are the families that read it, below
        attrs = {"name": name, "kind": ls.kind,
                 "relation": str(ls.params.get("relation") or "")}
        if info.targets_link:
            g.add_edge(ls.source, spec.links[ls.target].target, key=name,
                       masks=ls.target, **attrs)
            continue
        attrs.update(site=f"{ls.target}.{ls.site}", masked=name in masked)
        if model is not None:
            attrs["links"] = int(model.links[name].n_links)
        g.add_edge(ls.source, ls.target, key=name, **attrs)
    for name, ls in spec.links.items():
        for r in (ls.params.get("readouts") or ()) if ls.kind in READS_READOUTS else ():
            for pop in sorted(_peak_sources(spec, r)):
                key = f"{r}>{name}" if pop == spec.links[r].source else f"{r}({pop})>{name}"
                g.add_edge(pop, ls.target, key=key, name=key, kind="readout", relation="",
                           readout=r)
    return g


def _peak_sources(spec: NetworkSpec, readout: str) -> set[str]:
    """The populations whose peaks a readout reports: its source, and those of the
    readouts it is an offset from (``offset_by``, coarse-to-fine re-centring)."""
    ls = spec.links[readout]
    out = {ls.source}
    if ls.params.get("offset_by"):
        out |= _peak_sources(spec, ls.params["offset_by"])
    return out


def graph_report(g: nx.MultiDiGraph, max_cycles: int = 5) -> dict:
    """Counts, cycles and the populations nothing feeds or reads, of a network graph.

    ``cycles`` lists up to ``max_cycles`` of the graph's simple cycles, shortest first
    (``n_cycles`` counts them, up to 1000); a cycle is a recurrent path, such as a
    relaxation's stencil onto itself or a winner-take-all's competition.  ``unfed`` are
    populations no other population feeds (inputs, or a mistake when they have a unit
    function), ``unread`` those no other population and no readout reads (outputs, or a
    mistake).

    Examples
    --------
    >>> from netsim.spec.config import load_network
    >>> r = graph_report(network_graph(load_network("networks/horn_schunck.yaml")))
    >>> r["nodes"], r["edges"], r["cycles"], r["unfed"], r["unread"]
    (3, 3, [['flow', 'flow']], ['image'], ['flow'])
    >>> graph_text(r)
    'graph: 3 nodes, 3 edges; cycles: flow -> flow; nothing feeds image; nothing reads flow'
    """
    simple = nx.DiGraph(g)
    found = [list(c) for c in islice(nx.simple_cycles(simple), 1000)]
    for c in found:  # start each cycle at its smallest name, so the text is stable
        k = c.index(min(c))
        c[:] = c[k:] + c[:k]
    found.sort(key=lambda c: (len(c), c))
    return {"nodes": g.number_of_nodes(), "edges": g.number_of_edges(),
            "cycles": [c + [c[0]] for c in found[:max_cycles]], "n_cycles": len(found),
            "unfed": sorted(n for n in g if not set(g.predecessors(n)) - {n}),
            "unread": sorted(n for n in g if not set(g.successors(n)) - {n}
                             and not g.nodes[n].get("readouts"))}


def graph_text(report: dict) -> str:
    """One line of :func:`graph_report` for ``netsim validate``.

    Examples
    --------
    >>> graph_text({"nodes": 2, "edges": 1, "cycles": [], "n_cycles": 0, "unfed": ["a"],
    ...             "unread": ["b"]})
    'graph: 2 nodes, 1 edges; no cycles; nothing feeds a; nothing reads b'
    """
    parts = [f"graph: {report['nodes']} nodes, {report['edges']} edges"]
    if report["cycles"]:
        more = report["n_cycles"] - len(report["cycles"])
        parts.append("cycles: " + ", ".join(" -> ".join(c) for c in report["cycles"])
                     + (f" and {more} more" if more > 0 else ""))
    else:
        parts.append("no cycles")
    for key, words in (("unfed", "nothing feeds"), ("unread", "nothing reads")):
        if report[key]:
            parts.append(f"{words} {', '.join(report[key])}")
    return "; ".join(parts)


def _unit_name(pop: str, index) -> str:
    return f"{pop}[{','.join(str(int(i)) for i in index)}]"


def unit_graph(model: Model, max_units: int = DEFAULT_MAX_UNITS) -> nx.MultiDiGraph:
    """One node per unit (``"pop[i,j]"``) and one edge per single link, of a small network.

    The links are those :meth:`netsim.Simulator.inspect` lists (``LinkFamily.incoming``)
    in the model's current state: a constraint family's links are the sources whose votes
    reach a unit now, and a link a mask cut has ``enabled`` false.  Edge attributes:
    ``family``, ``site``, ``weight``, ``enabled``.  A network of more than ``max_units``
    units is refused with a one-line :class:`~netsim.errors.NetsimError`.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "t", "retina": [2, 3], "populations": {
    ...     "a": {"kind": "retinotopic"},
    ...     "b": {"kind": "retinotopic", "unit": {"function": "threshold"},
    ...           "sites": {"input": {"function": "sum"}}}},
    ...     "links": {"ab": {"kind": "stencil", "from": "a", "to": "b.input",
    ...                      "offsets": [[0, -1], [0, 1]]}}}))
    >>> g = unit_graph(model)
    >>> g.number_of_nodes(), g.number_of_edges()  # 2 rows x 2 neighbour pairs x 2 ways
    (12, 8)
    >>> sorted(g.predecessors("b[0,1]"))
    ['a[0,0]', 'a[0,2]']
    """
    n = model.n_units
    if n > max_units:
        raise NetsimError(f"one node per unit, and network '{model.spec.name}' has "
                          f"{n:,} units; at most {max_units:,} (raise --max-units, or give "
                          f"a smaller stimulus)", key="--units")
    g = nx.MultiDiGraph(name=model.spec.name)
    for name, pop in model.populations.items():
        for index in np.ndindex(*pop.shape):
            g.add_node(_unit_name(name, index), population=name,
                       index=",".join(map(str, index)))
    for family in model.links.values():
        target = family.target.name
        for index in np.ndindex(*family.target.shape):
            for lk in family.incoming(index):
                g.add_edge(_unit_name(lk.source, lk.source_index), _unit_name(target, index),
                           family=lk.family, site=lk.site, weight=float(lk.weight),
                           enabled=bool(lk.enabled))
    return g
