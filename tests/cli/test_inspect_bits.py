"""``netsim inspect`` shows both kinds of enabled bit: per link (stencil) and per source
(constraint), for a finished run whose masks cleared some of each."""

from __future__ import annotations

import re

import numpy as np
from conftest import write

from netsim.simulate.checkpoint import load as load_npz

NETWORK = """
name: two_kinds
retina: [12, 14]
populations:
  edges: {kind: retinotopic, fields: [edge, mark]}   # frames 0 and 1 of the stimulus
  y:
    kind: retinotopic
    fields: [output]
    unit: {function: test_copy}
    sites: {input: {function: mean}}
  lines:
    kind: parameter
    axes:
      - {name: r, range: [-19, 19], bins: 39}
      - {name: theta, range: [-1.5707963267948966, 1.5184364492350666], bins: 60}
    unit: {function: accumulator, normalise: false, mode: replace}
    sites: {votes: {function: sum}}
links:
  avg: {kind: stencil, from: edges, fields: [edge], to: y.input,
        offsets: [[0, 1], [1, 0], [0, -1], [-1, 0]]}
  cut: {kind: mask, from: edges, field: mark, to: avg}
  votes:
    kind: constraint
    from: edges
    to: lines.votes
    relation: line_through_point
    weight: edge
    params: {sampling: bins}
  quiet: {kind: mask, from: edges, field: mark, to: votes, invert: true}
"""

CONFIG = """
network: two_kinds.yaml
stimulus: {kind: npz, path: frames.npz}
input: {population: edges, fields: [edge, mark]}
run: {steps: 3, progress: false}
"""

_LINK = re.compile(r"^    (\w+) -> (\w+): from (\w+)\[([\d, ]+)\] weight=(\S+) enabled=([01]) ")


def test_inspect_prints_link_and_source_bits(cli, tmp_path):
    from netsim.stimuli import ImageSequence, save_image_sequence

    write(tmp_path / "two_kinds.yaml", NETWORK)
    cfg = write(tmp_path / "c.yaml", CONFIG)
    rng = np.random.default_rng(4)
    edges = (rng.random((12, 14)) < 0.3).astype(float)
    marks = np.zeros((12, 14))
    marks[:, :6] = 1.0
    save_image_sequence(ImageSequence(np.stack([edges, marks])), tmp_path / "frames.npz")
    d = tmp_path / "run"
    rc, _, err = cli("run", cfg, "--out", d)
    assert rc == 0, err
    ck = load_npz(d / "checkpoint.npz")
    assert ck["enabled/votes"].tolist() == (marks < 0.5).tolist()  # per source, inverted
    m = marks >= 0.5
    for k, (dr, dc) in enumerate([(0, 1), (1, 0), (0, -1), (-1, 0)]):  # rule same
        for r, c in np.ndindex(m.shape):
            if 0 <= r + dr < 12 and 0 <= c + dc < 14:
                assert ck["enabled/avg"][k, r, c] == (m[r, c] == m[r + dr, c + dc])
    # A unit of y beside the cut: its link to column 6 is off.
    rc, out, err = cli("inspect", d, "--unit", "y[3,5]")
    assert rc == 0, err
    links = {(m[1], m[4]): int(m[6]) for m in map(_LINK.match, out.splitlines()) if m}
    assert links[("avg", "3, 6")] == 0 and links[("avg", "3, 4")] == 1
    assert "enabled bits: per link for avg" in out
    # A masked edge pixel says it is off as a source of the votes; an unmasked one, on.
    on_r, on_c = np.argwhere((edges > 0) & (marks < 0.5))[0]
    off_r, off_c = np.argwhere((edges > 0) & (marks >= 0.5))[0]
    for (r, c), bit in (((on_r, on_c), 1), ((off_r, off_c), 0)):
        rc, out, err = cli("inspect", d, "--unit", f"edges[{r},{c}]")
        assert f"masked families it feeds (its bit per source): votes enabled={bit}" in out
    # A line through a masked pixel lists it with enabled=0, beside the enabled voters.
    from netsim.cli.looking import open_target

    sim = open_target(str(d))
    fam = sim.model.links["votes"]
    every = fam.sources(ignore_mask=True)
    on_votes, all_votes = fam.votes(), fam.votes(every)
    unit = np.unravel_index(int(np.argmax((all_votes - on_votes) * (on_votes > 0))),
                            on_votes.shape)
    rc, out, err = cli("inspect", d, "--unit", f"lines[{unit[0]},{unit[1]}]")
    bits = [int(m[6]) for m in map(_LINK.match, out.splitlines()) if m and m[1] == "votes"]
    assert bits.count(1) == on_votes[unit] and bits.count(0) == all_votes[unit] - on_votes[unit]
    assert bits.count(0) > 0 and "enabled bits: per source for votes" in out
