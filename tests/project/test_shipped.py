"""The shipped networks and configs: found by name from anywhere, and carried by the wheel."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from conftest import ROOT

from netsim import shipped
from netsim.errors import NetsimError


def test_names_are_the_files_of_the_checkout():
    assert shipped.shipped_dir() == ROOT
    for kind in ("configs", "networks"):
        assert shipped.shipped_names(kind) == sorted(p.stem for p in (ROOT / kind).glob("*.yaml"))
    with pytest.raises(ValueError):
        shipped.shipped_names("figures")


def test_resolve_prefers_a_file_here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert shipped.resolve("foe_plane") == ROOT / "configs" / "foe_plane.yaml"
    assert shipped.resolve("foe") == ROOT / "networks" / "foe.yaml"  # no config 'foe'
    assert shipped.resolve("foe", ("configs", "networks")) == ROOT / "networks" / "foe.yaml"
    (tmp_path / "foe_plane.yaml").write_text("name: mine\n")
    assert shipped.resolve("foe_plane.yaml") == tmp_path.joinpath("foe_plane.yaml").relative_to(
        tmp_path)  # the user's own file wins
    assert shipped.resolve("foe_plane") == Path("foe_plane.yaml")  # bare name: also yours
    (tmp_path / "tta_plane").mkdir()  # e.g. `netsim run tta_plane --out tta_plane`
    assert shipped.resolve("tta_plane") == ROOT / "configs" / "tta_plane.yaml"
    assert shipped.resolve("sub/foe_plane.yaml").as_posix() == "sub/foe_plane.yaml"
    with pytest.raises(NetsimError, match="not exist, and no shipped config has that.*'foe_plane'"):
        shipped.resolve("foe_plan", ("configs",))
    with pytest.raises(NetsimError, match="no shipped network has that name"):
        shipped.resolve("tta_plane", ("networks",))


def test_cli_takes_shipped_names_from_another_folder(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, out, err = cli("validate", "horn_schunck", "foe_points")
    assert rc == 0, err
    assert f"ok {ROOT / 'networks' / 'horn_schunck.yaml'}: network 'horn_schunck'" in out
    assert "config 'foe_points'" in out
    rc, out, err = cli("run", "foe_points", "--out", tmp_path / "r", "--no-progress")
    assert rc == 0, err
    assert (tmp_path / "r" / "result.json").is_file()
    rc, out, err = cli("run", "foe_pionts", "--out", tmp_path / "r2")
    assert rc == 2 and "did you mean 'foe_points'" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "r2").exists()


def test_figures_finds_the_shipped_configs_from_another_folder(tmp_path, monkeypatch):
    from netsim.paper import find_configs

    monkeypatch.chdir(tmp_path)
    found = find_configs()
    assert found == {n: ROOT / "configs" / f"{n}.yaml" for n in ("experiment1", "experiment2")}


def test_the_wheel_carries_networks_and_configs(tmp_path):
    """Build the wheel, install it alone into a folder, and use it from elsewhere (about
    5 s; in the default run because the tests otherwise import netsim from the checkout, so
    a wheel missing a package would pass every other test and break `pip install .`)."""
    dist, target, src = tmp_path / "dist", tmp_path / "site", tmp_path / "src"
    # From a clean copy: setuptools reuses a build/ folder left in the tree, which would
    # hide a package that the configuration leaves out.
    # A virtual environment made inside the checkout (`python -m venv venv`, as many users
    # do) is hundreds of megabytes that the wheel never reads.
    def ignore(folder, names):
        top = {".git", "build", "dist", "out", "runs", ".hypothesis"} if \
            Path(folder) == ROOT else set()
        if Path(folder) == ROOT:
            top |= {n for n in names if (ROOT / n / "pyvenv.cfg").is_file()}
        return [n for n in names if n in top or n == "__pycache__" or n.endswith(".egg-info")]

    shutil.copytree(ROOT, src, ignore=ignore)
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                           str(dist), str(src)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    (wheel,) = dist.glob("netsim-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for kind in ("configs", "networks", "configs/sweeps"):
        for p in (ROOT / kind).glob("*.yaml"):
            assert f"netsim/{kind}/{p.name}" in names
    # Every module file is in the wheel.
    modules = {p.relative_to(ROOT).as_posix() for p in (ROOT / "netsim").rglob("*.py")}
    assert modules - names == set()
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(target), str(wheel)], check=True, capture_output=True, timeout=600)
    # The modules must come from the installed wheel, not from a checkout an editable
    # install of this environment would also find.
    code = ("import netsim.shipped as s, netsim.paper as p, netsim.spec.config as c, "
            "netsim.builder.links.constraint as k; print(s.shipped_dir()); "
            "print(p.find_configs()['experiment1']); print(c.__file__); print(k.__file__)")
    env = {**os.environ, "PYTHONPATH": str(target)}
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    root, exp1, spec_file, links_file = proc.stdout.split()
    assert root == str(target / "netsim")
    assert spec_file == str(target / "netsim" / "spec" / "config.py")
    assert links_file == str(target / "netsim" / "builder" / "links" / "constraint.py")
    assert exp1 == str(target / "netsim" / "configs" / "experiment1.yaml")
    proc = subprocess.run([sys.executable, "-m", "netsim.cli.main", "validate", "experiment1"],
                          cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert f"ok {target / 'netsim' / 'configs' / 'experiment1.yaml'}" in proc.stdout
