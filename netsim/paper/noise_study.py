"""The noise study of ``docs/rigid-body.md``: Hough networks against least squares and RANSAC.

For each condition (noise-vector ratio 0 to 4:1; Gaussian velocity noise 0 to 2 % of the
RMS point speed) and each of ``repeats`` random motions (``tests/_rigid_motions.py``'s
recipe) one set of tracks is generated and given to five methods:

- ``pair``: the network ``networks/rigid_motion.yaml`` (the paper's pair method (4.4));
- ``great_circle``: ``networks/rigid_motion_great_circle.yaml`` (a . omega = 0);
- ``velocity_pairs``: ``networks/rigid_motion_velocity_pairs.yaml`` (beyond the paper:
  (v_i - v_j) . omega = 0 for two records of one frame);
- ``lstsq``: :func:`netsim.rigid.baselines.least_squares_motion`, (4.6) with six unknowns
  by ``numpy.linalg.lstsq`` over the last frame's records;
- ``ransac``: :func:`netsim.rigid.baselines.ransac_motion` over the same records, with the
  residual threshold ``max(0.01 * RMS speed, 3.5 sigma)`` (sigma the generator's velocity
  noise: an oracle threshold, the most favourable choice for RANSAC).

Errors at the last frame: the axis (degrees, a wrong sign counts as 180 - angle),
``|Omega|`` (relative) and the velocity of the body point at the viewer's origin (as a
fraction of the RMS point speed), the quantity all four methods estimate directly.

Run ``python -m netsim.paper.noise_study [--out DIR] [--repeats N]``; it writes
``noise_ratio.png``, ``velocity_noise.png``, ``noise_study.md`` (tables) and
``noise_study.json`` into ``DIR`` (default ``docs/figures/rigid``).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from netsim import atomic
from netsim.paper.experiments import SHIPPED

RATIOS = (0.0, 0.5, 1.0, 2.0, 4.0)
SIGMAS = (0.0, 0.0025, 0.005, 0.01, 0.02)
IMAGE_RATIOS = (0.0, 1.0, 4.0)
IMAGE_SIGMAS = (0.0, 0.0025, 0.01)
METHODS = ("pair", "great_circle", "velocity_pairs", "lstsq", "ransac")
NETWORKS = {"pair": "../networks/rigid_motion.yaml",
            "great_circle": "../networks/rigid_motion_great_circle.yaml",
            "velocity_pairs": "../networks/rigid_motion_velocity_pairs.yaml"}


def _motion(seed: int) -> dict:
    rng = np.random.default_rng(1000 + seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return {"angular_velocity": (axis * rng.uniform(0.03, 0.09)).tolist(),
            "v_b": rng.uniform(-0.04, 0.04, 3).tolist(),
            "centre": [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                       rng.uniform(-3.5, -2.5)], "rng": int(seed)}


def _errors(omega, magnitude, v0, W, v0_true, rms) -> dict:
    from netsim.rigid.rotation import directed_axis_angle

    if omega is None or magnitude is None or v0 is None:
        return {"omega_deg": np.nan, "magnitude_rel": np.nan, "v_T_rel": np.nan}
    return {"omega_deg": directed_axis_angle(np.asarray(omega, float), W),
            "magnitude_rel": float(abs(magnitude / np.linalg.norm(W) - 1.0)),
            "v_T_rel": float(np.linalg.norm(np.asarray(v0) - v0_true) / rms)}


T_LINKS = ("Tx_votes", "Ty_votes", "Tz_votes", "Tx_fine_votes", "Ty_fine_votes",
           "Tz_fine_votes", "Tx_frames_votes", "Ty_frames_votes", "Tz_frames_votes",
           "member_votes")


def _image_motion(seed: int) -> dict:
    rng = np.random.default_rng(2000 + seed)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return {"angular_velocity": (axis * rng.uniform(0.03, 0.09)).tolist(),
            "v_b": rng.uniform(-0.01, 0.01, 3).tolist()}


def scene_tracks(scene: str, ratio: float, sigma: float, seed: int):
    """The tracks of one condition and the fixed point ``p`` the velocities are read at:
    ``tracks`` (the paper's description, p = the viewer's origin) or ``images`` (a
    textured sphere spinning about its centre, rendered 64 x 64 with depth and exact
    flow, :func:`netsim.paper.image_tracks.image_tracks`; p = its centre at t = 0).

    Examples
    --------
    >>> tracks, p = scene_tracks("tracks", ratio=1.0, sigma=0.0, seed=0)
    >>> tracks.n_points, tracks.meta["n_noise"], tracks.n_frames, p.tolist()  # 200 + 200
    (400, 200, 9, [0.0, 0.0, 0.0])
    >>> tracks, p = scene_tracks("images", ratio=0.0, sigma=0.0, seed=0)
    >>> tracks.n_points, tracks.meta["n_noise"], p.tolist()
    (303, 0, [0.0, 0.0, -3.0])
    """
    from netsim.paper.image_tracks import add_noise, image_tracks
    from netsim.stimuli.rigid import rigid_images, rigid_tracks

    if scene == "tracks":
        m = _motion(seed)
        tr = rigid_tracks(n_points=200, centre=m["centre"], v_b=m["v_b"],
                          angular_velocity=m["angular_velocity"], noise_ratio=ratio,
                          velocity_noise=sigma, rng=m["rng"])
        return tr, np.zeros(3)
    m = _image_motion(seed)
    seq = rigid_images(image_size=(64, 64), focal_length=64.0, n_frames=10, rng=seed,
                       x_b="centre", **m)
    return add_noise(image_tracks(seq), ratio, sigma, rng=seed), np.array([0.0, 0.0, -3.0])


def run_condition(ratio: float, sigma: float, seed: int, scene: str = "tracks") -> dict:
    """All five methods on one set of tracks; returns {method: errors}.

    Examples
    --------
    Skipped: it runs the three networks over nine frames each (about 1.5 s).

    >>> errors = run_condition(ratio=0.0, sigma=0.0, seed=0)  # doctest: +SKIP
    >>> sorted(errors)  # doctest: +SKIP
    ['great_circle', 'lstsq', 'pair', 'ransac', 'velocity_pairs']
    >>> sorted(errors["pair"])  # doctest: +SKIP
    ['magnitude_rel', 'omega_deg', 'seconds', 'v_T_rel']
    >>> round(float(errors["pair"]["omega_deg"]), 3)  # doctest: +SKIP
    0.042
    >>> bool(errors["lstsq"]["omega_deg"] < 1e-6)  # doctest: +SKIP
    True
    """
    from netsim.paper.experiments import run_rigid
    from netsim.rigid.baselines import least_squares_motion, ransac_motion
    from netsim.rigid.motion import change_origin

    tracks, p = scene_tracks(scene, ratio, sigma, seed)
    truth = tracks.meta["truth"]
    W = np.asarray(truth["Omega"][-1])
    v0_true = change_origin(truth["x_b"][-1], truth["v_b"][-1], W, p)
    rms = float(tracks.meta["rms_speed"])
    base = [f"links.{name}.params.origin0={p.tolist()}" for name in T_LINKS]
    out = {}
    for method, net in NETWORKS.items():
        start = time.perf_counter()
        run = run_rigid(SHIPPED / "configs" / "experiment1.yaml", base + [f"network={net}"],
                        tracks=tracks)
        est = run.final.estimate
        out[method] = _errors(est.omega, est.magnitude, est.v_T, W, v0_true, rms)
        out[method]["seconds"] = time.perf_counter() - start
    rho, v = tracks.positions[-1] - p, tracks.velocities[-1]
    start = time.perf_counter()
    v_b, Omega = least_squares_motion(rho, v)[:2]
    mag = float(np.linalg.norm(Omega))
    out["lstsq"] = _errors(Omega / mag if mag else None, mag, v_b, W, v0_true, rms)
    out["lstsq"]["seconds"] = time.perf_counter() - start
    start = time.perf_counter()
    threshold = max(0.01 * rms, 3.5 * float(tracks.meta["velocity_sigma"]))
    v_b, Omega = ransac_motion(rho, v, threshold, rng=seed)[:2]
    mag = float(np.linalg.norm(Omega))
    out["ransac"] = _errors(Omega / mag if mag else None, mag, v_b, W, v0_true, rms)
    out["ransac"]["seconds"] = time.perf_counter() - start
    return out


def _job(args):
    return args, run_condition(*args)


def study(repeats: int = 5, workers: int = 2, progress: bool = True, scene: str = "tracks",
          ratios=RATIOS, sigmas=SIGMAS) -> dict:
    """Run every condition; returns {"ratio": {r: [...]}, "sigma": {s: [...]}}.

    Each list holds one :func:`run_condition` result per motion; the noise-free condition
    is in both (the baseline of each curve).

    Examples
    --------
    Skipped: even one condition runs :func:`run_condition` in a worker process (over
    2 s); the default study runs 45.

    >>> res = study(1, workers=1, progress=False, ratios=[0.0], sigmas=[])  # doctest: +SKIP
    >>> list(res["ratio"]), list(res["sigma"]), len(res["ratio"][0.0])  # doctest: +SKIP
    ([0.0], [0.0], 1)
    """
    jobs = [(r, 0.0, s, scene) for r in ratios for s in range(repeats)]
    jobs += [(0.0, g, s, scene) for g in sigmas if g > 0 for s in range(repeats)]
    results: dict = {"ratio": {}, "sigma": {}}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(jobs), unit="scene", desc=f"noise study ({scene})")
    with ProcessPoolExecutor(max_workers=workers) as pool:
        for (r, g, _s, _scene), res in pool.map(_job, jobs):
            if g == 0.0:
                results["ratio"].setdefault(r, []).append(res)
            if r == 0.0:
                results["sigma"].setdefault(g, []).append(res)
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    return results


def _median(rows, method, key) -> float:
    vals = np.array([row[method][key] for row in rows], float)
    fails = np.isnan(vals)
    return float(np.nanmedian(vals)) if not fails.all() else np.nan


def _worst(rows, method, key) -> float:
    vals = np.array([row[method][key] for row in rows], float)
    return float(np.nanmax(vals)) if not np.isnan(vals).all() else np.nan


def tables(results: dict) -> str:
    """Markdown tables: median (worst) error per method and condition.

    Examples
    --------
    >>> def row(deg):
    ...     return {m: {"omega_deg": deg, "magnitude_rel": 0.01, "v_T_rel": 0.002}
    ...             for m in METHODS}
    >>> text = tables({"ratio": {1.0: [row(0.5), row(0.7), row(1.5)]},
    ...                "sigma": {0.01: [row(0.5)]}})
    >>> text.count("median (worst)")  # three errors for each of two noise kinds
    6
    >>> print(text.splitlines()[4])
    | 1:1 | 0.7 (1.5) | 0.7 (1.5) | 0.7 (1.5) | 0.7 (1.5) | 0.7 (1.5) |
    """
    text = []
    units = {"omega_deg": ("omega error (deg)", 1.0, "{:.3g}"),
             "magnitude_rel": ("abs(Omega) error (%)", 100.0, "{:.3g}"),
             "v_T_rel": ("v_T error (% of RMS speed)", 100.0, "{:.3g}")}
    for kind, label, fmt in (("ratio", "noise vectors per body point", "{:g}:1"),
                             ("sigma", "Gaussian velocity noise (% of RMS speed)", None)):
        conds = sorted(results[kind])
        for key, (name, scale, num) in units.items():
            head = [label] + list(METHODS)
            lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            for c in conds:
                rows = results[kind][c]
                cells = [fmt.format(c) if fmt else f"{100 * c:g}"]
                for m in METHODS:
                    med, worst = _median(rows, m, key), _worst(rows, m, key)
                    cells.append(f"{num.format(scale * med)} ({num.format(scale * worst)})")
                lines.append("| " + " | ".join(cells) + " |")
            text.append(f"**{name} against {label}**, median (worst) of "
                        f"{len(results[kind][conds[0]])} motions:\n\n" + "\n".join(lines))
    return "\n\n".join(text) + "\n"


def plots(results: dict, out: Path, suffix: str = "") -> list[Path]:
    """Median error per method against each condition (log scale): ``noise_ratio{suffix}.png``
    and ``velocity_noise{suffix}.png`` in ``out``, three panels each; returns their paths.

    Examples
    --------
    >>> import tempfile
    >>> import matplotlib.pyplot as plt
    >>> row = {m: {"omega_deg": 0.5, "magnitude_rel": 0.01, "v_T_rel": 0.002} for m in METHODS}
    >>> results = {"ratio": {0.0: [row], 1.0: [row]}, "sigma": {0.0: [row], 0.01: [row]}}
    >>> paths = plots(results, Path(tempfile.mkdtemp()), suffix="_demo")
    >>> [(p.name, plt.imread(p).shape) for p in paths]  # 14 x 4 inches at 100 dpi
    [('noise_ratio_demo.png', (400, 1400, 4)), ('velocity_noise_demo.png', (400, 1400, 4))]
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for kind, xlabel, name in (("ratio", "noise vectors per body point",
                                f"noise_ratio{suffix}.png"),
                               ("sigma", "Gaussian velocity noise (% of RMS speed)",
                                f"velocity_noise{suffix}.png")):
        conds = sorted(results[kind])
        xs = np.array(conds) * (100 if kind == "sigma" else 1)
        fig, axs = plt.subplots(1, 3, figsize=(14, 4))
        for ax, (key, ylabel, scale) in zip(axs, (
                ("omega_deg", "omega error (deg)", 1.0),
                ("magnitude_rel", "abs(Omega) error (%)", 100.0),
                ("v_T_rel", "v_T error (% RMS speed)", 100.0))):
            for m in METHODS:
                ys = [scale * _median(results[kind][c], m, key) for c in conds]
                ax.plot(xs, ys, "o-", label=m)
            ax.set_yscale("log")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel + ", median")
            ax.grid(True, which="both", alpha=0.3)
        axs[0].legend()
        fig.tight_layout()
        path = out / name
        atomic.save_figure(fig, path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m netsim.paper.noise_study",
                                description=__doc__.splitlines()[0])
    p.add_argument("--out", default=str(Path("docs") / "figures" / "rigid"),
                   help="output folder (default: docs/figures/rigid, from a checkout's root)")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--image-repeats", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--scene", choices=("tracks", "images", "both"), default="both")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    scenes = ("tracks", "images") if args.scene == "both" else (args.scene,)
    for scene in scenes:
        if scene == "tracks":
            results = study(args.repeats, args.workers, scene=scene)
            suffix = ""
        else:
            results = study(args.image_repeats, args.workers, scene=scene,
                            ratios=IMAGE_RATIOS, sigmas=IMAGE_SIGMAS)
            suffix = "_images"
        plots(results, out, suffix)
        (out / f"noise_study{suffix}.md").write_text(tables(results), encoding="utf-8")
        plain = {kind: {str(c): rows for c, rows in res.items()}
                 for kind, res in results.items()}
        (out / f"noise_study{suffix}.json").write_text(
            json.dumps(plain, indent=1, default=float) + "\n", encoding="utf-8")
    print(f"wrote {out} in {time.perf_counter() - start:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
