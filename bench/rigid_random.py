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
``--declare-noise`` tells the network the noise with the one setting
``--set measurement.velocity_noise=S`` (docs/your-data.md): every link whose votes carry
it takes it when the network is built.  ``--noise-levels 0.01,0.02,0.04`` sweeps the
velocity noise (declared, 1:1 noise vectors unless ``--ratio``, the 1 % targets at every
level) and prints, after the per-motion rows, where each method breaks: the network, least
squares and RANSAC within the targets at each level.

    python bench/rigid_random.py [--network rigid_motion] [--motions 40] [--first 0]
                                 [--velocity-noise 0.0] [--ratio 1] [--declare-noise]
                                 [--baselines] [--noise-levels 0.01,0.02,0.04]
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
    if declared:  # the one setting: every link that carries the noise takes it
        argv += ["--set", f"measurement.velocity_noise={declared}"]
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


def sweep(motions: range, network: str, level: float, ratio: float | None,
          declare: bool, baselines: bool, targets: dict) -> dict:
    """One noise level over ``motions``: the per-motion rows printed, the counts returned."""
    ok, base_ok, axis_ok, times, rows = 0, {"lstsq": 0, "ransac": 0}, 0, [], []
    with tempfile.TemporaryDirectory() as tmp:
        for k in motions:
            r = run_network(Path(tmp), k, network, level, ratio, level if declare else 0.0)
            if "failed" in r:
                print(f"{k:3d} failed: {r['failed']}")
                continue
            times.append(r["seconds"])
            rows.append(r)
            hit = good(r, targets)
            ok += hit
            axis_ok += bool(r["omega_deg"] <= targets["omega_deg"])
            line = (f"{k:3d} {r['kind']:5} {r['ratio']:4.0f}:1 {r['magnitude']:8.4f} "
                    f"{r['speed']:7.4f} {r['distance']:6.1f} {_fmt(r)} "
                    f"{r['precision']:5.2f} {r['recall']:5.2f}")
            if baselines:
                b = run_baselines(k, level, ratio)
                for name in ("lstsq", "ransac"):
                    line += f" | {_fmt(b[name])}"
                    base_ok[name] += good({**b[name], "precision": 1.0, "recall": 1.0},
                                          targets)
            print(line + f"  {','.join(r['warned']) or '-'}{'' if hit else '  MISS'}",
                  flush=True)

    def med(key):
        vals = [abs(r[key]) for r in rows if np.isfinite(r[key])]
        return float(np.median(vals)) if vals else np.nan

    return {"ok": ok, "axis_ok": axis_ok, "n": len(motions), "base_ok": base_ok,
            "median_seconds": float(np.median(times)) if times else np.nan,
            "omega_deg": med("omega_deg"), "magnitude_rel": med("magnitude_rel"),
            "v_rel": med("v_rel")}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--network", default="rigid_motion",
                    help="a shipped rigid network: rigid_motion, rigid_motion_great_circle, "
                         "rigid_motion_velocity_pairs")
    ap.add_argument("--motions", type=int, default=40)
    ap.add_argument("--first", type=int, default=0, help="the first motion's index")
    ap.add_argument("--velocity-noise", type=float, default=0.0,
                    help="Gaussian velocity noise, as a fraction of the RMS speed")
    ap.add_argument("--ratio", type=float, default=None,
                    help="noise vectors per body point for every motion (default: the "
                         "generator's 1:1 and 3:1; 1 with --noise-levels)")
    ap.add_argument("--declare-noise", action="store_true",
                    help="declare the velocity noise to the network with the one setting "
                         "measurement.velocity_noise: the votes carry it")
    ap.add_argument("--baselines", action="store_true",
                    help="also least squares and RANSAC on the last frame")
    ap.add_argument("--noise-levels", default=None,
                    help="comma-separated velocity noise levels to sweep (declared, with "
                         "baselines): the 'where each breaks' table")
    args = ap.parse_args(argv)
    motions = range(args.first, args.first + args.motions)
    head = (f"{'k':>3} {'kind':5} {'noise':>5} {'|Omega|':>8} {'speed':>7} {'dist':>6} "
            f"{'omega deg':>9} {'|Omega| %':>9} {'v_T %':>8} {'P':>5} {'R':>5}")
    if args.noise_levels:
        levels = [float(x) for x in args.noise_levels.split(",") if x.strip()]
        ratio = 1.0 if args.ratio is None else args.ratio
        table = []
        for level in levels:
            print(f"# velocity noise {100 * level:g} % (declared), {ratio:g}:1 noise vectors")
            print(head + f" | {'lstsq: omega, |Omega| %, v_T %':>28} | {'ransac':>28}"
                  "  warnings")
            table.append((level, sweep(motions, args.network, level, ratio, True, True,
                                       NOISY_TARGETS)))
        n = len(motions)
        print(f"\nwhere each breaks: {args.network}, motions {motions.start}-"
              f"{motions.stop - 1}, {ratio:g}:1 noise vectors, the noise declared; targets "
              f"omega 1 deg, |Omega| 2 %, v_T 2 %, recall 0.9, precision 0.95")
        print("| velocity noise | network within the targets | axis within 1 deg | "
              "median omega deg | median abs(Omega) % | median v_T % | least squares | "
              "RANSAC | median s per run |")
        print("|---|---|---|---|---|---|---|---|---|")
        for level, t in table:
            print(f"| {100 * level:g} % | {t['ok']} of {n} | {t['axis_ok']} | "
                  f"{t['omega_deg']:.3g} | {100 * t['magnitude_rel']:.3g} | "
                  f"{100 * t['v_rel']:.3g} | {t['base_ok']['lstsq']} | "
                  f"{t['base_ok']['ransac']} | {t['median_seconds']:.1f} |")
        return
    targets = NOISY_TARGETS if args.velocity_noise else TARGETS
    if args.baselines:
        head += f" | {'lstsq: omega, |Omega| %, v_T %':>28} | {'ransac':>28}"
    print(head + "  warnings")
    t = sweep(motions, args.network, args.velocity_noise, args.ratio, args.declare_noise,
              args.baselines, targets)
    print(f"{args.network}: within all targets {t['ok']} of {t['n']} (axis within "
          f"{targets['omega_deg']:g} deg: {t['axis_ok']}; median omega {t['omega_deg']:.3g} "
          f"deg, |Omega| {100 * t['magnitude_rel']:.3g} %, v_T {100 * t['v_rel']:.3g} %; "
          f"median {t['median_seconds']:.2f} s per run)")
    if args.baselines:
        print(f"within the omega, |Omega| and v_T targets: lstsq {t['base_ok']['lstsq']}, "
              f"ransac {t['base_ok']['ransac']} of {t['n']}")


if __name__ == "__main__":
    main()
