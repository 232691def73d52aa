"""Repeated structure written once: ``foreach`` entries and networks that ``extends`` another.

Two constructs, both resolved on the parsed data before validation, so every later check
sees plain populations and links and every error still names the line the user wrote:

``foreach``
    A population or link entry with a ``foreach`` mapping of variables to lists of values
    stands for one entry per combination of values (the product, in order).  ``<var>``
    in the entry's name and in any string inside it is replaced by the value; a string
    that is exactly ``<var>`` takes the value itself (a number stays a number)::

        T<k>_votes:
          foreach: {k: [x, y, z]}
          kind: constraint
          to: T<k>.votes
          params: {component: <k>}

    expands to ``Tx_votes``, ``Ty_votes``, ``Tz_votes``.  ``<`` and ``>`` need no quoting
    in YAML's flow style (``{name: v_T<k>}``), which braces would.

``extends``
    A network file whose top level has ``extends: BASE.yaml`` (read from the file's folder)
    is the base network, expanded, with this file's entries laid over it: a population or
    link entry replaces the base's entry of that name whole (or adds one), ``null`` removes
    one, and any other top-level key replaces the base's.  A variant that differs in one
    relation is that link written again, not a copy of the network.

YAML's own anchors and merge keys (``<<: *anchor``) are read by :mod:`netsim.spec.yamlio`.
``netsim validate --expand`` prints the result.
"""

from __future__ import annotations

import hashlib
import itertools
import re
from pathlib import Path
from typing import Any

from netsim.errors import NetsimError
from netsim.spec.yamlio import KeyPath, LineMap, copy_data, format_path, load_yaml

#: The mappings whose entries may carry ``foreach``.
SECTIONS = ("populations", "links")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_MAX_ENTRIES = 10_000  # entries one foreach may make: a typo should not make a billion


def expand_network(data: Any, lines: LineMap | None = None, file: str | None = None,
                   _seen: tuple[str, ...] = ()) -> tuple[Any, LineMap | None]:
    """Resolve ``extends`` and ``foreach`` in a parsed network; return ``(data, lines)``.

    ``data`` is not modified.  ``lines`` (from :func:`netsim.spec.yamlio.parse_yaml`) is
    carried over so that an expanded key's line is the line of the template it came from,
    and a key taken from an ``extends`` base names the base file.

    Examples
    --------
    >>> data = {"name": "n", "populations": {"p<i>": {"foreach": {"i": [1, 2]},
    ...     "kind": "value", "axis": {"name": "a<i>", "range": [0, "<i>"], "bins": 3}}}}
    >>> out, _ = expand_network(data)
    >>> out["populations"]["p2"]["axis"]
    {'name': 'a2', 'range': [0, 2], 'bins': 3}
    >>> list(out["populations"])
    ['p1', 'p2']
    """
    if lines is None:  # no line numbers to carry: work on an empty map, give None back
        data, lm = expand_network(data, LineMap(file or ""), file, _seen)
        return data, None
    if not isinstance(data, dict):
        return data, lines
    data = copy_data(data)
    out_lines = LineMap(lines.file, {}, dict(lines.origins), dict(lines.files))
    base_ref = data.pop("extends", None)
    # The paths of each entry, (section, name) -> its paths, found in one pass: a scan of
    # every line per entry was quadratic in a large network's entries (the combined
    # networks: most of their loading time).
    entries: dict[KeyPath, list[KeyPath]] = {}
    for p in lines.lines:
        if len(p) >= 2 and p[0] in SECTIONS:
            entries.setdefault(p[:2], []).append(p)
    for section in SECTIONS:
        if isinstance(data.get(section), dict):
            data[section] = _expand_section(data[section], (section,), lines, out_lines,
                                            entries)
    _copy_other_lines(data, lines, out_lines)
    if base_ref is None:
        return data, out_lines
    return _extend(data, out_lines, base_ref, lines, file, _seen)


# ----------------------------------------------------------------------------- foreach


def _expand_section(section: dict, path: KeyPath, lines: LineMap, out: LineMap,
                    entries: dict[KeyPath, list[KeyPath]]) -> dict:
    result: dict = {}
    for name, entry in section.items():
        epath = path + (name,)
        if not (isinstance(entry, dict) and "foreach" in entry):
            _add(result, name, entry, epath, lines)
            _copy_lines(lines, entries.get(epath, ()), epath, out, epath)
            continue
        for values in _combinations(entry["foreach"], name, epath, lines):
            body = {k: v for k, v in entry.items() if k != "foreach"}
            new_name = _substitute(name, values)
            if not isinstance(new_name, str) or not _NAME.match(new_name):
                raise _error(lines, epath, f"'{name}' expands to '{new_name}', not a name "
                             f"of letters, digits and _")
            new_path = path + (new_name,)
            _add(result, new_name, _substitute(body, values), new_path, lines, template=name)
            _copy_lines(lines, entries.get(epath, ()), epath, out, new_path, values)
    return result


def _combinations(spec: Any, name: str, epath: KeyPath, lines: LineMap) -> list[dict]:
    fpath = epath + ("foreach",)
    if not isinstance(spec, dict) or not spec:
        raise _error(lines, fpath, f"expected a mapping of variables to lists of values, "
                     f"e.g. foreach: {{k: [x, y, z]}}; found {spec!r}")
    for var, values in spec.items():
        if not _NAME.match(str(var)):
            raise _error(lines, fpath + (var,), "a foreach variable is a name of letters, "
                         "digits and _")
        if not isinstance(values, list) or not values:
            raise _error(lines, fpath + (var,), f"expected a non-empty list of values, "
                         f"found {values!r}")
        for i, v in enumerate(values):
            if isinstance(v, (dict, list)) or v is None:
                raise _error(lines, fpath + (var, i), f"a foreach value is a name or a "
                             f"number, found {v!r}")
        if f"<{var}>" not in name:
            raise _error(lines, epath, f"the name '{name}' must contain <{var}>, or every "
                         f"entry that foreach makes would have the same name")
    total = 1
    for values in spec.values():
        total *= len(values)
    if total > _MAX_ENTRIES:
        raise _error(lines, fpath, f"foreach makes {total:,} entries; at most "
                     f"{_MAX_ENTRIES:,}")
    names = list(spec)
    return [dict(zip(names, combo)) for combo in itertools.product(*spec.values())]


def _substitute(x: Any, values: dict) -> Any:
    if isinstance(x, str):
        if "<" not in x:  # most strings: every mutant of a network expands its entries
            return x
        for var, value in values.items():
            if x == f"<{var}>":
                return value
        for var, value in values.items():
            x = x.replace(f"<{var}>", str(value))
        return x
    if isinstance(x, dict):
        return {_substitute(k, values): _substitute(v, values) for k, v in x.items()}
    if isinstance(x, list):
        return [_substitute(v, values) for v in x]
    return x


def _add(result: dict, name: str, entry: Any, path: KeyPath, lines: LineMap,
         template: str | None = None) -> None:
    if name in result:
        how = f" (made by foreach of '{template}')" if template else ""
        raise _error(lines, path[:-1] + ((template or name),),
                     f"two entries named '{name}'{how}")
    result[name] = entry


# ----------------------------------------------------------------------------- extends


def _extend(data: dict, lines: LineMap, base_ref: Any, src_lines: LineMap, file: str | None,
            seen: tuple[str, ...]) -> tuple[dict, LineMap]:
    here = Path(file or src_lines.file)
    if not isinstance(base_ref, str) or not base_ref:
        raise _error(src_lines, ("extends",), f"expected the path of a network file, "
                     f"found {base_ref!r}")
    base_path = (here.parent / base_ref).resolve()
    if str(base_path) in seen or base_path == here.resolve():
        chain = " -> ".join([*seen, str(base_path)])
        raise _error(src_lines, ("extends",), f"networks extend each other in a circle: "
                     f"{chain}")
    if not base_path.is_file():
        raise _error(src_lines, ("extends",), f"network file '{base_ref}' not found "
                     f"(looked for {base_path})")
    base, blines = _expanded_base(base_path, (*seen, str(here.resolve())))
    merged = LineMap(lines.file, {}, {**blines.origins, **lines.origins}, {})
    for p, line in blines.lines.items():
        merged.lines[p] = line
        merged.files[p] = blines.files.get(p, blines.file)
    result = dict(base)
    # The lines of each entry, (section, name) -> its paths: an entry laid over the base
    # drops the base entry's lines and takes its own, without a scan of every line per
    # entry (quadratic in a large network's entries).
    base_entries: dict[KeyPath, list[KeyPath]] = {}
    for p in merged.lines:
        base_entries.setdefault(p[:2], []).append(p)
    own_entries: dict[KeyPath, list[KeyPath]] = {}
    for p in lines.lines:
        own_entries.setdefault(p[:2], []).append(p)
    for key, value in data.items():
        if key in SECTIONS and isinstance(value, dict) and isinstance(base.get(key), dict):
            section = dict(base[key])
            for name, entry in value.items():
                epath = (key, name)
                if entry is None and name not in section:
                    raise _error(lines, epath, f"null removes an entry of the base "
                                 f"network, but it has no {key[:-1]} '{name}'")
                for q in base_entries.pop(epath, ()):
                    del merged.lines[q]
                    merged.files.pop(q, None)
                if entry is None:
                    del section[name]
                    continue
                section[name] = entry
                for q in own_entries.get(epath, ()):
                    merged.lines[q] = lines.lines[q]
                    if q in lines.files:
                        merged.files[q] = lines.files[q]
                    else:
                        merged.files.pop(q, None)
            result[key] = section
        else:
            result[key] = value
            _drop_lines(merged, (key,))
            _take_lines(lines, (key,), merged)
    merged.lines[()] = lines.lines.get((), 1)
    return result, merged


#: Expanded base networks, by resolved path: ``(stamps, data, lines)``, where ``stamps`` are
#: the (path, content digest) of every file the expansion read (the content, not the
#: modification time: a file rewritten within the clock's resolution must not be missed).
#: Variants of one base, a sweep's points, the editor's checks and the tests' mutants load
#: the same base many times; parsing and expanding it again was most of their loading time.
_BASES: dict[str, tuple[tuple, dict, LineMap]] = {}


def _stamp(path: str) -> tuple:
    return (path, hashlib.blake2b(Path(path).read_bytes(), digest_size=16).digest())


def _expanded_base(base_path: Path, seen: tuple[str, ...]) -> tuple[dict, LineMap]:
    """The base network at ``base_path``, read and expanded (its own ``extends`` too),
    from :data:`_BASES` while none of the files it was made from changed.  The data are a
    deep copy (the caller lays its entries over them); a base that fails to expand is
    never cached, so every load reports its error.  A cycle through ``base_path`` always
    fails its own expansion, so a cached base has none and ``seen`` need not be part of
    the key."""
    key = str(base_path)
    hit = _BASES.get(key)
    if hit is not None:
        try:
            fresh = all(_stamp(stamp[0]) == stamp for stamp in hit[0])
        except OSError:  # a file gone: read it again, so the error names it
            fresh = False
        if fresh:
            return copy_data(hit[1]), hit[2]
    base_data, base_lines = load_yaml(base_path)
    if not isinstance(base_data, dict):
        raise NetsimError("expected a mapping of network keys at the top",
                          file=str(base_path), line=1)
    base, blines = expand_network(base_data, base_lines, key, seen)
    files = {key, *blines.files.values()} | ({blines.file} if blines.file else set())
    _BASES[key] = (tuple(_stamp(f) for f in sorted(files)), copy_data(base), blines)
    return base, blines


# ------------------------------------------------------------------------------ lines


def _copy_lines(src: LineMap, paths, old: KeyPath, dst: LineMap, new: KeyPath,
                values: dict | None = None) -> None:
    """Lines (and files) of the paths ``paths`` under ``old`` in ``src`` (every path of
    ``src`` that starts with ``old``), under ``new`` in ``dst``; keys inside an expanded
    entry are substituted as the entry's keys were."""
    n = len(old)
    for p in paths:
        line = src.lines[p]
        if p[:n] == old:
            rest = tuple(_substitute(k, values) if values and isinstance(k, str) else k
                         for k in p[n:])
            if rest[:1] == ("foreach",):
                continue
            dst.lines[new + rest] = line
            if p in src.files:
                dst.files[new + rest] = src.files[p]


def _copy_other_lines(data: dict, src: LineMap, dst: LineMap) -> None:
    """Lines of everything but the sections' entries (which :func:`_expand_section` maps)."""
    for p, line in src.lines.items():
        in_entry = len(p) >= 2 and p[0] in SECTIONS and isinstance(data.get(p[0]), dict)
        if not in_entry and p[:1] != ("extends",):
            dst.lines.setdefault(p, line)
            if p in src.files:
                dst.files.setdefault(p, src.files[p])


def _take_lines(src: LineMap, path: KeyPath, dst: LineMap) -> None:
    n = len(path)
    for p, line in src.lines.items():
        if p[:n] == path:
            dst.lines[p] = line
            if p in src.files:
                dst.files[p] = src.files[p]
            else:
                dst.files.pop(p, None)


def _drop_lines(lm: LineMap, path: KeyPath) -> None:
    n = len(path)
    for p in [p for p in lm.lines if p[:n] == path]:
        del lm.lines[p]
        lm.files.pop(p, None)


def _error(lines: LineMap, path: KeyPath, message: str) -> NetsimError:
    file, line = lines.where(path)
    return NetsimError(message, file=file, line=line, key=format_path(path))
