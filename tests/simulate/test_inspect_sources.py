"""What drives a parameter unit, named: ``sim.inspect`` lists each voting source's values
with their names (issue 12: "the source values that drive it")."""

import numpy as np
import pytest

import netsim


@pytest.fixture(scope="module")
def foe_sim():
    sim = netsim.load("configs/foe_points.yaml")
    sim.step(5)
    return sim


def test_parameter_source_reports_its_position_and_weight(foe_sim):
    # foe_votes reads line_peaks' position (r, theta) and weighs by its output: the report
    # must give those numbers for each voting line, equal to the source's own state.
    foe = foe_sim.model.populations["foe"]
    out = foe.state[foe.index["output"]]
    unit = np.unravel_index(int(np.argmax(out)), out.shape)
    report = foe_sim.inspect("foe", unit)
    lines = foe_sim.model.populations["line_peaks"]
    centres = lines.axis_centres()
    votes = [link for link in report.links if link.family == "foe_votes"]
    assert votes, "the FOE winner has voting lines"
    for link in votes:
        assert link.source_labels == ("r", "theta", "output")
        r, theta, w = link.source_output
        i, j = link.source_index
        assert r == pytest.approx(centres[0][i]) and theta == pytest.approx(centres[1][j])
        assert w == pytest.approx(float(lines.state[(lines.index["output"], i, j)]))
    # The votes these lines cast add up to the unit's site value.
    assert sum(link.weight for link in votes) == pytest.approx(report.sites["votes"][0],
                                                              rel=1e-5)
    assert "source=(r=" in str(report)


def test_field_source_reports_the_fields_it_reads(foe_sim):
    # lines_votes (flow -> (r, theta)) reads fields of a retinotopic source: named by field.
    lines = foe_sim.model.populations["lines"]
    out = lines.state[lines.index["output"]] if "output" in lines.index else lines.state[0]
    unit = np.unravel_index(int(np.argmax(out)), out.shape)
    report = foe_sim.inspect("lines", unit)
    flow = foe_sim.model.populations["flow"]
    assert report.links
    for link in report.links:
        fam = foe_sim.model.links[link.family]
        assert link.source_labels[:len(fam.read_fields)] == tuple(fam.read_fields)
        want = [float(flow.state[(flow.index[f],) + link.source_index])
                for f in fam.read_fields]
        assert list(link.source_output[:len(want)]) == pytest.approx(want)
