"""Network graphs as files: GraphML and GEXF for graph tools, PNG and SVG drawings.

The graphs come from :func:`netsim.builder.graph.network_graph` (populations and link
families) or :func:`netsim.builder.graph.unit_graph` (units and links); here they are only
written, atomically (:mod:`netsim.atomic`).
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402

from netsim import atomic  # noqa: E402

#: The file kinds :func:`save_graph` writes, by suffix.
GRAPH_SUFFIXES = (".graphml", ".gexf", ".png", ".svg")

_KIND_COLOURS = {"retinotopic": "#8fb8de", "parameter": "#f4b183", "value": "#a9d18e"}


def _layout(g: nx.MultiDiGraph) -> dict:
    """Layers left to right by the longest path from an input (cycles ignored)."""
    simple = nx.DiGraph(g)
    simple.remove_edges_from(nx.selfloop_edges(simple))
    try:
        order = list(nx.topological_sort(simple))
    except nx.NetworkXUnfeasible:  # a cycle through several populations
        return nx.spring_layout(simple, seed=0)
    depth = {}
    for n in order:
        depth[n] = max((depth[p] + 1 for p in simple.predecessors(n)), default=0)
    for n in simple:
        simple.nodes[n]["layer"] = depth[n]
    return nx.multipartite_layout(simple, subset_key="layer")


def draw_graph(g: nx.MultiDiGraph, ax=None):
    """Draw a population graph: nodes coloured by kind and labelled with their unit
    function, shape and readouts; edges labelled with family names, a mask's dashed, a
    readout's use dotted.  Returns the Axes.

    Examples
    --------
    >>> from netsim.builder.graph import network_graph
    >>> from netsim.spec.config import load_network
    >>> ax = draw_graph(network_graph(load_network("networks/horn_schunck.yaml")))
    >>> sorted(t.get_text().split("\\n")[0] for t in ax.texts if "\\n" in t.get_text())
    ['flow', 'gradient', 'image']
    >>> plt.close(ax.figure)
    """
    pos = _layout(g)
    if ax is None:
        columns = len({round(x, 6) for x, _ in pos.values()})
        rows = max(sum(1 for x2, _ in pos.values() if round(x2, 6) == round(x, 6))
                   for x, _ in pos.values()) if pos else 1
        _, ax = plt.subplots(figsize=(min(2 + 2.4 * columns, 30), min(1.8 + 1.3 * rows, 20)))
    colours = [_KIND_COLOURS.get(g.nodes[n].get("kind"), "#d9d9d9") for n in g]
    nx.draw_networkx_nodes(g, pos, ax=ax, node_color=colours, node_size=3600,
                           edgecolors="black")
    labels = {n: f"{n}\n{g.nodes[n].get('function') or 'input'}"
              + (f"\n{g.nodes[n]['shape']}" if "shape" in g.nodes[n] else "")
              + (f"\n-> {g.nodes[n]['readouts']}" if g.nodes[n].get("readouts") else "")
              for n in g}
    nx.draw_networkx_labels(g, pos, labels=labels, ax=ax, font_size=7)
    styles = {"mask": ("dashed", "black", 1.0), "readout": ("dotted", "grey", 0.8)}
    for kind in ("family", "mask", "readout"):
        style, colour, width = styles.get(kind, ("solid", "black", 1.2))
        edges = [(a, b) for a, b, d in g.edges(data=True)
                 if (d.get("kind") if d.get("kind") in styles else "family") == kind]
        nx.draw_networkx_edges(g, pos, edgelist=edges, ax=ax, style=style, edge_color=colour,
                               width=width, node_size=3600, arrows=True, arrowsize=14,
                               connectionstyle="arc3,rad=0.12")
    names = {}
    for a, b, d in g.edges(data=True):
        if a != b and d.get("kind") != "readout":  # readout uses: dotted, unlabelled
            names.setdefault((a, b), []).append(str(d.get("name", "")))
    nx.draw_networkx_edge_labels(g, pos, edge_labels={k: ", ".join(v) for k, v in names.items()},
                                 ax=ax, font_size=7, connectionstyle="arc3,rad=0.12")
    loops = sorted({a for a, b in g.edges() if a == b})
    title = g.graph.get("name", "")
    if loops:
        title += "  (recurrent: " + ", ".join(loops) + ")"
    ax.set_title(title)
    ax.margins(0.12, 0.25)
    ax.set_axis_off()
    return ax


def save_graph(g: nx.MultiDiGraph, path: str | os.PathLike) -> Path:
    """Write ``g`` to ``path`` atomically; the suffix says how (:data:`GRAPH_SUFFIXES`):
    ``.graphml`` and ``.gexf`` with networkx, ``.png`` and ``.svg`` drawn by
    :func:`draw_graph` (a unit graph is drawn as points).

    Examples
    --------
    >>> import tempfile
    >>> from netsim.builder.graph import network_graph
    >>> from netsim.spec.config import load_network
    >>> g = network_graph(load_network("networks/horn_schunck.yaml"))
    >>> path = save_graph(g, Path(tempfile.mkdtemp()) / "hs.graphml")
    >>> back = nx.read_graphml(path)
    >>> back.number_of_nodes(), back.number_of_edges(), back.nodes["flow"]["function"]
    (3, 3, 'horn_schunck')
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".graphml":
        atomic.write_text(path, "\n".join(nx.generate_graphml(g)) + "\n")
    elif suffix == ".gexf":
        atomic.write_text(path, "\n".join(nx.generate_gexf(g)) + "\n")
    elif suffix in (".png", ".svg"):
        if any("population" in d for _, d in g.nodes(data=True)):  # a unit graph
            fig, ax = plt.subplots(figsize=(10, 8))
            nx.draw_networkx(g, nx.spring_layout(g, seed=0), ax=ax, node_size=20,
                             with_labels=g.number_of_nodes() <= 60, font_size=6,
                             arrowsize=5)
            ax.set_title(g.graph.get("name", ""))
            ax.set_axis_off()
        else:
            ax = draw_graph(g)
            fig = ax.figure
        try:
            atomic.save_figure(fig, path, dpi=100, bbox_inches="tight")
        finally:
            plt.close(fig)
    else:
        raise ValueError(f"expected one of {', '.join(GRAPH_SUFFIXES)}, found '{path.name}'")
    return path
