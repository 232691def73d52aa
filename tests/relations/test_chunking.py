"""A constraint family's ``chunk`` bounds memory; it must not change the votes.

The family calls its relation once per chunk of voting sources.  Relations whose votes for
one source depend on the others (the velocity-difference pairs, the membership test's
tolerance scale, the dense theta sampling of ``line_through_point``) read those through
``Sources.everyone``; here each is run with the default chunk and with chunks small enough
to split the sources many times, and the accumulators must be equal (all these votes have
whole-number weights, so the sums are exact).  ``incoming`` (what ``netsim inspect``
lists) asks the relation about one source at a time and must add up to the same votes.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT
from skimage import data, feature

from netsim.builder.builder import build
from netsim.experiment import load
from netsim.spec.config import load_network, parse_set

CONFIG1 = ROOT / "configs" / "experiment1.yaml"
MEMBERS = ["stimulus.noise_ratio=1.0", "populations.members.axis.bins=400",
           "populations.members.axis.range=[0, 399]", "links.member_votes.params.tolerance=1.0"]


def _line_model(chunk: int, kernels: str):
    sets = ["links.edge_votes.params.sampling=dense", f"links.edge_votes.chunk={chunk}"]
    spec = load_network(ROOT / "networks" / "line_hough.yaml",
                        [(*parse_set(s), ("--set", None)) for s in sets])
    model = build(spec, kernels=kernels)
    model.populations["edges"].state[0] = feature.canny(
        data.camera()[::4, ::4].astype(float), sigma=2)
    return model


@pytest.mark.parametrize("kernels", ["numpy", "auto"])
def test_dense_line_sampling_does_not_depend_on_the_chunk(kernels):
    big, small = (_line_model(c, kernels).links["edge_votes"] for c in (10**6, 2000))
    src = small.sources()
    assert src.n * small.n_links // small.source.size > 10 * small.chunk  # many chunks
    a, b = big.votes(), small.votes()
    assert a.sum() > 0 and big.last_votes == small.last_votes
    np.testing.assert_array_equal(a, b)


def test_membership_scale_does_not_depend_on_the_chunk():
    sims = [load(CONFIG1, MEMBERS), load(CONFIG1, [*MEMBERS, "links.member_votes.chunk=20"])]
    for s in sims:
        s.step(int(s.experiment.config["run"]["steps"]))
    a, b = (s.model.populations["members"].state for s in sims)
    n_members = int((a[0] > 0).sum())
    assert 200 <= n_members < 400  # the body found, not every noise vector
    np.testing.assert_array_equal(a, b)


def test_inspect_adds_up_to_the_votes():
    """The incoming links of a member unit are the record that voted for it."""
    sim = load(CONFIG1, MEMBERS)
    sim.step(int(sim.experiment.config["run"]["steps"]))
    fam = sim.model.links["member_votes"]
    votes = fam.votes()
    voted = np.flatnonzero(votes)
    assert voted.size > 100
    for k in voted[:: max(1, voted.size // 10)]:
        incoming = fam.incoming((int(k),))
        assert sum(link.weight for link in incoming) == votes[k], k


def test_advanced_origin_translation_does_not_depend_on_the_chunk():
    """The nine-frame (|Omega|, v_Tk) spaces advance the origin by (4.2) from an estimate
    whose |Omega| is weighted over the records and whose time is theirs: all voting
    records, not the chunk's."""
    small = [f"links.T{k}_frames_votes.chunk=3000" for k in "xyz"]
    sims = [load(CONFIG1, MEMBERS), load(CONFIG1, [*MEMBERS, *small])]
    for s in sims:
        s.step(int(s.experiment.config["run"]["steps"]))
    fam = sims[1].model.links["Tx_frames_votes"]
    assert fam.sources().n * fam.n_links // fam.source.size > 10 * fam.chunk
    for k in "xyz":
        a, b = (s.model.populations[f"T{k}_frames"].state for s in sims)
        assert a.max() > 0
        np.testing.assert_array_equal(a, b, err_msg=f"T{k}_frames")


@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_spin_pairs_lever_floor_does_not_depend_on_the_chunk(noise):
    """The spin relation drops pairs whose lever is below ``min_lever`` of the RMS lever:
    the RMS over every record's pair, not the chunk's (with and without band votes)."""
    sets = [*MEMBERS, f"measurement={{velocity_noise: {noise}}}"]
    floor = "links.spin_votes.params.min_lever=0.5"  # enough pairs dropped to matter
    sims = [load(CONFIG1, [*sets, floor, "links.spin_votes.chunk=40"]),
            load(CONFIG1, [*sets, floor])]
    for s in sims:
        s.step(int(s.experiment.config["run"]["steps"]))
    fam = sims[0].model.links["spin_votes"]
    assert fam.sources().n > 10 * fam.chunk // int(fam.params["pairs"])  # many chunks
    a, b = (s.model.populations["spin"].state for s in sims)
    assert a.max() > 0
    np.testing.assert_array_equal(a, b)
