"""Repeated structure written once: foreach, extends and YAML merge keys (netsim.spec.expand).

The shipped rigid-motion networks are written by hand with these constructs; expanded, they
must equal the generated networks they replaced (kept in tests/spec/reference_networks/),
and every error inside a template still names the line the user wrote.
"""

from __future__ import annotations

import pytest
from conftest import ROOT, write

from netsim.errors import NetsimError
from netsim.spec.config import load_config, load_network
from netsim.spec.network import network_from_data
from netsim.spec.yamlio import load_yaml, parse_yaml

RIGID = ("rigid_motion", "rigid_motion_great_circle", "rigid_motion_velocity_pairs")
REFERENCE = ROOT / "tests" / "spec" / "reference_networks"


def _spec_tuple(spec):
    return (spec.name, spec.dtype, spec.retina, dict(spec.populations), dict(spec.links),
            dict(spec.raw))


@pytest.mark.parametrize("name", RIGID)
def test_hand_written_rigid_networks_expand_to_the_generated_ones(name):
    new = load_network(ROOT / "networks" / f"{name}.yaml")
    data, lines = load_yaml(REFERENCE / f"{name}.yaml")
    old = network_from_data(data, lines, str(REFERENCE / f"{name}.yaml"))
    assert _spec_tuple(new) == _spec_tuple(old)
    # Same declaration order of the populations that are not foreach-made.
    assert [p for p in new.populations if not p.startswith("T")] == \
        [p for p in old.populations if not p.startswith("T")]


def test_rigid_networks_are_written_once():
    """No generator script, and the three networks together are under half of the lines
    they expand to (the references; 765 generated lines when they replaced them)."""
    assert not (ROOT / "networks" / "tools").exists()
    total = sum(len((ROOT / "networks" / f"{n}.yaml").read_text().splitlines())
                for n in RIGID)
    reference = sum(len((REFERENCE / f"{n}.yaml").read_text().splitlines()) for n in RIGID)
    assert reference >= 765 and total <= reference // 2


@pytest.mark.parametrize("path", sorted((ROOT / "networks").glob("*.yaml")),
                         ids=lambda p: p.stem)
def test_validate_expand_prints_a_plain_network_that_loads_to_the_same_spec(cli, path,
                                                                           tmp_path):
    rc, out, err = cli("validate", "--expand", path)
    assert rc == 0, err
    body = out.split("\n", 1)[1]  # after the header comment
    assert "foreach" not in body and "extends" not in body and "<k>" not in body
    expanded = write(tmp_path / "expanded.yaml", out)
    again = load_network(expanded)
    assert _spec_tuple(again) == _spec_tuple(load_network(path))


def test_validate_expand_of_a_config_applies_its_overrides(cli):
    rc, out, err = cli("validate", "--expand", ROOT / "configs" / "experiment1.yaml",
                       "--set", "links.Ty_votes.delta=0.25")
    assert rc == 0, err
    data, _ = parse_yaml(out)
    assert data["links"]["Ty_votes"]["delta"] == 0.25
    assert data["links"]["Tx_votes"]["delta"] == 0.5


def test_foreach_takes_the_product_and_keeps_numbers_numbers(tmp_path):
    net = write(tmp_path / "n.yaml", """
        name: grid
        retina: [2, 2]
        populations:
          p_<a>_<b>:
            foreach: {a: [x, y], b: [1, 2, 3]}
            kind: value
            axis: {name: v_<a><b>, range: [0, <b>], bins: 4}
        """)
    spec = load_network(net)
    assert list(spec.populations) == ["p_x_1", "p_x_2", "p_x_3", "p_y_1", "p_y_2", "p_y_3"]
    axis = spec.populations["p_y_3"].axes[0]
    assert axis["name"] == "v_y3" and tuple(axis["range"]) == (0.0, 3.0)


def test_an_error_inside_a_template_names_the_line_the_user_wrote(tmp_path):
    net = write(tmp_path / "n.yaml", """
        name: bad
        retina: [2, 2]
        populations:
          q:
            kind: value
            axis: {name: q, range: [0, 1], bins: 3}
          T<k>:
            foreach: {k: [x, y]}
            kind: value
            axis:
              name: v_<k>
              range: [0, 1]
              bins: 0
        """)
    with pytest.raises(NetsimError) as exc:
        load_network(net)
    assert exc.value.file == str(net)
    assert exc.value.line == 13
    assert exc.value.key == "populations.Tx.axis.bins"


@pytest.mark.parametrize("entry, words, line", [
    ("  T:\n    foreach: {k: [x, y]}\n    kind: value\n", "must contain <k>", 4),
    ("  T<k>:\n    foreach: {k: []}\n    kind: value\n", "non-empty list", 5),
    ("  T<k>:\n    foreach: [x, y]\n    kind: value\n", "mapping of variables", 5),
    ("  T<k>:\n    foreach: {k: [x, 'a b']}\n    kind: value\n", "not a name", 4),
    ("  T<k>:\n    foreach: {k: [x, x]}\n    kind: value\n", "two entries named 'Tx'", 4),
    ("  T<k>:\n    foreach: {k: [[1]]}\n    kind: value\n", "a name or a number", 5),
    (f"  T<i><j>:\n    foreach: {{i: {list(range(10))}, j: {list(range(1001))}}}\n"
     f"    kind: value\n", "at most 10,000", 5),
])
def test_foreach_mistakes_are_one_line_errors_at_the_users_line(tmp_path, entry, words, line):
    net = tmp_path / "n.yaml"
    net.write_text("name: bad\nretina: [2, 2]\npopulations:\n" + entry +
                   "    axis: {name: a, range: [0, 1], bins: 2}\n")
    with pytest.raises(NetsimError, match=words) as exc:
        load_network(net)
    assert (exc.value.file, exc.value.line) == (str(net), line)


def test_merge_keys_explicit_keys_win_and_lines_point_at_the_anchor():
    data, lines = parse_yaml(
        "base: &b {kind: value, doc: from the anchor}\n"
        "p:\n"
        "  <<: *b\n"
        "  doc: mine\n"
        "q:\n"
        "  <<: [{x: 1}, {x: 2, y: 3}]\n")
    assert data["p"] == {"kind": "value", "doc": "mine"}
    assert data["q"] == {"x": 1, "y": 3}
    assert lines.line(("p", "kind")) == 1 and lines.line(("p", "doc")) == 4


def test_merge_key_on_a_scalar_is_a_user_error():
    with pytest.raises(NetsimError, match="merge key") as exc:
        parse_yaml("a: 1\np:\n  <<: 5\n", file="m.yaml")
    assert exc.value.line == 3


def test_a_duplicate_key_beside_a_merge_is_still_refused():
    with pytest.raises(NetsimError, match="duplicate key"):
        parse_yaml("b: &b {x: 1}\np:\n  <<: *b\n  y: 1\n  y: 2\n")


def _base(tmp_path):
    return write(tmp_path / "base.yaml", """
        name: base
        retina: [3, 3]
        populations:
          image: {kind: retinotopic, fields: [i]}
          out:
            kind: retinotopic
            fields: [potential, output]
            unit: {function: threshold, theta: 0.5}
            sites: {input: {function: sum}}
        links:
          feed: {kind: one_to_one, from: image, fields: [i], to: out.input}
        """)


def test_extends_replaces_entries_whole_adds_and_removes(tmp_path):
    _base(tmp_path)
    variant = write(tmp_path / "variant.yaml", """
        extends: base.yaml
        name: variant
        populations:
          out:
            kind: retinotopic
            fields: [potential, output]
            unit: {function: threshold, theta: 0.25}
            sites: {input: {function: max}}
          extra: {kind: retinotopic, fields: [e]}
        links:
          feed: null
          feed2: {kind: one_to_one, from: extra, fields: [e], to: out.input}
        """)
    spec = load_network(variant)
    assert spec.name == "variant" and spec.retina == (3, 3)
    assert list(spec.populations) == ["image", "out", "extra"]
    assert spec.populations["out"].unit.params["theta"] == 0.25
    assert spec.populations["out"].sites["input"] == "max"
    assert list(spec.links) == ["feed2"]


def test_an_error_in_the_base_names_the_base_file(tmp_path):
    base = _base(tmp_path)
    base.write_text(base.read_text().replace("theta: 0.5", "theta: high"))
    variant = write(tmp_path / "variant.yaml", "extends: base.yaml\nname: variant\n")
    with pytest.raises(NetsimError) as exc:
        load_network(variant)
    assert exc.value.file == str(base)
    assert exc.value.line == 8 and exc.value.key == "populations.out.unit.theta"


def test_an_error_in_the_extension_names_the_extension(tmp_path):
    _base(tmp_path)
    variant = write(tmp_path / "variant.yaml", """
        extends: base.yaml
        name: variant
        links:
          feed: {kind: one_to_one, from: imagee, fields: [i], to: out.input}
        """)
    with pytest.raises(NetsimError, match="did you mean 'image'") as exc:
        load_network(variant)
    assert (exc.value.file, exc.value.line) == (str(variant), 4)


@pytest.mark.parametrize("text, words", [
    ("extends: nowhere.yaml\nname: v\n", "not found"),
    ("extends: variant.yaml\nname: v\n", "in a circle"),
    ("extends: [base.yaml]\nname: v\n", "path of a network file"),
    ("extends: base.yaml\nname: v\nlinks: {nothing: null}\n", "has no link 'nothing'"),
])
def test_extends_mistakes_are_one_line_errors(tmp_path, text, words):
    _base(tmp_path)
    variant = write(tmp_path / "variant.yaml", text)
    with pytest.raises(NetsimError, match=words) as exc:
        load_network(variant)
    assert exc.value.file == str(variant) and "\n" not in exc.value.one_line()


def test_extends_in_a_circle_of_two_files(tmp_path):
    write(tmp_path / "a.yaml", "extends: b.yaml\nname: a\n")
    write(tmp_path / "b.yaml", "extends: a.yaml\nname: b\n")
    with pytest.raises(NetsimError, match="in a circle"):
        load_network(tmp_path / "a.yaml")


def test_a_base_read_again_is_the_file_as_it_is_now(tmp_path):
    """Expanded bases are kept between loads (netsim.spec.expand._BASES): a base changed
    on disk, even to the same size at once, is read again; its base's change too; an
    error in it is reported on every load; and no load sees another's edits."""
    base = _base(tmp_path)
    write(tmp_path / "mid.yaml", "extends: base.yaml\nname: mid\n")
    variant = write(tmp_path / "variant.yaml", "extends: mid.yaml\nname: variant\n")
    assert load_network(variant).populations["out"].unit.params["theta"] == 0.5
    base.write_text(base.read_text().replace("theta: 0.5", "theta: 0.7"))  # same size
    assert load_network(variant).populations["out"].unit.params["theta"] == 0.7
    base.write_text(base.read_text().replace("theta: 0.7", "theta: high"))
    for _ in range(2):
        with pytest.raises(NetsimError) as exc:
            load_network(variant)
        assert exc.value.file == str(base)
    base.write_text(base.read_text().replace("theta: high", "theta: 0.5"))
    first, _ = network_data(variant)
    first["populations"]["out"]["unit"]["theta"] = 99.0  # a caller editing its copy
    again, _ = network_data(variant)
    assert again["populations"]["out"]["unit"]["theta"] == 0.5
    assert again == network_data(variant, cached=False)[0]


def network_data(path, cached=True):
    """The expanded data of a network file (with ``cached=False``, the bases read afresh)."""
    from netsim.spec import expand

    data, lines = load_yaml(path)
    if not cached:
        expand._BASES.clear()
    return expand.expand_network(data, lines, str(path))


def test_set_reaches_entries_that_foreach_made():
    exp = load_config(ROOT / "configs" / "experiment1.yaml", ["links.Tz_votes.delta=0.25"])
    assert exp.network.links["Tz_votes"].params["delta"] == 0.25
    assert exp.network.links["Tx_votes"].params["delta"] == 0.5


def test_a_config_picks_a_variant_by_path_and_gets_its_relation():
    exp = load_config(ROOT / "configs" / "experiment1.yaml",
                      ["network=../networks/rigid_motion_great_circle.yaml"])
    assert exp.network.links["omega_votes"].params["relation"] == "rotation_axis_great_circle"
    assert exp.network.links["Ty_frames_votes"].params["relation"] == \
        "rigid_translation_component"
