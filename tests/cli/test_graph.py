"""netsim graph and the graph part of netsim validate: populations as nodes, link families as
edges, read back with networkx; the unit graph of a small network; cycles and the populations
nothing feeds or reads."""

from __future__ import annotations

import re

import matplotlib.image as mpimg
import networkx as nx
import pytest
from conftest import ROOT, write

from netsim.builder.graph import READS_READOUTS
from netsim.spec.config import load_network

NETWORKS = sorted(p.name for p in (ROOT / "networks").glob("*.yaml"))
# Drawing a network takes seconds (matplotlib's arrows); a network that ``extends`` another
# draws the parent's picture with a few more nodes, so the PNG is checked for the roots.
ROOTS = {n for n in NETWORKS
         if not re.search(r"^extends:", (ROOT / "networks" / n).read_text(), re.M)}
_GRAPH = re.compile(r"graph: (\d+) nodes, (\d+) edges")


def _validate_counts(cli, path) -> tuple[int, int]:
    rc, out, err = cli("validate", path)
    assert rc == 0, err
    (m,) = _GRAPH.findall(out)
    return int(m[0]), int(m[1])


@pytest.mark.parametrize("network", NETWORKS)
def test_graph_of_every_shipped_network(cli, tmp_path, network):
    path = ROOT / "networks" / network
    nodes, edges = _validate_counts(cli, path)
    rc, out, err = cli("graph", path, "--out", tmp_path / "g.graphml")
    assert rc == 0, err
    g = nx.read_graphml(tmp_path / "g.graphml", force_multigraph=True)
    assert (g.number_of_nodes(), g.number_of_edges()) == (nodes, edges)
    assert out.strip().endswith(f"{nodes:,} nodes, {edges:,} edges")
    # Against the spec: every population a node, every family an edge where it acts.
    spec = load_network(path)
    assert set(g.nodes) == set(spec.populations)
    for name, p in spec.populations.items():
        assert g.nodes[name]["kind"] == p.kind
        assert g.nodes[name]["function"] == (p.unit.function if p.unit else "")
    def chain(r):  # a readout and the coarser readouts it is an offset from
        offset = spec.links[r].params.get("offset_by")
        return [r, *(chain(offset) if offset else [])]

    seen, readout_uses = set(), 0
    for a, b, key, d in g.edges(keys=True, data=True):
        if d["kind"] == "readout":
            readout_uses += 1
            r, fam = key.split(">")
            r = r.split("(")[0]
            assert a in {spec.links[c].source for c in chain(r)}
            assert b == spec.links[fam].target and d["readout"] == r
            continue
        ls = spec.links[key]
        target = spec.links[ls.target].target if ls.kind == "mask" else ls.target
        assert (a, b, d["kind"]) == (ls.source, target, ls.kind)
        assert d["relation"] == str(ls.params.get("relation") or "")
        seen.add(key)
    assert seen == {n for n, ls in spec.links.items() if ls.kind != "readout"}
    assert readout_uses == sum(len({spec.links[c].source for c in chain(r)})
                               for ls in spec.links.values() if ls.kind in READS_READOUTS
                               for r in ls.params.get("readouts") or ())
    if network not in ROOTS:
        return
    rc, out, err = cli("graph", path, "--out", tmp_path / "g.png")
    assert rc == 0, err
    assert (tmp_path / "g.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(tmp_path / "g.png")
    assert min(img.shape[:2]) > 150 and img[..., :3].std() > 0.05


def test_graph_of_a_config_carries_unit_and_link_counts(cli, tmp_path):
    config = ROOT / "configs" / "hs_square.yaml"
    rc, out, err = cli("validate", config)
    assert rc == 0, err
    units, links = (int(x.replace(",", "")) for x in
                    re.search(r"([\d,]+) units, ([\d,]+) links", out).groups())
    assert cli("graph", config, "--out", tmp_path / "g.gexf")[0] == 0
    g = nx.read_gexf(tmp_path / "g.gexf")
    assert (g.number_of_nodes(), g.number_of_edges()) == _validate_counts(cli, config)
    assert sum(int(d["units"]) for _, d in g.nodes(data=True)) == units == 3 * 64 * 64
    assert sum(int(d["links"]) for _, _, d in g.edges(data=True)) == links
    assert {d["shape"] for _, d in g.nodes(data=True)} == {"64x64"}
    rc, out, err = cli("graph", config, "--out", tmp_path / "g.svg")
    assert rc == 0, err
    text = (tmp_path / "g.svg").read_text()
    assert "<svg" in text and text.count("<path") > 3


SMALL = """
name: small
retina: [3, 4]
populations:
  x: {kind: retinotopic}
  y: {kind: retinotopic, unit: {function: threshold}, sites: {input: {function: sum}}}
  z: {kind: retinotopic, unit: {function: threshold}, sites: {input: {function: sum}}}
links:
  nb: {kind: stencil, from: x, to: y.input, offsets: [[-1, 0], [1, 0], [0, -1], [0, 1]],
       weights: [0.5, 0.5, 0.25, 0.25]}
  copy: {kind: one_to_one, from: y, to: z.input, weight: 2.0}
"""


def test_unit_graph_of_a_small_network(cli, tmp_path):
    path = write(tmp_path / "small.yaml", SMALL)
    rc, out, err = cli("graph", path, "--units", "--out", tmp_path / "u.graphml")
    assert rc == 0, err
    g = nx.read_graphml(tmp_path / "u.graphml", force_multigraph=True)
    assert g.number_of_nodes() == 3 * 12
    # 4-neighbour pairs of a 3 x 4 grid: 3 * 3 across, 2 * 4 down, each way; + 12 copies.
    assert g.number_of_edges() == 2 * (3 * 3 + 2 * 4) + 12
    assert sorted(g.predecessors("y[1,1]")) == ["x[0,1]", "x[1,0]", "x[1,2]", "x[2,1]"]
    w = {a: d["weight"] for a, _, d in g.in_edges("y[1,1]", data=True)}
    assert w == {"x[0,1]": 0.5, "x[2,1]": 0.5, "x[1,0]": 0.25, "x[1,2]": 0.25}
    (d,) = [d for _, _, d in g.in_edges("z[2,3]", data=True)]
    assert (d["family"], d["weight"], d["enabled"]) == ("copy", 2.0, True)


@pytest.mark.parametrize("argv, words", [
    (["configs/hs_square.yaml", "--units"], ["12,288 units", "at most 2,000"]),
    (["configs/hs_square.yaml", "--units", "--max-units", "12000"], ["at most 12,000"]),
    (["networks/horn_schunck.yaml", "--units"], ["retina from the input"]),
])
def test_units_refuses_large_or_unsized_networks(cli, tmp_path, argv, words):
    out = tmp_path / "u.graphml"
    rc, _, err = cli("graph", *[ROOT / a if a.endswith(".yaml") else a for a in argv],
                     "--out", out)
    assert rc == 2 and len(err.splitlines()) == 1 and "--units" in err
    assert all(w in err for w in words), err
    assert not out.exists()


def test_graph_bad_out(cli, tmp_path):
    rc, _, err = cli("graph", ROOT / "networks/foe.yaml", "--out", tmp_path / "g.txt")
    assert rc == 2 and ".graphml" in err and not (tmp_path / "g.txt").exists()
    rc, _, err = cli("graph", ROOT / "networks/foe.yaml", "--out", tmp_path / "no" / "g.png")
    assert rc == 2 and "folder does not exist" in err


def test_validate_reports_cycles_and_what_nothing_feeds_or_reads(cli, tmp_path):
    path = write(tmp_path / "loops.yaml", """
        name: loops
        retina: [2, 2]
        populations:
          x: {kind: retinotopic}
          a: {kind: retinotopic, unit: {function: threshold}, sites: {input: {}}}
          b: {kind: retinotopic, unit: {function: threshold}, sites: {input: {}}}
          c: {kind: retinotopic, unit: {function: threshold}, sites: {input: {}}}
          lonely: {kind: retinotopic, unit: {function: threshold}, sites: {input: {}}}
        links:
          xa: {kind: one_to_one, from: x, to: a.input}
          ab: {kind: one_to_one, from: a, to: b.input}
          ba: {kind: one_to_one, from: b, to: a.input}
          cc: {kind: stencil, from: c, to: c.input, offsets: [[0, 1]]}
          bc: {kind: one_to_one, from: b, to: c.input}
        """)
    rc, out, err = cli("validate", path)
    assert rc == 0, err
    assert out.rstrip().endswith("graph: 5 nodes, 5 edges; cycles: c -> c, a -> b -> a; "
                                 "nothing feeds lonely, x; nothing reads c, lonely")
