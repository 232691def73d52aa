"""The shipped rigid-motion networks on random rigid motions they were not made for (issue 11).

The 40 motions of tests/rigid/test_random_motions.py (its generator, independent of
netsim.stimuli: |Omega| log-uniform in [0.005, 0.5] rad/frame, translation speeds in
[0.005, 0.5], bodies 2-50 units away, spin and orbit kinds, 1:1 and 3:1 noise vectors), each
through ``netsim run experiment2`` with the tracks as its stimulus and no other ``--set``
(``--network`` picks a shipped variant by name).  The table gives the errors against the
issue's targets (omega 0.1 deg, |Omega| 0.5 %, v_T 0.5 % of the RMS speed at the origin the
network voted about, precision and recall 0.99; with ``--velocity-noise`` 1 deg, 2 %, 2 %,
recall 0.9, precision 0.95) and whether the run warned.  ``--baselines`` adds least squares
and RANSAC of (4.6) (netsim.rigid.baselines) on the last frame of the same data, about the
records' centroid: RANSAC's threshold max(0.01 RMS, 3.5 sigma) is an oracle's.

    python bench/rigid_random.py [--network rigid_motion] [--motions 40]
                                 [--velocity-noise 0.0] [--ratio 1] [--declare-noise]
                                 [--baselines]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # this checkout's netsim, not an installed one
sys.path.insert(0, str(ROOT / "tests" / "rigid"))
from test_random_motions import (  # noqa: E402  (the generator lives with its test)
    N_FRAMES,
    TARGETS,
    good,
    motion,
    score,
    tracks,
    true_velocity,
)

#: The links whose votes carry a declared velocity noise (docs/rigid-body.md), per network:
#: the velocity-pairs network's axis votes carry it too (bands around their great circles).
DECLARE = ("spin_votes", "member_votes")
DECLARE_AXIS = {"rigid_motion_velocity_pairs": ("omega_votes", "omega_fine_votes")}
#: ... and its rescaled omega space voted by the previous frame's members only (backward
#: masking across frames: accel_late's member field, docs/rigid-body.md).
DECLARE_SETS = {"rigid_motion_velocity_pairs": ("links.omega_fine_votes.weight=member",)}
NOISY_TARGETS = {"omega_deg": 1.0, "magnitude_rel": 0.02, "v_rel": 0.02, "precision": 0.95,
                 "recall": 0.9}


def _cli(*argv) -> tuple[int, str]:
    from netsim.cli.main import main

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
        rc = main([str(a) for a in argv])
    return rc, buf.getvalue()


def run_network(folder: Path, k: int, network: str, velocity_noise: float,
                ratio: float | None, declared: float = 0.0) -> dict:
    m = motion(k)
    P, V, labels, rms = tracks(m, k, velocity_noise, ratio)
    npz = folder / f"m{k}.npz"
    np.savez(npz, positions=P, velocities=V, labels=labels)
    out = folder / f"run{k}"
    argv = ["run", "experiment2", "--out", out, "--no-progress",
            "--set", f"stimulus={{kind: npz, path: {npz}}}"]
    if network != "rigid_motion":
        argv += ["--set", f"network={network}"]
    if declared:
        for link in DECLARE + DECLARE_AXIS.get(network, ()):
            argv += ["--set", f"links.{link}.params.velocity_noise={declared}"]
        for s in DECLARE_SETS.get(network, ()):
            argv += ["--set", s]
    start = time.perf_counter()
    rc, text = _cli(*argv)
    if rc != 0:
        return {"k": k, "failed": text.strip().splitlines()[-1]}
    row = score(json.loads((out / "result.json").read_text()), m, rms)
    row.update(k=k, kind=m["kind"], ratio=m["ratio"] if ratio is None else ratio,
               magnitude=float(np.linalg.norm(m["Omega"])), speed=float(np.linalg.norm(m["v"])),
               distance=float(np.linalg.norm(m["centre"])), seconds=time.perf_counter() - start)
    return row


def run_baselines(k: int, velocity_noise: float, ratio: float | None) -> dict:
    """Least squares and RANSAC of (4.6) on the last frame, about the records' centroid."""
    from netsim.rigid.baselines import least_squares_motion, ransac_motion

    m = motion(k)
    P, V, labels, rms = tracks(m, k, velocity_noise, ratio)
    x, v = P[-1], V[-1]
    c = x.mean(axis=0)
    sigma = velocity_noise * rms
    out = {}
    for name in ("lstsq", "ransac"):
        if name == "lstsq":
            v_c, Omega = least_squares_motion(x - c, v)[:2]
        else:
            v_c, Omega = ransac_motion(x - c, v, max(0.01 * rms, 3.5 * sigma), rng=k)[:2]
        W = m["Omega"]
        mag = float(np.linalg.norm(Omega))
        out[name] = {
            "omega_deg": float(np.degrees(np.arccos(np.clip(Omega @ W / (mag * np.linalg.norm(W)),
                                                            -1, 1)))) if mag else np.nan,
            "magnitude_rel": mag / float(np.linalg.norm(W)) - 1.0,
            "v_rel": float(np.linalg.norm(v_c - true_velocity(m, c, N_FRAMES - 1)) / rms)}
    return out


def _fmt(r: dict) -> str:
    return (f"{r['omega_deg']:9.3f} {100 * r['magnitude_rel']:9.3f} {100 * r['v_rel']:8.3f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--network", default="rigid_motion",
                    help="a shipped rigid network: rigid_motion, rigid_motion_great_circle, "
                         "rigid_motion_velocity_pairs")
    ap.add_argument("--motions", type=int, default=40)
    ap.add_argument("--velocity-noise", type=float, default=0.0,
                    help="Gaussian velocity noise, as a fraction of the RMS speed")
    ap.add_argument("--ratio", type=float, default=None,
                    help="noise vectors per body point for every motion (default: the "
                         "generator's 1:1 and 3:1)")
    ap.add_argument("--declare-noise", action="store_true",
                    help="declare the velocity noise to the network (links.spin_votes and "
                         "links.member_votes params.velocity_noise, and the velocity-pairs "
                         "network's omega_votes and omega_fine_votes, whose weight becomes "
                         "the previous frame's membership): votes carry it")
    ap.add_argument("--baselines", action="store_true",
                    help="also least squares and RANSAC on the last frame")
    args = ap.parse_args(argv)
    targets = NOISY_TARGETS if args.velocity_noise else TARGETS
    ok, base_ok = 0, {"lstsq": 0, "ransac": 0}
    times = []
    head = (f"{'k':>3} {'kind':5} {'noise':>5} {'|Omega|':>8} {'speed':>7} {'dist':>6} "
            f"{'omega deg':>9} {'|Omega| %':>9} {'v_T %':>8} {'P':>5} {'R':>5}")
    if args.baselines:
        head += f" | {'lstsq: omega, |Omega| %, v_T %':>28} | {'ransac':>28}"
    print(head + "  warnings")
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.motions):
            r = run_network(Path(tmp), k, args.network, args.velocity_noise, args.ratio,
                            args.velocity_noise if args.declare_noise else 0.0)
            if "failed" in r:
                print(f"{k:3d} failed: {r['failed']}")
                continue
            times.append(r["seconds"])
            hit = good(r, targets)
            ok += hit
            line = (f"{k:3d} {r['kind']:5} {r['ratio']:4.0f}:1 {r['magnitude']:8.4f} "
                    f"{r['speed']:7.4f} {r['distance']:6.1f} {_fmt(r)} "
                    f"{r['precision']:5.2f} {r['recall']:5.2f}")
            if args.baselines:
                b = run_baselines(k, args.velocity_noise, args.ratio)
                for name in ("lstsq", "ransac"):
                    line += f" | {_fmt(b[name])}"
                    base_ok[name] += good({**b[name], "precision": 1.0, "recall": 1.0},
                                          targets)
            print(line + f"  {','.join(r['warned']) or '-'}{'' if hit else '  MISS'}",
                  flush=True)
    print(f"{args.network}: within all targets {ok} of {args.motions}"
          f" (median {np.median(times):.2f} s per run)")
    if args.baselines:
        print(f"within the omega, |Omega| and v_T targets: lstsq {base_ok['lstsq']}, "
              f"ransac {base_ok['ransac']} of {args.motions}")


if __name__ == "__main__":
    main()
