"""Small sweep files for the tests of tests/sweep/ (each point takes about 0.1 s)."""

from __future__ import annotations

import textwrap
from pathlib import Path

from conftest import ROOT, write

#: A point function whose metrics depend on the seed (a seeded normal draw on top of a
#: 3-step Horn-Schunck run), imported by every worker through the sweep's `imports`.
USER_MODULE = '''
import time

import numpy as np

from netsim.spec.schema import Scalar
from netsim.sweep import point_function
from netsim.sweep.points import run_point


@point_function("test_noisy_run", params={
    "scale": Scalar("float", default=1.0),
    "sleep": Scalar("float", default=0.0),
    "fail_at": Scalar("float", default=-1.0),
    "crash_once": Scalar("str", default="", doc="a marker file: the first point to find it "
                         "missing creates it and kills its own worker process"),
    "ctrl_c_once": Scalar("str", default="", doc="a marker file: the point of seed 1 that finds "
                          "it missing creates it and sends its own process SIGINT halfway "
                          "through its sleep (a Ctrl-C mid-point)"),
})
def noisy_run(exp, out, params, seed):
    """A 3-step run plus scale * N(0, 1) from the point's seed; raises when scale equals
    fail_at; sleeps first (a point that stays in flight)."""
    if params["ctrl_c_once"] and seed == 1:
        import pathlib, signal
        marker = pathlib.Path(params["ctrl_c_once"])
        if not marker.exists():
            marker.write_text("")
            time.sleep(params["sleep"] / 2)
            signal.raise_signal(signal.SIGINT)  # in the main thread: it lands here
    time.sleep(params["sleep"])
    if params["crash_once"] and params["scale"] == 1.0 and seed == 1:
        import os, pathlib, signal
        marker = pathlib.Path(params["crash_once"])
        if not marker.exists():
            marker.write_text(str(os.getpid()))
            os.kill(os.getpid(), signal.SIGKILL)
    if params["scale"] == params["fail_at"]:
        raise RuntimeError(f"scale {params['scale']} is the failing one")
    m = run_point(exp, out, {"figures": False}, seed)
    rng = np.random.default_rng(seed)
    return {**m, "noise": float(params["scale"] * rng.standard_normal())}
'''


def sweep_file(folder: Path, *, sleep: float = 0.0, fail_at: float = -1.0,
               scales=(0.5, 1.0, 2.0), seeds=(0, 1, 2, 3), extra: str = "",
               crash_once: str = "", ctrl_c_once: str = "") -> Path:
    """A sweep of len(scales) x len(seeds) points (12 by default) over hs_sinusoid1."""
    write(folder / "userpoints.py", USER_MODULE)
    return write(folder / "tiny.yaml", f"""
        config: {ROOT / 'configs' / 'hs_sinusoid1.yaml'}
        set: {{stimulus.shape: [20, 24], run.steps: 3, figures: []}}
        imports: [userpoints.py]
        point: {{function: test_noisy_run, sleep: {sleep}, fail_at: {fail_at},
                 crash_once: "{crash_once}", ctrl_c_once: "{ctrl_c_once}"}}
        grid:
          point.scale: {list(scales)}
          populations.flow.unit.lambda: [0.5]
        seeds: {list(seeds)}
        plot: {{x: point.scale, y: [noise, metrics.epe], worst: true}}
        """ + textwrap.dedent(extra))
