"""Users' own data as .npz files: image sequences and 3-d flow tracks round-trip, bad
archives are one-line errors naming the key, and stimulus kind npz feeds a network exactly
as the generator does.
"""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from conftest import ROOT, small_image_sequence

import netsim
from netsim.errors import NetsimError
from netsim.stimuli import (
    Tracks,
    load_image_sequence,
    load_tracks,
    save_image_sequence,
    save_tracks,
)


def test_npz_round_trip_and_atomic_save(tmp_path):
    path = tmp_path / "seq.npz"
    save_image_sequence(small_image_sequence(), path)
    save_image_sequence(small_image_sequence(), path)  # overwrite in place
    assert sorted(os.listdir(tmp_path)) == ["seq.npz"]  # no temporary left behind
    seq = load_image_sequence(path)
    np.testing.assert_array_equal(seq.frames, small_image_sequence().frames)
    np.testing.assert_array_equal(seq.flow, small_image_sequence().flow)
    np.testing.assert_array_equal(seq.depth, small_image_sequence().depth)
    assert seq.focal_length == 250.0 and seq.name == "seq"


def _write(tmp_path, **arrays):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    return path


def _error(path):
    with pytest.raises(NetsimError) as info:
        load_image_sequence(path)
    assert info.value.file == str(path)
    return info.value


def test_npz_missing_file_and_not_an_archive(tmp_path):
    assert "not found" in str(_error(tmp_path / "nope.npz"))
    text = tmp_path / "text.npz"
    text.write_text("frames")
    assert "not an .npz" in str(_error(text))
    npy = tmp_path / "a.npy"
    np.save(npy, np.zeros((2, 3, 3)))
    assert "not an .npz" in str(_error(npy))


def test_npz_missing_frames(tmp_path):
    err = _error(_write(tmp_path, depth=np.zeros((2, 3, 3))))
    assert err.key == "frames" and "'frames'" in str(err)


def test_npz_flow_shape_message(tmp_path):
    err = _error(_write(tmp_path, frames=np.zeros((2, 10, 10)), flow=np.zeros((3, 10, 10))))
    assert err.key == "flow"
    assert err.message == (
        "key 'flow' has shape (3, 10, 10) but expected (T-1, H, W, 2) = (1, 10, 10, 2)"
    )


@pytest.mark.parametrize(
    ("arrays", "key"),
    [
        ({"frames": np.zeros((10, 10))}, "frames"),
        ({"frames": np.zeros((1, 10, 10))}, "frames"),
        ({"frames": np.zeros((2, 4, 4)), "depth": np.zeros((2, 4, 5))}, "depth"),
        ({"frames": np.zeros((2, 4, 4)), "focal_length": np.ones(2)}, "focal_length"),
        ({"frames": np.zeros((2, 4, 4)), "focal_length": -1.0}, "focal_length"),
        ({"frames": np.full((2, 4, 4), np.inf)}, "frames"),
        ({"frames": np.zeros((2, 4, 4)), "depth": np.full((2, 4, 4), np.nan)}, "depth"),
        ({"frames": np.array([["a", "b"], ["c", "d"]])}, "frames"),
    ],
)
def test_npz_bad_arrays(tmp_path, arrays, key):
    err = _error(_write(tmp_path, **arrays))
    assert err.key == key and f"'{key}'" in str(err)


def test_npz_unknown_key_lists_allowed(tmp_path):
    err = _error(_write(tmp_path, frames=np.zeros((2, 3, 3)), dpeth=np.zeros((2, 3, 3))))
    assert err.key == "dpeth"
    assert "did you mean 'depth'" in err.message
    for allowed in ("frames", "flow", "depth", "focal_length"):
        assert allowed in err.message


def test_tracks_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    tracks = Tracks(rng.normal(size=(4, 6, 3)), rng.normal(size=(4, 6, 3)), [0, 0, 1, 1, 2, -1])
    path = tmp_path / "tracks.npz"
    save_tracks(tracks, path)
    back = load_tracks(path)
    np.testing.assert_array_equal(back.positions, tracks.positions)
    np.testing.assert_array_equal(back.velocities, tracks.velocities)
    assert back.labels.tolist() == [0, 0, 1, 1, 2, -1] and back.labels.dtype == np.int64
    save_tracks(Tracks(tracks.positions, tracks.velocities), path)
    assert load_tracks(path).labels is None


@pytest.mark.parametrize(
    ("arrays", "key"),
    [
        ({"velocities": np.zeros((2, 3, 3))}, "positions"),
        ({"positions": np.zeros((2, 3, 3)), "velocities": np.zeros((2, 4, 3))}, "velocities"),
        ({"positions": np.zeros((2, 3, 2)), "velocities": np.zeros((2, 3, 2))}, "positions"),
        (
            {
                "positions": np.zeros((2, 3, 3)),
                "velocities": np.zeros((2, 3, 3)),
                "labels": np.zeros(3),
            },
            "labels",
        ),
        (
            {
                "positions": np.zeros((2, 3, 3)),
                "velocities": np.zeros((2, 3, 3)),
                "labels": np.zeros(4, dtype=int),
            },
            "labels",
        ),
        (
            {
                "positions": np.zeros((2, 3, 3)),
                "velocities": np.zeros((2, 3, 3)),
                "labels": np.array([0, -2, 1]),
            },
            "labels",
        ),
        ({"positions": np.full((2, 3, 3), np.nan), "velocities": np.zeros((2, 3, 3))}, "positions"),
        (
            {
                "positions": np.zeros((2, 3, 3)),
                "velocities": np.zeros((2, 3, 3)),
                "label": np.zeros(3, dtype=int),
            },
            "label",
        ),
    ],
)
def test_tracks_errors(tmp_path, arrays, key):
    path = tmp_path / "t.npz"
    np.savez(path, **arrays)
    with pytest.raises(NetsimError) as info:
        load_tracks(path)
    assert info.value.key == key and info.value.file == str(path)
    assert f"'{key}'" in str(info.value)


def test_tracks_npz_feed_the_network_as_the_generator_does(tmp_path):
    """`stimulus: {kind: npz}` with a tracks archive (positions, velocities, labels) runs a
    rigid-motion config: the network sees exactly the records of the generator it came
    from, so every population ends in the same state."""
    from netsim.stimuli import load_npz, save_tracks

    config = ROOT / "configs" / "experiment1.yaml"
    made = netsim.load(config)
    path = tmp_path / "tracks.npz"
    save_tracks(made.stimulus, path)
    assert type(load_npz(path)).__name__ == "Tracks"
    loaded = netsim.load(config, [f"stimulus={{kind: npz, path: {path}}}"])
    np.testing.assert_array_equal(loaded.stimulus.positions, made.stimulus.positions)
    steps = int(made.experiment.config["run"]["steps"])
    made.step(steps)
    loaded.step(steps)
    for name, pop in made.model.populations.items():
        np.testing.assert_array_equal(loaded.model.populations[name].state, pop.state,
                                      err_msg=name)
    assert made.model.populations["omega"].state.max() > 0


def test_npz_kind_errors(tmp_path, cli):
    """One line naming the file for archives netsim cannot take as either kind."""
    import zipfile

    from netsim.stimuli import load_npz

    np.savez(tmp_path / "mixed.npz", frames=np.zeros((2, 4, 5)),
             positions=np.zeros((3, 2, 3)), velocities=np.zeros((3, 2, 3)))
    np.savez(tmp_path / "empty.npz")
    np.savez(tmp_path / "labels.npz", labels=np.zeros(2))
    with zipfile.ZipFile(tmp_path / "corrupt.npz", "w") as z:
        z.writestr("positions.npy", b"not an array")
        z.writestr("velocities.npy", b"nor this")
    cases = {"mixed": "mixes keys of 3-d flow tracks (positions, velocities) and of an "
                      "image sequence (frames)",
             "empty": "holds no arrays", "labels": "missing required key 'positions'",
             "corrupt": "key 'positions' is not a numpy array"}
    for name, message in cases.items():
        with pytest.raises(NetsimError, match=re.escape(message)) as exc:
            load_npz(tmp_path / f"{name}.npz")
        assert exc.value.file == str(tmp_path / f"{name}.npz")
    rc, out, err = cli("run", ROOT / "configs" / "experiment1.yaml", "--set",
                       f"stimulus={{kind: npz, path: {tmp_path / 'corrupt.npz'}}}",
                       "--out", tmp_path / "run")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "corrupt.npz" in err
    assert not (tmp_path / "run").exists()
