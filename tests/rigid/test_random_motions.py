"""The shipped rigid-motion networks on random rigid motions they were not made for (issue 11).

A generator independent of netsim.stimuli: a ball of 200 points (radius 1) whose motion is
drawn with |Omega| log-uniform in [0.005, 0.5] rad/frame, translation speeds log-uniform
over two decades ([0.005, 0.5] units/frame), body centres 2 to 50 units away in front of
the viewer, "spin" (the axis through the body's centre) or "orbit" (through a pivot up to 5
radii away) kinds, and 1:1 or 3:1 random noise vectors (uniform in the body's positions,
Gaussian velocities of the body's RMS speed), nine frames.  Each motion goes through
``netsim run experiment2`` with its tracks as the stimulus and no other ``--set`` (the
spaces are sized from the records).  Targets (issue 11): omega within 0.1 deg, |Omega|
within 0.5 %, v_T (the velocity the network found at the origin it voted about, the records'
centroid) within 0.5 % of the RMS point speed, precision and recall >= 0.99, in at least 38
of 40.  The motions and the noise come from separate seeded generators, so the same motions
can be scored with velocity noise added (bench/rigid_random.py, docs/rigid-body.md).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

N_POINTS, N_FRAMES, SEED = 200, 9, 2026
TARGETS = {"omega_deg": 0.1, "magnitude_rel": 0.005, "v_rel": 0.005, "precision": 0.99,
           "recall": 0.99}


def motion(k: int, seed: int = SEED) -> dict:
    """Motion ``k``: Omega (rad/frame), the pivot's velocity v, the body centre, the pivot
    (a point of the axis, moving with v), the kind and the noise ratio."""
    rng = np.random.default_rng([seed, k])
    mag = float(np.exp(rng.uniform(np.log(0.005), np.log(0.5))))
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    speed = float(np.exp(rng.uniform(np.log(0.005), np.log(0.5))))
    direction = rng.normal(size=3)
    dist = float(np.exp(rng.uniform(np.log(2.0), np.log(50.0))))
    d = rng.normal(size=3)
    d[2] = -abs(d[2]) - 1.0  # in front of the viewer
    centre = dist * d / np.linalg.norm(d)
    kind = "spin" if k % 2 == 0 else "orbit"
    pivot = centre.copy()
    if kind == "orbit":
        off = np.cross(axis, rng.normal(size=3))
        pivot = centre + rng.uniform(1, 5) * off / np.linalg.norm(off)
    return {"Omega": mag * axis, "v": speed * direction / np.linalg.norm(direction),
            "centre": centre, "pivot": pivot, "kind": kind,
            "ratio": 1.0 if k % 4 < 2 else 3.0}


def tracks(m: dict, k: int, velocity_noise: float = 0.0, ratio: float | None = None,
           seed: int = SEED) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(positions (T, N, 3), velocities, labels (N,), RMS body speed)`` of motion ``m``:
    the body's points, then the noise vectors (label -1); ``velocity_noise`` adds Gaussian
    noise of that fraction of the RMS speed to each component of the body's velocities."""
    rng = np.random.default_rng([seed, k, 1])
    ball = rng.normal(size=(N_POINTS, 3))
    ball /= np.linalg.norm(ball, axis=1, keepdims=True)
    x0 = m["centre"] + ball
    pos, vel = [], []
    for t in range(N_FRAMES):
        p_t = m["pivot"] + m["v"] * t
        x = p_t + Rotation.from_rotvec(m["Omega"] * t).apply(x0 - m["pivot"])
        pos.append(x)
        vel.append(m["v"] + np.cross(m["Omega"], x - p_t))
    pos, vel = np.array(pos), np.array(vel)
    rms = float(np.sqrt((vel ** 2).sum(-1).mean()))
    if velocity_noise:
        vel = vel + np.random.default_rng([seed, k, 2]).normal(
            scale=velocity_noise * rms, size=vel.shape)
    n_noise = int(round((m["ratio"] if ratio is None else ratio) * N_POINTS))
    lo, hi = pos.min((0, 1)), pos.max((0, 1))
    nx = rng.uniform(lo, hi, (N_FRAMES, n_noise, 3))
    nv = rng.normal(scale=rms / np.sqrt(3), size=(N_FRAMES, n_noise, 3))
    labels = np.r_[np.zeros(N_POINTS, int), -np.ones(n_noise, int)]
    return np.concatenate([pos, nx], 1), np.concatenate([vel, nv], 1), labels, rms


def true_velocity(m: dict, x: np.ndarray, t: float) -> np.ndarray:
    """The body's velocity field at the point ``x`` at frame ``t``."""
    return m["v"] + np.cross(m["Omega"], np.asarray(x) - (m["pivot"] + m["v"] * t))


def score(result: dict, m: dict, rms: float) -> dict:
    """Errors of a run's ``result.json`` against motion ``m`` (NaN where nothing found)."""
    rigid = result["estimate"]["rigid"]
    row = {"omega_deg": np.nan, "magnitude_rel": np.nan, "v_rel": np.nan,
           "v_xb_rel": np.nan, "warned": [w["kind"] for w in result["warnings"]]}
    pr = result["errors"].get("rigid", {})
    row["precision"] = pr.get("precision", np.nan)
    row["recall"] = pr.get("recall", np.nan)
    if rigid.get("found") != "motion":
        return row
    W = m["Omega"]
    mag = float(np.linalg.norm(W))
    w = np.asarray(rigid["omega"])
    row["omega_deg"] = float(np.degrees(np.arccos(np.clip(w @ W / mag, -1.0, 1.0))))
    row["magnitude_rel"] = float(rigid["magnitude"] / mag - 1.0)
    t = N_FRAMES - 1
    row["v_rel"] = float(np.linalg.norm(np.asarray(rigid["v_origin"])
                                        - true_velocity(m, rigid["origin"], t)) / rms)
    row["v_xb_rel"] = float(np.linalg.norm(np.asarray(rigid["v_b"])
                                           - true_velocity(m, rigid["x_b"], t)) / rms)
    return row


def good(row: dict, targets: dict = TARGETS) -> bool:
    """Whether a scored run meets every target."""
    return bool(row["omega_deg"] <= targets["omega_deg"]
                and abs(row["magnitude_rel"]) <= targets["magnitude_rel"]
                and row["v_rel"] <= targets["v_rel"]
                and row["precision"] >= targets["precision"]
                and row["recall"] >= targets["recall"])


def run_motion(cli, folder, k: int, network: str = "rigid_motion",
               velocity_noise: float = 0.0, ratio: float | None = None,
               extra: tuple[str, ...] = ()) -> dict:
    """Motion ``k`` through ``netsim run experiment2`` (its tracks as the stimulus, the
    network by its shipped name); the scored row."""
    m = motion(k)
    P, V, labels, rms = tracks(m, k, velocity_noise, ratio)
    folder.mkdir(parents=True, exist_ok=True)
    npz = folder / f"m{k}.npz"
    np.savez(npz, positions=P, velocities=V, labels=labels)
    out = folder / f"run_{network}_{k}"
    sets = [f"stimulus={{kind: npz, path: {npz}}}"]
    if network != "rigid_motion":
        sets.append(f"network={network}")
    argv = ["run", "experiment2", "--out", out, "--no-progress"]
    for s in [*sets, *extra]:
        argv += ["--set", s]
    rc, _, err = cli(*argv)
    assert rc == 0, err
    row = score(json.loads((out / "result.json").read_text()), m, rms)
    row.update(k=k, kind=m["kind"], ratio=m["ratio"] if ratio is None else ratio,
               magnitude=float(np.linalg.norm(m["Omega"])), speed=float(np.linalg.norm(m["v"])),
               distance=float(np.linalg.norm(m["centre"])), rms=rms)
    return row


def test_generator_is_rigid_and_independent_of_the_noise():
    m = motion(3)
    P, V, labels, rms = tracks(m, 3)
    body = labels == 0
    for t in (0, 4, 8):  # the body's velocities are the rigid field (2.5) at every frame
        np.testing.assert_allclose(V[t, body], true_velocity(m, P[t, body], t), atol=1e-12)
    # rigid: pairwise distances of the body's points stay the same
    d0 = np.linalg.norm(P[0, body][:, None] - P[0, body][None], axis=-1)
    d8 = np.linalg.norm(P[8, body][:, None] - P[8, body][None], axis=-1)
    np.testing.assert_allclose(d0, d8, atol=1e-9)
    assert body.sum() == N_POINTS and (~body).sum() == 3 * N_POINTS  # motion 3 is 3:1
    P2, V2, _, _ = tracks(m, 3, velocity_noise=0.01)
    np.testing.assert_array_equal(P, P2)  # same motion and positions with noise added
    noise = (V2 - V)[:, body]
    assert noise.std() == pytest.approx(0.01 * rms, rel=0.05)
    mags = [np.linalg.norm(motion(k)["Omega"]) for k in range(40)]
    assert min(mags) < 0.01 and max(mags) > 0.3  # the range is covered


# A fast subset: small and large |Omega|, a fast translation, spin and orbit, 1:1 and 3:1.
FAST = [0, 5, 14, 33]


@pytest.mark.parametrize("k", FAST)
def test_random_motion_meets_the_targets(cli, tmp_path, k):
    row = run_motion(cli, tmp_path, k)
    assert good(row), row


@pytest.mark.slow
def test_forty_random_motions(cli, tmp_path):
    rows = [run_motion(cli, tmp_path, k) for k in range(40)]
    passed = [r["k"] for r in rows if good(r)]
    assert len(passed) >= 38, [r for r in rows if not good(r)]


@pytest.mark.slow
@pytest.mark.parametrize("network", ["rigid_motion_great_circle",
                                     "rigid_motion_velocity_pairs"])
def test_forty_random_motions_variants(cli, tmp_path, network):
    """The axis variants on the same motions: docs/rigid-body.md gives their misses."""
    rows = [run_motion(cli, tmp_path, k, network) for k in range(40)]
    passed = [r["k"] for r in rows if good(r)]
    assert len(passed) >= 37, [r for r in rows if not good(r)]


NOISY = {"omega_deg": 1.0, "magnitude_rel": 0.02, "v_rel": 0.02, "precision": 0.95,
         "recall": 0.9}
#: The noise declared with the one setting: every link whose votes carry it takes it, and
#: the velocity-pairs network's rescaled omega space is masked by the previous frame's
#: members (tests/rigid/test_declared_noise.py: the same as setting the five by hand).
DECLARED = ("measurement.velocity_noise=0.01",)


@pytest.mark.slow
def test_forty_random_motions_with_one_percent_velocity_noise(cli, tmp_path):
    """The same motions with 1 % Gaussian velocity noise and 1:1 noise vectors, the noise
    declared to the velocity-pairs network (band votes on the axis, spin and members; the
    pair method differences twice and does not survive it): omega 1 deg, |Omega| 2 %,
    v_T 2 %, recall 0.9, precision 0.95 in at least 36 of 40 (docs/rigid-body.md:
    38 of 40 measured)."""
    rows = [run_motion(cli, tmp_path, k, "rigid_motion_velocity_pairs", velocity_noise=0.01,
                       ratio=1.0, extra=DECLARED) for k in range(40)]
    passed = [r["k"] for r in rows if good(r, NOISY)]
    assert len(passed) >= 36, [r for r in rows if not good(r, NOISY)]


@pytest.mark.slow
@pytest.mark.parametrize("k", [13, 21])
def test_noisy_axis_needs_the_masked_fixed_centre_rescaled_space(cli, tmp_path, k):
    """Motions whose axis the bands alone put about a degree off (the body-noise pairs'
    background, a coarse centre hopping between frames): with the rescaled space voted by
    the previous frame's members around a latched centre, within 1 deg (0.35 and 0.48
    measured); with the latch and the gate cut out (omega_star read from the live coarse
    space, every record voting) more than twice as far (0.86 and over 1 deg measured;
    docs/rigid-body.md)."""
    good_row = run_motion(cli, tmp_path / "net", k, "rigid_motion_velocity_pairs",
                          velocity_noise=0.01, ratio=1.0, extra=DECLARED)
    assert good(good_row, NOISY), good_row
    cut = run_motion(cli, tmp_path / "cut", k, "rigid_motion_velocity_pairs",
                     velocity_noise=0.01, ratio=1.0,
                     extra=(*DECLARED, "links.omega_star.from=omega",
                            "links.omega_fine_votes.weight=1.0"))
    assert cut["omega_deg"] > 2.0 * good_row["omega_deg"], (cut, good_row)


@pytest.mark.slow
def test_declared_noise_keeps_the_noisy_body_in_recursive_filtering(cli, tmp_path):
    """Motion 0 with 1 % velocity noise: with the paper's exact tolerance recursive
    filtering drops most of the body (recall 0.085 measured); with the noise declared
    (band votes for |Omega|, a 3.4 sigma tolerance) every noisy target is met."""
    exact = run_motion(cli, tmp_path / "exact", 0, "rigid_motion_velocity_pairs",
                       velocity_noise=0.01, ratio=1.0)
    banded = run_motion(cli, tmp_path / "band", 0, "rigid_motion_velocity_pairs",
                        velocity_noise=0.01, ratio=1.0, extra=DECLARED)
    assert exact["recall"] < 0.5 and banded["recall"] >= 0.9, (exact, banded)
    assert good(banded, NOISY), banded
