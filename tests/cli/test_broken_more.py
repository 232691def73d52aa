"""The second broken-input corpus (tests/cli/broken_more/, issue 13): hostile and careless
inputs, each one line, exit 2, under 2 s of CPU, and nothing written anywhere.

The table is ``broken_more/expected.yaml`` (its header says what each entry means).
"""

from __future__ import annotations

import json
import os
import re
import resource
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import ROOT, run_subprocess

BROKEN = Path(__file__).resolve().parent / "broken_more"
EXPECTED = yaml.safe_load((BROKEN / "expected.yaml").read_text(encoding="utf-8"))
#: CPU seconds (this process's, so a busy machine does not move it) a refusal may take:
#: the check comes before any heavy work.
SECONDS = 2.0


def _commands(exp: dict) -> list[str]:
    return ["argv"] if "argv" in exp else exp.get("commands", ["validate", "run"])


PARAMS = [pytest.param(case, cmd, id=f"{case}-{cmd}")
          for case, exp in EXPECTED.items() for cmd in _commands(exp)]


def _damage(ck: Path, how: str) -> None:
    """Damage a good checkpoint in one of the ways a disk, a copy or a user can."""
    with np.load(ck, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    if how == "truncated":
        ck.write_bytes(ck.read_bytes()[:300])
        return
    if how == "huge_member":  # a member whose .npy header claims 10^15 doubles
        import io

        b = io.BytesIO()
        np.lib.format.write_array_header_1_0(b, {"descr": "<f8", "fortran_order": False,
                                                 "shape": (2, 10**7, 10**8)})
        arrays.pop("state/flow")
        np.savez(ck, **arrays)
        with zipfile.ZipFile(ck, "a") as z:
            z.writestr("state/flow.npy", b.getvalue() + b"\0" * 64)
        return
    if how == "no_meta":
        del arrays["meta"]
    elif how == "meta_not_json":
        arrays["meta"] = np.array("{n_steps: 2,")
    elif how == "meta_no_rng":
        del meta["rng"]
        arrays["meta"] = np.array(json.dumps(meta))
    elif how == "negative_steps":
        meta["n_steps"] = -5
        arrays["meta"] = np.array(json.dumps(meta))
    elif how == "state_shape":
        arrays["state/flow"] = arrays["state/flow"][:, :3]
    elif how == "state_dtype":
        arrays["state/flow"] = arrays["state/flow"].astype("U3")
    else:  # pragma: no cover
        raise AssertionError(how)
    np.savez(ck, **arrays)


def _argv(case: str, exp: dict, command: str, tmp: Path, cli) -> tuple[list[str], Path]:
    out = tmp / "run_dir"
    if command != "argv":
        target = BROKEN / case
        if command == "validate":
            return ["validate", str(target)], out
        if case.startswith("n_"):
            wrapper = tmp / "wrapper.yaml"
            wrapper.write_text(f"network: {target}\nrun: {{steps: 1, progress: false}}\n")
            target = wrapper
        return ["run", str(target), "--out", str(out)], out
    words = []
    for a in exp["argv"]:
        if a in ("RUN", "DAMAGED"):
            run = tmp / "run"
            rc, _, err = cli("run", BROKEN / "good.yaml", "--out", run, "--no-progress")
            assert rc == 0, err
            if a == "DAMAGED":
                _damage(run / "checkpoint.npz", exp["damage"])
            a = str(run)
        elif a.startswith("FILE"):
            (tmp / "plain.txt").write_text("x")
            a = str(tmp / "plain.txt") + a[4:]
        elif a == "DANGLING":
            os.symlink(tmp / "nowhere", tmp / "dangling")
            a = str(tmp / "dangling")
        elif a == "OUT":
            a = str(out)
        elif a and (BROKEN / a).exists():
            a = str(BROKEN / a)
        words.append(a)
    return words, out


def check_message(err: str, case: str, exp: dict) -> None:
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {err!r}"
    msg = lines[0]
    file = exp.get("file", case)
    line, key = exp.get("line"), exp.get("key")
    pattern = ""
    if file is not None:
        pattern += re.escape(file) + (f":{line}" if line is not None else "") + ": "
    if key is not None:
        pattern += re.escape(key) + ": "
    assert re.match(r"netsim: error: (\S*/)?" + pattern, msg), (pattern, msg)
    for text in exp.get("contains", ()):
        assert text in msg, (text, msg)
    if exp.get("suggest"):
        assert f"(did you mean '{exp['suggest']}'?)" in msg, msg


@pytest.fixture(scope="module", autouse=True)
def _warm(tmp_path_factory):
    """Imports and registries load once, before any case is timed."""
    from netsim.cli.main import main

    main(["validate", str(BROKEN / "good.yaml"), "--set", "run.steps=1"])
    main(["validate", "foe_plane"])


def _listing(folder: Path) -> set:
    return {p.relative_to(folder) for p in folder.rglob("*")}


def test_corpus_is_complete():
    files = {p.name for p in BROKEN.glob("*.yaml")} - {"expected.yaml", "good.yaml",
                                                       "c_name_escapes.yaml"}
    named = {c for c, e in EXPECTED.items() if "argv" not in e}
    # n_mask_parameter_onto_retina.yaml is run through its config, c_mask_parameter_...
    assert files - {"n_mask_parameter_onto_retina.yaml"} == named
    assert len(EXPECTED) >= 40


@pytest.mark.parametrize(("case", "command"), PARAMS)
def test_broken_more(case, command, cli, tmp_path, monkeypatch):
    exp = EXPECTED[case]
    here = tmp_path / "a" / "b"  # where a run named ../../x would land: inside tmp_path
    here.mkdir(parents=True)
    monkeypatch.chdir(here)
    argv, out = _argv(case, exp, command, tmp_path, cli)
    before = _listing(tmp_path)
    t0 = time.process_time()
    rc, stdout, err = cli(*argv)
    seconds = time.process_time() - t0
    assert rc == 2, (rc, err)
    check_message(err, case, exp)
    assert seconds < SECONDS, f"{seconds:.2f} s of CPU"
    assert not out.exists()
    assert _listing(tmp_path) == before  # nothing written, nothing left half-written
    assert not list(BROKEN.glob(".*.tmp*"))


def test_good_config_is_good(cli, tmp_path):
    rc, out, err = cli("run", BROKEN / "good.yaml", "--out", tmp_path / "ok")
    assert rc == 0, err


def test_billion_laughs_in_a_fresh_process_is_fast(tmp_path):
    # The child's CPU seconds, not wall time: on a loaded machine the wall clock says
    # nothing about whether the aliases were expanded (the timeout still catches a hang).
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = run_subprocess("validate", BROKEN / "n_billion_laughs.yaml", timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert proc.returncode == 2 and "aliases expand" in proc.stderr
    assert len(proc.stderr.splitlines()) == 1
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    assert cpu < 10, cpu  # interpreter start-up included
    assert ROOT.is_dir()
