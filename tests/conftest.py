"""Shared helpers: the repository root, an in-process CLI runner, test unit functions, tiny
networks written as YAML, the kitchen-sink config and finished runs.

The only conftest under tests/ (the subject folders have none: modules named ``conftest``
would collide); test files import what they need with ``from conftest import ...``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

from netsim.registry import unit_function
from netsim.spec.schema import Scalar

ROOT = Path(__file__).resolve().parents[1]

# A shell that starts the tests in the background (`pytest &`, some CI runners) hands them
# SIGINT ignored, and an ignored signal stays ignored across exec: the Ctrl-C tests' own
# interrupts (and their subprocesses') would then do nothing.  Give the tests Python's
# ordinary Ctrl-C, as a terminal would.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
NETSIM = [sys.executable, "-m", "netsim.cli.main"]


def write(path: Path, text: str) -> Path:
    """Write dedented ``text`` to ``path`` (parents created) and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


@pytest.fixture
def cli(capsys):
    """``cli(*argv) -> (exit code, stdout, stderr)``, running ``netsim`` in-process."""
    from netsim.cli.main import main

    def run(*argv):
        capsys.readouterr()
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse usage errors
            rc = exc.code
        out, err = capsys.readouterr()
        return rc, out, err

    return run


def run_subprocess(*argv, cwd=ROOT, timeout=120) -> subprocess.CompletedProcess:
    """``netsim ARGV`` in a fresh interpreter (the real exit code and stderr)."""
    env = {**os.environ, "PYTHONWARNINGS": "ignore"}
    return subprocess.run([*NETSIM, *map(str, argv)], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout, env=env)


def load_npz(path) -> dict:
    """Every array of an ``.npz`` file, read eagerly."""
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def meta(ckpt: dict) -> dict:
    """The JSON ``meta`` record of a checkpoint read by :func:`load_npz`."""
    return json.loads(str(ckpt["meta"]))


def assert_same_npz(a, b) -> None:
    """Two ``.npz`` files hold the same keys and bit-identical arrays."""
    a, b = load_npz(a), load_npz(b)
    assert set(a) == set(b)
    for k in a:
        assert np.array_equal(a[k], b[k]), k


def small_image_sequence():
    """Two 10 x 10 frames with flow 0.5, depth 3 and a focal length of 250."""
    from netsim.stimuli import ImageSequence

    return ImageSequence(
        np.arange(2 * 10 * 10, dtype=float).reshape(2, 10, 10),
        flow=np.full((1, 10, 10, 2), 0.5),
        depth=np.full((2, 10, 10), 3.0),
        focal_length=250.0,
    )


# ----------------------------------------------------------- tiny networks in YAML


def make_sim(tmp_path, text: str, *, probes=(), seed: int = 0, name="net.yaml"):
    """Write a network file, load, build and return a simulator at step 0."""
    from netsim.builder.builder import build
    from netsim.simulate import Simulator
    from netsim.spec.config import load_network

    path = write(tmp_path / name, text)
    return Simulator(build(load_network(path)), seed=seed, probes=probes)


def set_field(sim, pop: str, field: str, value) -> None:
    """Set one field of a population's current state."""
    p = sim.model.populations[pop]
    p.state[p.index[field]] = value


def out(sim, pop: str, field: str = "output") -> np.ndarray:
    """A copy of one field of a population's current state."""
    return np.array(sim[pop].field(field))


def dump(data: dict) -> str:
    """A network given as a dict, as YAML text."""
    return yaml.safe_dump(data, sort_keys=False)


AVG8 = ([[-1, 0], [1, 0], [0, -1], [0, 1], [-1, -1], [-1, 1], [1, -1], [1, 1]],
        [1 / 6] * 4 + [1 / 12] * 4)


def mask_net(rule: str) -> str:
    """x -> y (a mean over the 8-neighbour Horn-Schunck stencil AVG8) with a mask link from
    ``marks`` cutting those links by ``rule``, on a 6 x 7 retina."""
    offsets, weights = AVG8
    return dump({
        "name": "masked", "retina": [6, 7],
        "populations": {
            "x": {"kind": "retinotopic", "fields": ["output"]},
            "marks": {"kind": "retinotopic", "fields": ["output"]},
            "y": {"kind": "retinotopic", "fields": ["output"], "unit": {"function": "test_copy"},
                  "sites": {"input": {"function": "mean"}}},
        },
        "links": {
            "avg": {"kind": "stencil", "from": "x", "to": "y.input", "offsets": offsets,
                    "weights": weights},
            "cut": {"kind": "mask", "from": "marks", "to": "avg", "rule": rule},
        }})


def line_network(shape, theta, sampling="bins"):
    """An edges -> lines network voting by line_through_point (relations and kernels tests),
    in hough_line's layout: r centres -D..D (step 1), D = ceil(hypot(H, W)); its thetas."""
    offset = int(np.ceil(np.hypot(*shape)))
    from netsim.spec.network import network_from_data

    return network_from_data({"name": "lines", "retina": list(shape), "populations": {
        "edges": {"kind": "retinotopic", "fields": ["edge"]},
        "lines": {"kind": "parameter", "axes": [
            {"name": "r", "range": [-offset, offset], "bins": 2 * offset + 1},
            {"name": "theta", "range": [float(theta[0]), float(theta[-1])],
             "bins": len(theta)}],
            "unit": {"function": "accumulator", "normalise": False},
            "sites": {"votes": {"function": "sum"}}}},
        "links": {"votes": {"kind": "constraint", "from": "edges", "to": "lines.votes",
                            "relation": "line_through_point", "weight": "edge",
                            "delta": 0.5, "rounding": "half_away",
                            "params": {"sampling": sampling}}}})


# ----------------------------------------------------------- unit functions for tests


@unit_function("test_copy", fields=("output",), sites=("input",), stateless=True)
def _copy(ctx):
    """Output = the value of site ``input`` (its first field)."""
    ctx.out[ctx.index("output")] = ctx.site("input")[0]


@unit_function("test_noise", fields=("output",),
               params={"scale": Scalar("float", default=1.0)})
def _noise(ctx):
    """Output = 0.5 * previous output + scale * N(0, 1) from the simulator's generator
    (+ the sum of any sites): a stateful unit whose bits depend on the seed."""
    i = ctx.index("output")
    x = 0.5 * ctx.prev[i] + ctx.params["scale"] * ctx.rng.standard_normal(ctx.pop.shape)
    if ctx.pop.sites:
        x = x + ctx.total_input()
    ctx.out[i] = x


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


KITCHEN_SINK_NETWORK = """
# Horn-Schunck whose smoothing links a random mask cuts every step: the state depends on
# the seed (test_noise), the input schedule (frames advance every 20 steps), a mask's
# enabled bits and the derivative cache, so a checkpoint must hold all of them.
name: kitchen_sink
retina: input
populations:
  image: {kind: retinotopic, fields: [f0, f1]}
  gradient:
    kind: retinotopic
    fields: [fx, fy, ft]
    unit: {function: brightness_derivatives, variant: modified, sigma: 1.0}
    sites: {frames: {function: sum}}
  flow:
    kind: retinotopic
    fields: [u, v]
    unit: {function: horn_schunck, lambda: 2.0}
    sites: {avg: {function: mean}, grad: {function: sum}}
  noise:
    kind: retinotopic
    fields: [output]
    unit: {function: test_noise, scale: 1.0}
  marks:
    kind: retinotopic
    unit: {function: threshold, theta: 1.2}
    sites: {input: {function: sum}}
links:
  frames_in: {kind: one_to_one, from: image, fields: [f0, f1], to: gradient.frames}
  grad_in: {kind: one_to_one, from: gradient, fields: [fx, fy, ft], to: flow.grad}
  avg:
    kind: stencil
    from: flow
    fields: [u, v]
    to: flow.avg
    offsets: [[-1, 0], [1, 0], [0, -1], [0, 1], [-1, -1], [-1, 1], [1, -1], [1, 1]]
    weights: [1/6, 1/6, 1/6, 1/6, 1/12, 1/12, 1/12, 1/12]
  noise_in: {kind: one_to_one, from: noise, to: marks.input}
  cut: {kind: mask, from: marks, to: avg, rule: same}
"""

KITCHEN_SINK_CONFIG = """
network: kitchen_sink.yaml
seed: 7
stimulus: {kind: sinusoid2, shape: [20, 24], n_frames: 4}
input: {population: image, fields: [f0, f1], every: 20}
run: {steps: 50, progress: false}
probes:
  - {population: flow, fields: [u], every: 5}
  - {population: marks, every: 7}
metrics: {population: flow, border: 2}
"""


@pytest.fixture
def kitchen_sink(tmp_path) -> Path:
    """A config (in tmp_path) exercising rng, schedule, masks and probes; 50 steps."""
    write(tmp_path / "kitchen_sink.yaml", KITCHEN_SINK_NETWORK)
    return write(tmp_path / "kitchen_sink_config.yaml", KITCHEN_SINK_CONFIG)


@pytest.fixture
def finished_run(cli, kitchen_sink, tmp_path) -> Path:
    """The run directory of the kitchen-sink config after its 50 steps."""
    d = tmp_path / "done"
    rc, out, err = cli("run", kitchen_sink, "--out", d)
    assert rc == 0, err
    return d


HS = (ROOT / "networks/horn_schunck.yaml").as_posix()


def hs_config(tmp_path, extra: str = "") -> str:
    """A 3-step Horn-Schunck config on a 24 x 24 square (in tmp_path); ``extra`` adds keys."""
    return str(write(tmp_path / "hs.yaml", f"""
        network: {HS}
        stimulus: {{kind: square, shape: [24, 24], side: 8, n_frames: 3}}
        input: {{population: image, fields: [f0, f1]}}
        run: {{steps: 3, progress: false}}
        {extra}
        """))


@pytest.fixture
def hs_run(cli, tmp_path) -> Path:
    """The run directory of :func:`hs_config` after its 3 steps."""
    d = tmp_path / "run"
    rc, out, err = cli("run", hs_config(tmp_path), "--out", d)
    assert rc == 0, err
    return d
