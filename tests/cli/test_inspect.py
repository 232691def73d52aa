"""netsim inspect: a unit's fields, sites and incoming links (weights, enabled bits, source
values) against the checkpoint, and malformed unit names as one-line errors.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import load_npz

_LINK = re.compile(r"^    (\w+) -> (\w+): from (\w+)\[([\d, ]+)\] weight=(\S+) enabled=([01]) "
                   r"source=\((.*)\)$")


@pytest.mark.parametrize("unit", [(0, 0), (7, 11)])
def test_inspect_lists_incoming_links(cli, finished_run, unit):
    rc, out, err = cli("inspect", finished_run, "--unit", f"flow[{unit[0]},{unit[1]}]")
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0] == f"flow[{unit[0]}, {unit[1]}] after step 50"
    links = [m for m in map(_LINK.match, lines) if m]
    ck = load_npz(finished_run / "checkpoint.npz")
    flow, enabled = ck["state/flow"], ck["enabled/avg"]
    offsets = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]
    weights = [1 / 6] * 4 + [1 / 12] * 4
    want = []
    for k, ((dr, dc), w) in enumerate(zip(offsets, weights)):
        r, c = unit[0] + dr, unit[1] + dc
        if 0 <= r < flow.shape[1] and 0 <= c < flow.shape[2]:
            want.append(("avg", (r, c), w, int(enabled[k, unit[0], unit[1]]),
                         (flow[0, r, c], flow[1, r, c])))
    got = [(m[1], tuple(int(i) for i in m[4].split(",")), float(m[5]), int(m[6]),
            tuple(float(x) for x in m[7].split(","))) for m in links if m[1] == "avg"]
    assert len(got) == len(want) == (3 if unit == (0, 0) else 8)
    for g, w in zip(got, want):
        assert g[:2] == w[:2] and g[3] == w[3]
        assert g[2] == pytest.approx(w[2], rel=1e-5)
        assert g[4] == pytest.approx(w[4], rel=1e-5, abs=1e-9)
    assert f"incoming links ({len(want) + 1}):" in out  # + the grad_in link
    assert any(m[1] == "grad_in" and m[3] == "gradient" for m in links)


def test_inspect_shows_cut_links(cli, finished_run):
    """Some link of the finished run is cut by the mask, and inspect says so."""
    ck = load_npz(finished_run / "checkpoint.npz")
    k, r, c = (int(i) for i in np.argwhere(~ck["enabled/avg"][:, 1:-1, 1:-1])[0])
    rc, out, err = cli("inspect", finished_run, "--unit", f"flow[{r + 1},{c + 1}]")
    assert rc == 0
    assert sum(" enabled=0 " in line for line in out.splitlines()) == int(
        (~ck["enabled/avg"][:, r + 1, c + 1]).sum()) >= 1


@pytest.mark.parametrize(("unit", "text"), [
    ("flow[99,0]", "outside population 'flow'"),
    ("flwo[0,0]", "did you mean 'flow'?"),
    ("flow(0,0)", "expected POP[i,j]"),
])
def test_inspect_bad_unit(cli, finished_run, unit, text):
    rc, out, err = cli("inspect", finished_run, "--unit", unit)
    assert rc == 2 and len(err.splitlines()) == 1 and text in err


@pytest.mark.parametrize("unit", ["flow[1-2]", "flow[1 2]", "flow[,]", "flow[1,,2]"])
def test_inspect_malformed_index_is_a_user_error(cli, hs_run, unit):
    rc, out, err = cli("inspect", hs_run, "--unit", unit)
    assert rc == 2 and len(err.splitlines()) == 1 and "expected POP[i,j]" in err


def test_inspect_index_with_spaces_and_trailing_comma(cli, hs_run):
    rc, out, err = cli("inspect", hs_run, "--unit", " flow[ 3 , 4 , ] ")
    assert rc == 0, err
    assert out.splitlines()[0] == "flow[3, 4] after step 3"
