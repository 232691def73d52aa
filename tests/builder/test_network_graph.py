"""The graph of a built model (Model.graph, network_graph, unit_graph) where masks cut links:
the masked family is marked, the mask is an edge to the target of the family it cuts, and the
unit graph's enabled bits are the family's."""

from __future__ import annotations

import numpy as np
from conftest import make_sim, mask_net, set_field

from netsim.builder.graph import graph_report, unit_graph


def test_masks_in_the_population_and_unit_graphs(tmp_path):
    sim = make_sim(tmp_path, mask_net("same"))
    marked = np.zeros((6, 7))
    marked[:, :3] = 1.0
    set_field(sim, "x", "output", np.arange(42.0).reshape(6, 7))
    set_field(sim, "marks", "output", marked)
    sim.step(2)  # the mask computes its bits from the state of step 1
    g = sim.model.graph()
    edges = {k: (a, b, d) for a, b, k, d in g.edges(keys=True, data=True)}
    assert set(edges) == {"avg", "cut"}
    assert edges["avg"][:2] == ("x", "y") and edges["avg"][2]["masked"] is True
    assert edges["avg"][2]["links"] == sim.model.links["avg"].n_links
    assert edges["cut"][:2] == ("marks", "y") and edges["cut"][2]["masks"] == "avg"
    assert graph_report(g)["unfed"] == ["marks", "x"]
    family = sim.model.links["avg"]
    u = unit_graph(sim.model)
    assert u.number_of_nodes() == 3 * 42
    assert u.number_of_edges() == int(family.exists.sum())
    cut = [(a, b) for a, b, d in u.edges(data=True) if not d["enabled"]]
    assert len(cut) == int((family.exists & ~family.enabled).sum()) > 0
    # Across the marked boundary (column 2 | column 3) every link is cut, both ways.
    assert ("x[0,3]", "y[0,2]") in cut and ("x[0,2]", "y[0,3]") in cut
    assert ("x[0,1]", "y[0,2]") not in cut
