"""Sweep files: validation (one line, file:line: key, exit 2, nothing written), expansion
into points, the shipped sweep files, and the command line without dask."""

from __future__ import annotations

import itertools
import subprocess
import sys

import numpy as np
import pytest
from conftest import NETSIM, ROOT, write

from netsim.errors import NetsimError
from netsim.sweep.runner import prepare
from netsim.sweep.spec import expand, load_sweep

HS = ROOT / "configs" / "hs_sinusoid1.yaml"


def _file(tmp_path, text):
    return write(tmp_path / "s.yaml", f"config: {HS}\n" + text)


@pytest.mark.parametrize("text,where,message", [
    ("gird: {run.steps: [1]}\n", ":2: gird", "unknown key; expected one of name, "),
    ("grid:\n  run.steps: []\n", ":3: grid.run.steps", "expected at least 1 items"),
    ("grid:\n  run.steps: [1, 2]\nseeds: [0, -1]\n", ":4: seeds.1", "expected a number >= 0"),
    ("grid:\n  point.lambda: [1]\n", ":3: grid.point.lambda",
     "point function 'run' has no parameter 'lambda'"),
    ("point: {function: rigid_nois}\n", ":2: point.function",
     "did you mean 'rigid_noise'?"),
    ("point: {function: rigid_noise}\ngrid:\n  point.method: [pair, pears]\n",
     ":4: grid.point.method.1", "expected one of"),
    ("sample: {n: 2, keys: {run.steps: {low: 5, high: 1}}}\n", ":2: sample.keys.run.steps",
     "low 5.0 is above high 1.0"),
    ("grid:\n  run.steps: [1]\nplot: {x: run.step, y: [epe]}\n", ":4: plot.x",
     "is not a swept key"),
    ("grid:\n  seed: [1]\n", ":3: grid.seed", "seeds are swept with the seeds key"),
    ("imports: [no_such_module_xyz]\n", ":2: imports.0", "cannot import"),
])
def test_bad_sweep_file_is_one_located_line(tmp_path, text, where, message):
    path = _file(tmp_path, text)
    with pytest.raises(NetsimError) as exc:
        load_sweep(path)
    line = exc.value.one_line()
    assert f"{path}{where}:" in line and message in line and "\n" not in line


def test_bad_override_value_names_the_sweep_files_key(tmp_path):
    path = _file(tmp_path, "grid:\n  run.stpes: [1, 2]\n")
    with pytest.raises(NetsimError, match=r"s\.yaml:3: grid\.run\.stpes: unknown key; "
                       r"expected one of steps, .*\(did you mean 'steps'\?\)"):
        prepare(load_sweep(path))
    path = _file(tmp_path, "grid:\n  run.steps: [1, -2]\n")
    with pytest.raises(NetsimError, match=r"run\.steps: expected a number >= 0"):
        prepare(load_sweep(path))


def test_cli_error_is_exit_2_and_writes_nothing(tmp_path):
    path = _file(tmp_path, "grid:\n  populations.flow.unit.lambda: [1.0, nope]\n")
    out = tmp_path / "out"
    proc = subprocess.run([*NETSIM, "sweep", str(path), "--out", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "populations.flow.unit.lambda" in proc.stderr and "nope" in proc.stderr
    assert not out.exists()


def test_grid_sample_and_seeds_expand_in_order(tmp_path):
    path = _file(tmp_path, """\
        grid:
          run.steps: [1, 2, 3]
          populations.flow.unit.variant: [original, modified]
        sample:
          n: 4
          seed: 7
          keys:
            populations.flow.unit.lambda: {low: 0.1, high: 10, log: true}
            stimulus.shape: {choices: [[20, 24], [24, 20]]}
        seeds: [5, 6]
        """.replace("        ", ""))
    points = expand(load_sweep(path))
    assert len(points) == 3 * 2 * 4 * 2
    rng = np.random.default_rng(7)
    draws = []
    for _ in range(4):
        lam = float(np.exp(rng.uniform(np.log(0.1), np.log(10))))
        shape = [[20, 24], [24, 20]][int(rng.integers(2))]
        draws.append((lam, shape))
    want = [(s, v, lam, shape, seed) for s, v in itertools.product((1, 2, 3),
                                                                   ("original", "modified"))
            for lam, shape in draws for seed in (5, 6)]
    got = [(p.values["run.steps"], p.values["populations.flow.unit.variant"],
            p.values["populations.flow.unit.lambda"], p.values["stimulus.shape"], p.seed)
           for p in points]
    assert got == want
    assert [p.index for p in points] == list(range(48))
    assert len({p.name for p in points}) == 48
    assert points == expand(load_sweep(path))  # the same names every time: restartable


SHIPPED = {"noise_ratio": 125, "velocity_noise": 125, "noise_ratio_images": 45,
           "velocity_noise_images": 45, "foe_outliers": 180, "foe_outliers_hs": 15,
           "hs_lambda": 16, "combined_rotation": 12, "combined_rotation_exact": 12,
           "combined_count": 60, "combined_count_axis": 60,
           "combined_count_sequential": 60, "combined_count_separate": 60,
           "combined_count_continuous": 60, "combined_count_continuous_seeded": 60,
           "combined_count_shared": 60, "combined_count_signed": 60,
           "combined_count_small": 60,
           "combined_count_degraded": 32,
           "combined_count_noise_threshold": 16}


def test_shipped_sweep_files_validate_and_expand():
    folder = ROOT / "configs" / "sweeps"
    assert sorted(p.stem for p in folder.glob("*.yaml")) == sorted(SHIPPED)
    for name, n in SHIPPED.items():
        spec = load_sweep(folder / f"{name}.yaml")
        points = expand(spec)
        assert len(points) == n, name
        assert spec.data["plot"] is not None
    points = expand(load_sweep(folder / "foe_outliers.yaml"))
    assert [p.values["config"] for p in points[::60]] == [
        "../foe_plane.yaml", "../foe_points.yaml", "../foe_motorcycle.yaml"]
    tasks = prepare(load_sweep(folder / "foe_outliers_hs.yaml"))
    assert {t["config_name"] for t in tasks} == {"foe_motorcycle_hs"}
    assert [t["params"]["method"] for t in tasks[::5]] == ["network", "least_squares",
                                                          "ransac"]
    assert {t["params"]["flow"] for t in tasks} == {"network"}


def test_scheduler_dask_without_dask_says_how_to_install(tmp_path, cli, monkeypatch):
    path = _file(tmp_path, "set: {run.steps: 1}\n")
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    monkeypatch.setitem(sys.modules, "dask", None)
    rc, out, err = cli("sweep", path, "--out", tmp_path / "out", "--scheduler", "dask")
    assert rc == 2 and err.count("\n") == 1
    assert "pip install 'netsim[distributed]'" in err
    assert not (tmp_path / "out").exists()
    # and the local scheduler needs no dask at all
    rc, out, err = cli("sweep", path, "--out", tmp_path / "out", "--workers", "1",
                       "--no-progress")
    assert rc == 0, err
    assert "1 of 1 points finished" in out


def test_address_without_dask_scheduler_is_refused(cli, tmp_path):
    path = _file(tmp_path, "set: {run.steps: 1}\n")
    rc, out, err = cli("sweep", path, "--address", "tcp://127.0.0.1:8786", "--out",
                       tmp_path / "out")
    assert rc == 2 and "--address: --address names a Dask scheduler" in err
    assert not (tmp_path / "out").exists()


def test_validate_takes_sweep_files(cli, tmp_path):
    rc, out, err = cli("validate", ROOT / "configs" / "sweeps" / "hs_lambda.yaml")
    assert rc == 0, err
    assert out.strip().endswith("sweep 'hs_lambda': 16 points of point function 'run'")
    path = _file(tmp_path, "grid:\n  populations.flow.unit.lambda: [1.0, -1]\n")
    rc, out, err = cli("validate", path)
    assert rc == 2 and f"{path}:3: grid.populations.flow.unit.lambda" in err
