"""The rigid-motion network's unit functions: accelerations (finite differences), the clocked
and stateless accumulators (every pair counted once), frame_accumulator's validation, flow3d
records from depth and flow, and the accelerations site's field count.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ROOT

import netsim
from netsim.spec.network import network_from_data

CONFIG1 = str(ROOT / "configs" / "experiment1.yaml")


def test_accelerations_unit_matches_finite_differences():
    sim = netsim.load(CONFIG1, ["stimulus.dt=0.5", "stimulus.n_points=30",
                                "populations.members.axis.bins=30",
                                "populations.members.axis.range=[0, 29]"])
    tr = sim.stimulus
    every = sim.experiment.config["input"]["every"]
    acc = np.diff(tr.velocities, axis=0) / 0.5  # independent: plain numpy
    for k in range(5):
        sim.step(every)
        valid = sim["accel"].field("valid")[0]
        if k < 2:
            assert not valid.any()
            continue
        assert valid.all()
        got1 = np.stack([sim["accel"].field(f"a1{c}")[0] for c in "xyz"], -1)
        got2 = np.stack([sim["accel"].field(f"a2{c}")[0] for c in "xyz"], -1)
        np.testing.assert_allclose(got1, acc[k - 2], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(got2, acc[k - 1], rtol=1e-12, atol=1e-15)


def test_each_pair_is_counted_once():
    """Coarse (stateless skip) and rescaled (clocked) omega spaces take every pair once."""
    sim = netsim.load(CONFIG1)
    sim.step(sim.experiment.config["run"]["steps"])
    n, frames = sim.stimulus.n_points, sim.stimulus.n_frames
    pairs = n * (frames - 2)
    assert sim["omega"].field("potential").sum() == pytest.approx(pairs)
    assert sim["omega_fine"].field("potential").sum() == pytest.approx(pairs)
    # The nine-frame translation sums: one line per record and column per voting frame.
    h = sim["Tx_frames"].field("potential")
    assert h.sum() > 0 and np.all(h == np.round(h))


def test_frame_accumulator_phase_validated():
    data = {"name": "t", "retina": [1, 2], "populations": {
        "a": {"kind": "parameter", "axes": [{"name": "q", "range": [0, 1], "bins": 2}],
              "unit": {"function": "frame_accumulator", "every": 0}}}}
    with pytest.raises(netsim.NetsimError, match="every"):
        network_from_data(data)


def test_flow3d_unit_builds_records_from_depth_and_flow():
    """The image + depth path: a flow3d population fed by depth and flow populations."""
    from netsim.builder.builder import build
    from netsim.rigid.flow3d import flow3d_records
    from netsim.simulate import Simulator
    from netsim.stimuli.rigid import rigid_images

    seq = rigid_images(image_size=(24, 24), focal_length=24.0, rng=0)
    spec = network_from_data({"name": "f3", "retina": [24, 24], "populations": {
        "depth": {"kind": "retinotopic", "fields": ["z0", "z1"]},
        "flow": {"kind": "retinotopic", "fields": ["u", "v"]},
        "records": {"kind": "retinotopic",
                    "fields": ["x", "y", "z", "vx", "vy", "vz", "confidence"],
                    "unit": {"function": "flow3d", "focal_length": 24.0},
                    "sites": {"depth": {"function": "sum"}, "flow": {"function": "sum"}}}},
        "links": {
            "d": {"kind": "one_to_one", "from": "depth", "fields": ["z0", "z1"],
                  "to": "records.depth"},
            "f": {"kind": "one_to_one", "from": "flow", "fields": ["u", "v"],
                  "to": "records.flow"}}})
    sim = Simulator(build(spec))
    pops = sim.model.populations
    pops["depth"].state[0], pops["depth"].state[1] = seq.depth[0], seq.depth[1]
    pops["flow"].state[0], pops["flow"].state[1] = seq.flow[0, ..., 0], seq.flow[0, ..., 1]
    sim.step()
    want = flow3d_records(seq.depth[0], seq.depth[1], seq.flow[0], 24.0)
    for name in ("x", "vz", "confidence"):
        np.testing.assert_allclose(sim["records"].field(name), getattr(want, name))
    assert sim["records"].field("confidence").sum() > 50


@pytest.mark.parametrize("fields", ["[vx, vy, vz]", None])
def test_accelerations_site_takes_four_fields(cli, tmp_path, fields):
    """A link into the accelerations unit that leaves out (or cuts short) its fields is
    a one-line error at validate time, naming the link, not an IndexError at step 1."""
    from netsim.spec.config import load_network, parse_set

    text = (ROOT / "networks" / "rigid_motion.yaml").read_text()
    line = "  accel_in: {kind: one_to_one, from: records, fields: [vx, vy, vz, t], to: accel.input}"
    assert line in text
    new = line.replace("fields: [vx, vy, vz, t], ", "" if fields is None else
                       f"fields: {fields}, ")
    path = tmp_path / "net.yaml"
    path.write_text(text.replace(line, new))
    rc, out, err = cli("validate", path)
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "links.accel_in.fields" in err
    assert "site 'accel.input' of unit function 'accelerations' takes 4 fields" in err
    assert ("carries 3" if fields else "carries 1") in err
    load_network(ROOT / "networks" / "rigid_motion.yaml",
                 [(*parse_set("name=ok"), ("--set", None))])  # the shipped one is fine
