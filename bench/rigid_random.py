"""The shipped rigid-motion network on random rigid motions it was not made for (issue 11).

A generator independent of netsim.stimuli: a ball of points whose motion is drawn with
|Omega| log-uniform in [0.005, 0.5] rad/frame, translation speeds log-uniform over two
decades, body centres 2 to 50 units away, "spin" (axis through the body's centre) or
"orbit" (axis through a point up to 5 radii away) kinds, and 1:1 or 3:1 random noise
vectors.  Each motion runs through configs/experiment2.yaml with the tracks as its
stimulus and no other --set than the members axis; the table gives the errors against
the issue's targets (omega 0.1 deg, |Omega| 0.5 %, v_T 0.5 % of the RMS speed, precision and
recall 0.99) and whether the run warned.

    python bench/rigid_random.py [--motions 40] [--velocity-noise 0.0]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]


def motion(rng, k):
    mag = float(np.exp(rng.uniform(np.log(0.005), np.log(0.5))))
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    speed = float(np.exp(rng.uniform(np.log(0.005), np.log(0.5))))
    direction = rng.normal(size=3)
    v = speed * direction / np.linalg.norm(direction)
    dist = float(np.exp(rng.uniform(np.log(2.0), np.log(50.0))))
    d = rng.normal(size=3)
    d[2] = -abs(d[2]) - 1.0  # in front of the viewer
    centre = dist * d / np.linalg.norm(d)
    kind = "spin" if k % 2 == 0 else "orbit"
    pivot = centre + (rng.uniform(1, 5) * np.cross(axis, rng.normal(size=3))
                      if kind == "orbit" else 0.0)
    return mag * axis, v, centre, pivot, kind


def tracks(rng, Omega, v, centre, pivot, n=200, T=9, ratio=1.0, velocity_noise=0.0):
    ball = rng.normal(size=(n, 3))
    ball /= np.linalg.norm(ball, axis=1, keepdims=True)
    x0 = centre + ball
    pos, vel = [], []
    for t in range(T):
        R = Rotation.from_rotvec(Omega * t)
        p_t = pivot + v * t  # the pivot translates with v
        x = p_t + R.apply(x0 - pivot)
        pos.append(x)
        vel.append(v + np.cross(Omega, x - p_t))
    pos, vel = np.array(pos), np.array(vel)
    rms = float(np.sqrt((vel ** 2).sum(-1).mean()))
    if velocity_noise:
        vel = vel + rng.normal(scale=velocity_noise * rms, size=vel.shape)
    m = int(round(ratio * n))
    lo, hi = pos.min((0, 1)), pos.max((0, 1))
    nx = rng.uniform(lo, hi, (T, m, 3))
    nv = rng.normal(scale=rms / np.sqrt(3), size=(T, m, 3))
    return (np.concatenate([pos, nx], 1), np.concatenate([vel, nv], 1),
            np.r_[np.zeros(n, int), -np.ones(m, int)], rms)


def run_one(folder, k, rng, velocity_noise):
    Omega, v, centre, pivot, kind = motion(rng, k)
    ratio = 1.0 if k % 4 < 2 else 3.0
    P, V, labels, rms = tracks(rng, Omega, v, centre, pivot, ratio=ratio,
                               velocity_noise=velocity_noise)
    npz = folder / f"m{k}.npz"
    np.savez(npz, positions=P, velocities=V, labels=labels)
    n = P.shape[1]
    out = folder / f"run{k}"
    cmd = [sys.executable, "-m", "netsim.cli.main", "run", "experiment2", "--out", str(out),
           "--set", f"stimulus={{kind: npz, path: {npz}}}",
           "--set", f"populations.members.axis={{name: record, range: [0, {n - 1}], "
                    f"bins: {n}}}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if proc.returncode != 0:
        return {"k": k, "failed": proc.stderr.strip().splitlines()[-1]}
    res = json.loads((out / "result.json").read_text())
    rigid = res["estimate"]["rigid"]
    true_mag = float(np.linalg.norm(Omega))
    row = {"k": k, "kind": kind, "ratio": ratio, "magnitude": true_mag,
           "speed": float(np.linalg.norm(v)), "distance": float(np.linalg.norm(centre)),
           "warned": [w["kind"] for w in res["warnings"]]}
    if rigid.get("found") != "motion":
        row.update(omega_deg=np.nan, magnitude_rel=np.nan, v_rel=np.nan)
    else:
        w = np.asarray(rigid["omega"])
        row["omega_deg"] = float(np.degrees(np.arccos(np.clip(w @ Omega / true_mag, -1, 1))))
        row["magnitude_rel"] = float(rigid["magnitude"] / true_mag - 1)
        xb, vb = np.asarray(rigid["x_b"]), np.asarray(rigid["v_b"])
        t_last = P.shape[0] - 1
        v_true = v + np.cross(Omega, xb - (pivot + v * t_last))  # field at x_b, last frame
        row["v_rel"] = float(np.linalg.norm(vb - v_true) / rms)
    pr = res["errors"].get("rigid", {})
    row["precision"], row["recall"] = pr.get("precision", np.nan), pr.get("recall", np.nan)
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--motions", type=int, default=40)
    ap.add_argument("--velocity-noise", type=float, default=0.0,
                    help="Gaussian velocity noise, as a fraction of the RMS speed")
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    ok = 0
    with tempfile.TemporaryDirectory() as tmp:
        print(f"{'k':>3} {'kind':5} {'noise':>5} {'|Omega|':>8} {'speed':>7} {'dist':>6} "
              f"{'omega deg':>9} {'|Omega| %':>9} {'v_T %':>8} {'P':>5} {'R':>5}  warnings")
        for k in range(args.motions):
            r = run_one(Path(tmp), k, rng, args.velocity_noise)
            if "failed" in r:
                print(f"{k:3d} failed: {r['failed']}")
                continue
            good = (r["omega_deg"] <= 0.1 and abs(r["magnitude_rel"]) <= 0.005
                    and r["v_rel"] <= 0.005 and r["precision"] >= 0.99
                    and r["recall"] >= 0.99)
            ok += bool(good)
            print(f"{k:3d} {r['kind']:5} {r['ratio']:4.0f}:1 {r['magnitude']:8.4f} "
                  f"{r['speed']:7.4f} {r['distance']:6.1f} {r['omega_deg']:9.3f} "
                  f"{100 * r['magnitude_rel']:9.2f} {100 * r['v_rel']:8.2f} "
                  f"{r['precision']:5.2f} {r['recall']:5.2f}  {','.join(r['warned']) or '-'}"
                  f"{'' if good else '  MISS'}", flush=True)
    print(f"within all targets: {ok} of {args.motions}")


if __name__ == "__main__":
    main()
