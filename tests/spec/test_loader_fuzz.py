"""Random mutations of the shipped YAML either load or raise NetsimError, never anything
else: deleted keys, values of the wrong type, unknown keys, misspelt keys, random text,
truncated or spliced text, bad ``--set`` items.  A config that loads is also built and
given its stimulus (``simulator_for``) when that is cheap.
"""

from __future__ import annotations

import atexit
import copy
import inspect
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml
from conftest import ROOT
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from netsim.errors import NetsimError
from netsim.experiment import simulator_for
from netsim.spec.config import load_config, load_network
from netsim.stimuli import STIMULI

# Snapshots of the shipped files, read once: the strategy must not see them change.
NETWORKS = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "networks").glob(
    "*.yaml"))}
CONFIGS = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "configs").glob(
    "*.yaml"))}
SETTINGS = settings(max_examples=120, deadline=None, derandomize=False,
                    suppress_health_check=[HealthCheck.too_slow])

# A private copy of networks/ and configs/ so that relative network paths resolve and
# nothing in the repository is ever written.
_WORK = Path(tempfile.mkdtemp(prefix="netsim-fuzz-"))
shutil.copytree(ROOT / "networks", _WORK / "networks")
shutil.copytree(ROOT / "configs", _WORK / "configs")
atexit.register(shutil.rmtree, _WORK, ignore_errors=True)

TINY = {"size": 32, "shape": [24, 24]}


def _tiny(data: dict) -> dict:
    """The config with a small stimulus (where its generator takes a size or shape), so
    that building it stays cheap."""
    data = copy.deepcopy(data)
    st_ = data.get("stimulus")
    if isinstance(st_, dict) and st_.get("kind") in STIMULI:
        names = inspect.signature(STIMULI[st_["kind"]]).parameters
        st_.update({k: v for k, v in TINY.items() if k in names})
    return data


SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 300),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from([".nan", "-.inf", "1/0", "1/6", "0/0", "-1", "0", "input", "sum", "mean",
                     "original", "modified", "retinotopic", "stencil", "image.f0", "a.b.c",
                     "flow.avg", "~", "null", "yes"]),
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=3),
    st.lists(st.lists(st.integers(-2, 3), max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=6), SCALARS, max_size=2),
)
NOISE = st.text(alphabet=st.sampled_from(list("ab01:-[]{},#&*!|>'\"\t \n.=%@`")),
                min_size=1, max_size=12)


def _paths(tree, prefix=()):
    yield prefix
    if isinstance(tree, dict):
        for k, v in tree.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(tree, list):
        for i, v in enumerate(tree):
            yield from _paths(v, prefix + (i,))


def _get(tree, path):
    for p in path:
        tree = tree[p]
    return tree


KINDS = ("delete", "replace", "insert", "rename", "copy", "truncate", "splice", "drop_line",
         "duplicate_line")
#: One mutation: (kind, two free integers that pick a place, a value, a random text).
MUTATION = st.tuples(st.sampled_from(KINDS), st.integers(0, 10**6), st.integers(0, 10**6),
                     VALUES, NOISE)


def mutations(files: dict):
    """(file name, one or two mutations): plain data, applied by :func:`mutate`."""
    return st.tuples(st.sampled_from(sorted(files)), st.lists(MUTATION, min_size=1,
                                                               max_size=2))


def mutate(files: dict, plan, config: bool) -> str:
    """The text of the chosen file after the plan's mutations (a pure function of them)."""
    name, steps = plan
    text = files[name]
    data = yaml.safe_load(text)
    if config:
        data = _tiny(data)
        text = yaml.safe_dump(data, sort_keys=False)
    for kind, a, b, value, noise in steps:
        if kind in ("truncate", "splice", "drop_line", "duplicate_line"):
            lines = text.splitlines(keepends=True)
            if kind == "truncate":
                text = text[:a % (len(text) + 1)]
            elif kind == "splice":
                at = a % (len(text) + 1)
                text = text[:at] + noise + text[at:]
            elif lines:
                i = a % len(lines)
                lines[i:i + 1] = [] if kind == "drop_line" else [lines[i], lines[i]]
                text = "".join(lines)
            try:
                data = yaml.safe_load(text)
            except yaml.YAMLError:
                return text  # malformed YAML is a fine input; stop mutating
            continue
        if not isinstance(data, (dict, list)):
            break
        paths = list(_paths(data))
        inner = paths[1:] or paths
        target = inner[a % len(inner)]
        value = copy.deepcopy(value)
        if kind == "delete" and target:
            del _get(data, target[:-1])[target[-1]]
        elif kind == "replace" and target:
            _get(data, target[:-1])[target[-1]] = value
        elif kind == "copy" and target:
            source = paths[b % len(paths)]
            _get(data, target[:-1])[target[-1]] = copy.deepcopy(_get(data, source))
        else:
            node = _get(data, target)
            if isinstance(node, dict) and node:
                keys = list(node)
                if kind == "rename":
                    key = keys[b % len(keys)]
                    k = str(key)
                    i = b % max(1, len(k))
                    node[k[:i] + k[i + 1:] + ("", "s", "_x")[a % 3]] = node.pop(key)
                else:
                    node[noise.strip() or "x"] = value
            elif isinstance(node, list):
                node.append(value)
        text = yaml.safe_dump(data, sort_keys=False)
    return text


LIMITS = {"size": 300, "shape": 300, "n_frames": 20, "n_points": 5000}


def _cheap(exp) -> bool:
    """Whether building the config's network and stimulus costs little."""
    stim = exp.config["stimulus"] or {}

    def small(v, limit):
        if isinstance(v, bool) or v is None or isinstance(v, str):
            return True
        if isinstance(v, (int, float)):
            return abs(v) <= limit
        if isinstance(v, (list, tuple)):
            return len(v) <= 3 and all(small(x, limit) for x in v)
        return False

    if not all(small(stim.get(k), n) for k, n in LIMITS.items()):
        return False
    if exp.config["limits"]["max_bytes"] > 2 * 1024**3:
        return False
    try:
        return exp.network.state_bytes((300, 300)) < 200e6
    except ValueError:
        return True


def _check_error(exc: NetsimError, *, from_file: bool = True) -> None:
    """One line, a message, and (for a file's mistakes) the file it is in."""
    assert "\n" not in exc.one_line()
    assert exc.message
    if from_file:
        assert exc.file, exc.one_line()


@SETTINGS
@given(plan=mutations(NETWORKS))
def test_mutated_networks_load_or_raise_netsim_error(plan):
    text = mutate(NETWORKS, plan, config=False)
    path = _WORK / "networks" / "_fuzz.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        load_network(path)
    except NetsimError as exc:
        _check_error(exc)


@SETTINGS
@given(plan=mutations(CONFIGS))
def test_mutated_configs_load_or_raise_netsim_error(plan):
    text = mutate(CONFIGS, plan, config=True)
    path = _WORK / "configs" / "_fuzz.yaml"
    path.write_text(text, encoding="utf-8")
    try:
        exp = load_config(path)
        if _cheap(exp):
            sim = simulator_for(exp)
            sim.step(2)
    except NetsimError as exc:
        _check_error(exc)


SET_KEYS = st.sampled_from([
    "seed", "run.steps", "run.settle_tol", "stimulus.kind", "stimulus.shape", "stimulus.n_frames",
    "input.population", "input.fields", "input.every", "probes.0.every", "metrics.border",
    "limits.max_bytes", "retina", "dtype", "populations.flow.unit.lambda",
    "populations.gradient.unit.variant", "populations.flow.fields", "populations.image.kind",
    "links.avg.weights", "links.avg.offsets", "links.avg.weights.0", "links.grad_in.from",
    "links.avg.kind", "populations.flow.sites.avg.function", "links.new", "populations.new",
    "run", "stimulus", "network", "overrides",
])


@pytest.mark.parametrize("config", ["hs_sinusoid1.yaml", "hs_camera_zoom.yaml"])
@SETTINGS
@given(key=st.one_of(SET_KEYS, st.text(max_size=15)),
       sep=st.sampled_from(["=", "=", "=", "", "==", " = "]),
       value=st.one_of(st.text(max_size=15), VALUES.map(lambda v: yaml.safe_dump(
           v, default_flow_style=True).strip().removesuffix("...").strip())))
def test_random_set_items_load_or_raise_netsim_error(config, key, sep, value):
    item = f"{key}{sep}{value}"
    try:
        exp = load_config(_WORK / "configs" / config, ["stimulus.shape=[24, 24]"
                                                       if "sinusoid" in config
                                                       else "stimulus.size=32", item])
        if _cheap(exp):
            simulator_for(exp).step(2)
    except NetsimError as exc:
        _check_error(exc, from_file=False)
        assert exc.file or exc.key  # a file, or "--set" / the key path
