"""Run every Horn-Schunck config with both derivative variants; print the README table.

    python docs/tools/hs_table.py [--out runs/hs_table]

Each row is one ``netsim run`` (in-process) of ``configs/hs_*.yaml`` with
``--set populations.gradient.unit.variant=...``; the numbers are the run's result.json.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ["hs_sinusoid1", "hs_sinusoid2", "hs_square", "hs_camera_translate",
           "hs_camera_rotate", "hs_camera_zoom"]


def main(argv=None) -> int:
    from netsim.rundir import run_experiment
    from netsim.spec.config import load_config

    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "runs" / "hs_table"))
    args = ap.parse_args(argv)
    rows = []
    for name in CONFIGS:
        for variant in ("original", "modified"):
            exp = load_config(ROOT / "configs" / f"{name}.yaml",
                              [f"populations.gradient.unit.variant={variant}"])
            r = run_experiment(exp, Path(args.out) / f"{name}_{variant}", progress=False,
                               force=True)  # the table is made again whole
            m = r["metrics"]
            allpx = m.get("all_pixels", m)
            rows.append((name, variant, m["aae_deg"], m["aae_std_deg"], m["epe"],
                         m["density"], allpx["epe"], allpx["aae_deg"]))
    print("| config | variant | AAE (deg) | AAE std | EPE (px) | density | all-pixel EPE "
          "| all-pixel AAE |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]:.2f} | {r[3]:.2f} | {r[4]:.4f} | {r[5]:.3f} | "
              f"{r[6]:.4f} | {r[7]:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
