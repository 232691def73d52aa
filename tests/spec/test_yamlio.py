"""YAML as netsim reads it: YAML 1.2 numbers, and malformed input (a recursive alias) as a
one-line user error.
"""

from __future__ import annotations

from conftest import hs_config, write

from netsim.spec.config import load_config


def test_recursive_yaml_alias_is_a_user_error(cli, tmp_path):
    path = write(tmp_path / "rec.yaml", "populations: &x\n  a: *x\n")
    rc, _, err = cli("validate", path)
    assert rc == 2 and len(err.splitlines()) == 1 and "recursive alias" in err
    assert err.startswith(f"netsim: error: {path}: malformed YAML")


def test_exponent_without_a_dot_is_a_number(tmp_path):
    """YAML 1.1 reads ``1e-6`` as a string; netsim reads it as YAML 1.2 and JSON do."""
    from netsim.spec.config import parse_set
    from netsim.spec.yamlio import parse_yaml

    data, _ = parse_yaml("a: 1e-6\nb: -2E3\nc: .5e1\nd: e1\ne: '1e-6'\nf: 12\n")
    assert data == {"a": 1e-6, "b": -2000.0, "c": 5.0, "d": "e1", "e": "1e-6", "f": 12}
    assert parse_set("run.settle_tol=1e-6") == (("run", "settle_tol"), 1e-6)
    exp = load_config(hs_config(tmp_path, "overrides: {populations.flow.unit.lambda: 5e-1}"),
                      ["run.settle_tol=1e-6"])
    assert exp.config["run"]["settle_tol"] == 1e-6
    assert exp.network.populations["flow"].unit.params["lambda"] == 0.5
