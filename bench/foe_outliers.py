"""FOE error against the fraction of flow vectors replaced by random vectors.

For each scene (plane approach, random-depth points, motorcycle; exact flow) and each
outlier fraction, the same corrupted flow field goes to the two-level Hough network
(networks/foe.yaml), a least-squares line intersection and RANSAC
(skimage.measure.ransac over it, 2 lines per sample, inliers within 1 px, 1000 trials).
Several random seeds per cell; the table gives the median and the worst error in px.
Then the same three on the Horn-Schunck flow of the motorcycle (no outliers added).

Run: python bench/foe_outliers.py [--seeds 5] [--out docs/figures]
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import netsim  # noqa: E402
from netsim.analysis.foe import (  # noqa: E402
    flow_lines,
    foe_least_squares,
    foe_ransac,
    with_outliers,
)

SCENES = {"plane": "configs/foe_plane.yaml", "points": "configs/foe_points.yaml",
          "motorcycle": "configs/foe_motorcycle.yaml"}
FRACTIONS = (0.0, 0.25, 0.5, 0.75)
METHODS = ("network", "least squares", "RANSAC")


def errors(config: str, fraction: float, seed: int) -> dict:
    sim = netsim.load(config)
    truth = np.array([sim.stimulus.meta["truth"]["foe_x"], sim.stimulus.meta["truth"]["foe_y"]])
    flow = with_outliers(sim.stimulus.flow[0], fraction, seed=seed)
    pop = sim.model.populations["flow"]
    pop.state[0], pop.state[1] = flow[..., 0], flow[..., 1]
    sim.step(4)
    net = sim.model.readouts["foe_star"].read().best
    lines = flow_lines(flow, min_speed=1e-6)
    est = {"network": net, "least squares": foe_least_squares(lines),
           "RANSAC": foe_ransac(lines, seed=seed)}
    return {k: float(np.hypot(*(v - truth))) for k, v in est.items()}


def hs_errors(seeds: int) -> dict:
    """The motorcycle's Horn-Schunck flow (configs/foe_motorcycle_hs.yaml, the network's
    own flow after its 205 steps): the network's FOE readout, and the two baselines on the
    same flow vectors (RANSAC once per seed)."""
    sim = netsim.load("configs/foe_motorcycle_hs.yaml")
    sim.step(int(sim.experiment.config["run"]["steps"]))
    truth = np.array([sim.stimulus.meta["truth"]["foe_x"], sim.stimulus.meta["truth"]["foe_y"]])
    flow = np.stack([sim["flow"].field("u"), sim["flow"].field("v")], axis=-1)
    lines = flow_lines(flow, min_speed=1e-6)  # as the network's min_speed
    err = lambda xy: float(np.hypot(*(np.asarray(xy) - truth)))  # noqa: E731
    return {"network": err(sim.model.readouts["foe_star"].read().best),
            "least squares": err(foe_least_squares(lines)),
            "RANSAC": [err(foe_ransac(lines, seed=s)) for s in range(seeds)]}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--out", default="docs/figures")
    args = p.parse_args(argv)
    print(f"# {platform.platform()}, Python {platform.python_version()}, numpy "
          f"{np.__version__}")
    table = {}
    for scene, config in SCENES.items():
        for frac in FRACTIONS:
            runs = [errors(config, frac, seed) for seed in range(args.seeds)]
            table[scene, frac] = {m: (float(np.median([r[m] for r in runs])),
                                      float(np.max([r[m] for r in runs]))) for m in METHODS}
    print("\n| scene | outliers | " + " | ".join(f"{m} median (max) px" for m in METHODS) + " |")
    print("|---|---|" + "---|" * len(METHODS))
    for (scene, frac), row in table.items():
        cells = " | ".join(f"{row[m][0]:.3g} ({row[m][1]:.3g})" for m in METHODS)
        print(f"| {scene} | {frac:.0%} | {cells} |")
    hs = hs_errors(args.seeds)
    print(f"\nHorn-Schunck flow, motorcycle: network {hs['network']:.3g} px, least squares "
          f"{hs['least squares']:.3g} px, RANSAC {np.median(hs['RANSAC']):.3g} "
          f"({np.min(hs['RANSAC']):.3g}-{np.max(hs['RANSAC']):.3g}) px over {args.seeds} seeds")
    fig, axs = plt.subplots(1, len(SCENES), figsize=(13, 4), sharey=True)
    for ax, scene in zip(axs, SCENES):
        for m, mk in zip(METHODS, "os^"):
            med = [table[scene, f][m][0] for f in FRACTIONS]
            worst = [table[scene, f][m][1] for f in FRACTIONS]
            x = [100 * f for f in FRACTIONS]
            line, = ax.plot(x, med, marker=mk, label=m)
            ax.plot(x, worst, ls=":", color=line.get_color())
        ax.set_yscale("log")
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.set_title(scene)
        ax.set_xlabel("flow vectors replaced by random vectors (%)")
    axs[0].set_ylabel("FOE error (px): median, dotted: worst")
    axs[0].legend()
    fig.suptitle(f"FOE error vs outliers ({args.seeds} seeds per point)")
    fig.tight_layout()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "foe_outliers.png", dpi=110)
    print(f"\nwrote {out / 'foe_outliers.png'}")


if __name__ == "__main__":
    main()
