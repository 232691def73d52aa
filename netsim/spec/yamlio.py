"""YAML in, with the line of every key kept, so errors can name file and line."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from netsim.errors import NetsimError

KeyPath = tuple  # of str | int


@dataclass
class LineMap:
    """Line numbers (1-based) of the keys and items of one YAML document."""

    file: str
    lines: dict[KeyPath, int] = field(default_factory=dict)
    # Paths whose value came from elsewhere (a config's overrides, --set): (file, line).
    origins: dict[KeyPath, tuple[str, int | None]] = field(default_factory=dict)
    # Paths whose line is in another file than ``file`` (a network's ``extends`` base).
    files: dict[KeyPath, str] = field(default_factory=dict)

    def where(self, path: KeyPath) -> tuple[str, int | None]:
        """(file, line) of ``path``, or of its closest ancestor that has one."""
        path = tuple(path)
        for n in range(len(path), -1, -1):
            if path[:n] in self.origins:
                return self.origins[path[:n]]
        while path:
            if path in self.lines:
                return self.files.get(path, self.file), self.lines[path]
            path = path[:-1]
        return self.file, self.lines.get((), None)

    def line(self, path: KeyPath) -> int | None:
        return self.where(path)[1]


def copy_data(data: Any) -> Any:
    """A copy of parsed YAML data: new mappings and lists, the (immutable) scalars shared.

    What :func:`copy.deepcopy` gives for the data :func:`parse_yaml` makes (it makes a
    new object for every alias, so nothing in it is shared), several times faster: a
    network is copied at every load of a variant that ``extends`` it, and a sweep or the
    tests' mutants load thousands.  Other objects are deep-copied.

    Examples
    --------
    >>> data = {"populations": {"p": {"axes": [{"bins": 3}]}}, "name": "n"}
    >>> out = copy_data(data)
    >>> out == data, out["populations"]["p"]["axes"][0] is data["populations"]["p"]["axes"][0]
    (True, False)
    """
    kind = type(data)
    if kind is dict:
        return {k: copy_data(v) for k, v in data.items()}
    if kind is list:
        return [copy_data(v) for v in data]
    if kind in _IMMUTABLE:
        return data
    import copy

    return copy.deepcopy(data)


_IMMUTABLE = frozenset({str, int, float, bool, type(None)})


MERGE_TAG = "tag:yaml.org,2002:merge"


def _walk(node: yaml.Node, path: KeyPath, out: dict) -> Any:
    """Turn a composed node into Python data and record the line of each path.

    Merge keys (``<<: *anchor`` or ``<<: [*a, *b]``) insert the anchored mappings' keys at
    their place; keys written in the mapping itself win, and of several merged mappings the
    first wins (YAML's merge-key rules).  A merged key's line is where the anchor wrote it.
    """
    out.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        explicit = {_key(k, path) for k, _ in node.value if k.tag != MERGE_TAG}
        result: dict = {}
        for key_node, value_node in node.value:
            if key_node.tag == MERGE_TAG:
                for key, key_line, sub in _merged(value_node, path):
                    if key not in explicit and key not in result:
                        out[path + (key,)] = key_line
                        result[key] = _walk(sub, path + (key,), out)
                continue
            key = _key(key_node, path)
            if key in result and key in explicit:
                raise NetsimError("duplicate key", line=key_node.start_mark.line + 1,
                                  key=format_path(path + (key,)))
            out[path + (key,)] = key_node.start_mark.line + 1
            result.pop(key, None)
            result[key] = _walk(value_node, path + (key,), out)
        return result
    if isinstance(node, yaml.SequenceNode):
        return [_walk(item, path + (i,), out) for i, item in enumerate(node.value)]
    return _scalar(node)


def _key(key_node: yaml.Node, path: KeyPath) -> str:
    key = yaml.load(yaml.serialize(key_node), Loader=Loader) if not isinstance(
        key_node, yaml.ScalarNode) else _scalar(key_node)
    if isinstance(key, (dict, list)):
        raise NetsimError("a key must be a plain name, not a mapping or list",
                          line=key_node.start_mark.line + 1, key=format_path(path))
    return str(key)


def _merged(value_node: yaml.Node, path: KeyPath):
    """(key, line, value node) of the mappings a merge key names, first mapping first."""
    sources = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
    for src in sources:
        if not isinstance(src, yaml.MappingNode):
            raise NetsimError("a merge key (<<) takes a mapping or a list of mappings, "
                              "e.g. <<: *anchor", line=src.start_mark.line + 1,
                              key=format_path(path + ("<<",)))
        for key_node, sub in src.value:
            if key_node.tag == MERGE_TAG:  # a merge inside the merged mapping
                yield from _merged(sub, path)
            else:
                yield _key(key_node, path), key_node.start_mark.line + 1, sub


class Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that also reads ``1e-6`` (an exponent without a dot) as a float,
    as YAML 1.2 and JSON do; YAML 1.1 would make it the string ``'1e-6'``."""


Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))

_CONSTRUCTOR = Loader("")


def _scalar(node: yaml.ScalarNode) -> Any:
    return _CONSTRUCTOR.construct_object(node, deep=True)


#: Deepest nesting of mappings and lists a netsim file may have (a network is about 6 deep).
MAX_DEPTH = 100
#: Most values a file may hold once its aliases are expanded (the billion laughs attack
#: expands 1 kB of aliases to 10^9 values).
MAX_NODES = 1_000_000
#: Explicit tags allowed: the YAML core schema's own; any other (``!!python/...``, ``!x``)
#: is refused rather than silently ignored.
#: Most digits a plain integer may have (Python refuses to read more than 4,300).
MAX_DIGITS = 1000
_INT_TEXT = re.compile(r"^[-+]?[0-9_]+$")
CORE_TAGS = tuple(f"tag:yaml.org,2002:{t}" for t in
                  ("str", "int", "float", "bool", "null", "seq", "map"))


def _tag_text(tag: str) -> str:
    return "!!" + tag[len("tag:yaml.org,2002:"):] if tag.startswith("tag:yaml.org,2002:") \
        else tag


def check_bounds(text: str, file: str = "<string>") -> None:
    """Refuse YAML that nests deeper than :data:`MAX_DEPTH`, expands (through aliases) to
    more than :data:`MAX_NODES` values, or carries a tag outside :data:`CORE_TAGS`.

    Runs over the parser's event stream, which is flat, so neither deep nesting nor
    aliases cost more than the text's length; the errors give the line.
    :func:`parse_yaml` makes the same checks on the events it composes, in one pass.

    Examples
    --------
    >>> check_bounds("a: &x [1, 2]\\nb: *x\\n")
    >>> check_bounds("a: " + "[" * 200 + "]" * 200)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: <string>:1: malformed YAML: nesting deeper than 100 levels
    >>> check_bounds("a: !!python/tuple [1, 2]")
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: <string>:1: a: tag '!!python/tuple' is not allowed ...
    """
    _check_flow_depth(text, file)  # before the parser, which is slow on deep [[[...
    checker = _Bounds(file)
    for event in yaml.parse(text, Loader=Loader):
        checker.feed(event)


class _Bounds:
    """The checks of :func:`check_bounds`, fed one parser event at a time."""

    __slots__ = ("file", "sizes", "stack", "total", "path", "line")

    def __init__(self, file: str) -> None:
        self.file = file
        self.sizes: dict[str, int] = {}  # anchor -> values under it, aliases expanded
        self.stack: list[list] = []      # open collections: [anchor, size, is_mapping, n]
        self.total = 0
        self.path: list = []
        self.line: int | None = None

    def _add(self, n: int, node: int | None = None) -> None:
        # n new values in the file; the enclosing collection grows by node (default n).
        self.total += n
        if self.stack:
            self.stack[-1][1] += n if node is None else node
        if self.total > MAX_NODES:
            raise NetsimError(f"malformed YAML: its aliases expand to more than "
                              f"{MAX_NODES:,} values (an alias bomb?)", file=self.file,
                              line=self.line)

    def _here(self) -> str | None:
        return format_path(tuple(p for p in self.path if p is not None)) or None

    def _next_item(self) -> None:
        if self.stack:
            top = self.stack[-1]
            top[3] += 1
            if not top[2]:
                self.path[-1] = top[3]

    def feed(self, event: yaml.Event) -> None:
        stack, path = self.stack, self.path
        line = self.line = event.start_mark.line + 1 if event.start_mark else None
        cls = type(event)
        if cls is yaml.ScalarEvent or cls is yaml.MappingStartEvent or \
                cls is yaml.SequenceStartEvent:
            # A key of a mapping: its value's path follows.
            if stack and stack[-1][2] and stack[-1][3] % 2 == 0:
                path[-1] = event.value if cls is yaml.ScalarEvent else "?"
            tag = event.tag
            if tag is not None and tag != "!" and tag not in CORE_TAGS:
                raise NetsimError(f"tag '{_tag_text(tag)}' is not allowed (netsim files "
                                  "are plain data; remove the tag)", file=self.file,
                                  line=line, key=self._here())
            if cls is yaml.ScalarEvent:
                if not event.style and len(event.value) > MAX_DIGITS and \
                        _INT_TEXT.match(event.value):
                    raise NetsimError(f"a number of {len(event.value.lstrip('+-'))} "
                                      f"digits; expected at most {MAX_DIGITS}",
                                      file=self.file, line=line, key=self._here())
                self._add(1)
                if event.anchor:
                    self.sizes[event.anchor] = 1
                self._next_item()
            else:
                if len(stack) >= MAX_DEPTH:
                    raise NetsimError(f"malformed YAML: nesting deeper than {MAX_DEPTH} "
                                      "levels", file=self.file, line=line)
                mapping = cls is yaml.MappingStartEvent
                stack.append([event.anchor, 0, mapping, 0])
                path.append(None if mapping else 0)
        elif cls is yaml.AliasEvent:
            self._add(self.sizes.get(event.anchor, 1))
            self._next_item()
        elif cls is yaml.MappingEndEvent or cls is yaml.SequenceEndEvent:
            anchor, size, _, _ = stack.pop()
            path.pop()
            self._add(1, size + 1)
            if anchor:
                self.sizes[anchor] = size + 1
            self._next_item()


class _CheckedLoader(Loader):
    """:class:`Loader` whose composer checks every event it takes (:class:`_Bounds`) as it
    takes it: the bounds of :func:`check_bounds` at the cost of one parse."""

    def __init__(self, stream, file: str = "<string>") -> None:
        super().__init__(stream)
        self._bounds = _Bounds(file)

    def get_event(self):
        event = super().get_event()
        self._bounds.feed(event)
        return event


_CParser = getattr(getattr(yaml, "_yaml", None), "CParser", None) \
    if getattr(yaml, "__with_libyaml__", False) else None

if _CParser is not None:
    class _CCheckedLoader(_CParser, Loader):
        """:class:`_CheckedLoader` with libyaml's scanner and parser (PyYAML's C
        extension, about 10x faster): the events are the same, and PyYAML's own composer,
        resolver (with :class:`Loader`'s float rule) and the bounds check take them."""

        def __init__(self, stream, file: str = "<string>") -> None:
            _CParser.__init__(self, stream)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self._bounds = _Bounds(file)

        # PyYAML's composer over libyaml's events (the C class has its own composer,
        # which would take the events without the check).
        check_node = yaml.composer.Composer.check_node
        get_node = yaml.composer.Composer.get_node
        get_single_node = yaml.composer.Composer.get_single_node

        def get_event(self):
            event = _CParser.get_event(self)
            self._bounds.feed(event)
            return event


def _checked_loader(text: str, file: str):
    """The fastest checked loader this PyYAML has (``NETSIM_YAML=python`` forces PyYAML's
    pure-Python parser)."""
    if _CParser is not None and os.environ.get("NETSIM_YAML", "") != "python":
        return _CCheckedLoader(text, file)
    return _CheckedLoader(text, file)


_FLOW = re.compile(r"""'(?:[^']|'')*'|"(?:[^"\\]|\\.)*"|(?:^|(?<=\s))#[^\n]*|[\[\]{}\n]""",
                   re.M)


def _check_flow_depth(text: str, file: str) -> None:
    """Refuse flow collections (``[[[...``) nested deeper than :data:`MAX_DEPTH` from the
    text alone (quoted strings and comments skipped): PyYAML's scanner takes time
    quadratic in that depth."""
    depth, line = 0, 1
    for m in _FLOW.finditer(text):
        c = m.group()
        if c == "\n":
            line += 1
        elif c in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                raise NetsimError(f"malformed YAML: nesting deeper than {MAX_DEPTH} levels",
                                  file=file, line=line)
        elif c in "]}":
            depth = max(0, depth - 1)
        else:
            line += c.count("\n")


def parse_yaml(text: str, file: str = "<string>") -> tuple[Any, LineMap]:
    """Parse one YAML document, returning the data and its :class:`LineMap`.

    Examples
    --------
    >>> data, lines = parse_yaml("a:\\n  b: 1\\n")
    >>> data, lines.line(("a", "b"))
    ({'a': {'b': 1}}, 2)
    """
    try:
        _check_flow_depth(text, file)  # before the parser, which is slow on deep [[[...
        loader = _checked_loader(text, file)
        try:
            node = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark else None
        problem = exc.problem or str(exc)
        raise NetsimError(f"malformed YAML: {problem}", file=file, line=line) from None
    except yaml.YAMLError as exc:
        raise NetsimError(f"malformed YAML: {exc}", file=file) from None
    lm = LineMap(file)
    if node is None:
        return None, lm
    try:
        data = _walk(node, (), lm.lines)
    except NetsimError as exc:
        raise exc.located(file=file) from None
    except yaml.YAMLError as exc:
        raise NetsimError(f"malformed YAML: {exc}", file=file) from None
    except RecursionError:
        raise NetsimError("malformed YAML: an anchor used inside itself (a recursive alias) "
                          "or nesting too deep", file=file) from None
    return data, lm


def load_yaml(path: str | os.PathLike) -> tuple[Any, LineMap]:
    """Read and parse a YAML file; a missing or unreadable file is a :class:`NetsimError`.

    Returns the data and its :class:`LineMap`, as :func:`parse_yaml` does; errors name the
    file (and the line, for malformed YAML).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "net.yaml"
    >>> _ = p.write_text("name: tiny\\nretina: [4, 4]\\n")
    >>> data, lines = load_yaml(p)
    >>> data, lines.line(("retina",))
    ({'name': 'tiny', 'retina': [4, 4]}, 2)
    >>> _ = p.write_text("name: tiny\\nname: again\\n")
    >>> load_yaml(p)
    Traceback (most recent call last):
    ...
    netsim.errors.NetsimError: .../net.yaml:2: name: duplicate key
    """
    p = Path(path)
    if not p.is_file():
        what = "is a directory" if p.is_dir() else "does not exist"
        raise NetsimError(f"file {what}; expected a YAML file", file=str(path))
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise NetsimError(f"cannot read file: {exc}", file=str(path)) from None
    return parse_yaml(text, file=str(path))


def format_path(path: KeyPath) -> str:
    """``("links", "avg", "weights", 0)`` -> ``"links.avg.weights.0"``.

    Examples
    --------
    >>> format_path(("links", "avg", "weights", 0))
    'links.avg.weights.0'
    >>> format_path(())
    ''
    """
    return ".".join(str(p) for p in path)


def parse_path(text: str) -> KeyPath:
    """``"links.avg.weights.0"`` -> ``("links", "avg", "weights", 0)``.

    A part made only of digits becomes an ``int`` (a list index); an empty part is a
    ``ValueError``.

    Examples
    --------
    >>> parse_path("links.avg.weights.0")
    ('links', 'avg', 'weights', 0)
    >>> parse_path("links..avg")
    Traceback (most recent call last):
    ...
    ValueError: 'links..avg' is not a dotted key path like links.avg.weight
    """
    if not text or any(part == "" for part in text.split(".")):
        raise ValueError(f"'{text}' is not a dotted key path like links.avg.weight")
    return tuple(int(p) if p.isdigit() else p for p in text.split("."))


def dump_yaml(data: Any) -> str:
    """Plain YAML for a resolved config (no Python tags, infinities spelled as YAML does).

    Examples
    --------
    >>> import numpy as np
    >>> print(dump_yaml({"retina": (4, 4), "lambda": np.float64(0.5), "max": float("inf"),
    ...                  "populations": {"a": {"fields": ["x", "y"]}}}), end="")
    retina: [4, 4]
    lambda: 0.5
    max: .inf
    populations:
      a:
        fields: [x, y]
    """

    def clean(x):
        if isinstance(x, dict):
            return {str(k): clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        if hasattr(x, "item") and not isinstance(x, (str, bytes)):
            return x.item()
        return x  # safe_dump spells inf and nan as .inf, .nan

    # libyaml's emitter when PyYAML has it (the same text, a third of the time)
    dumper = yaml.CSafeDumper if _CParser is not None and \
        os.environ.get("NETSIM_YAML", "") != "python" else yaml.SafeDumper
    return yaml.dump(clean(data), Dumper=dumper, sort_keys=False, default_flow_style=None,
                     width=100)
