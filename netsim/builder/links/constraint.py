"""``constraint``: the paper's constraint transform <a, b, f> as one family of links.

Every source unit (a retinotopic record, or a unit of another parameter space) votes for
the parameter units its values are consistent with, B_k = {b : |f(a_k, b)| <= delta_b}
(Ballard & Kimball, Section 2, "Hough Methodology").  The relation f comes from the
registry :mod:`netsim.relations`; it returns points of the consistent set in axis units,
and this family turns them into bin indices within the tolerance and scatter-adds the
weights (``numpy.bincount`` on flat indices).  No list of units x bins links is built;
:attr:`ConstraintLinks.n_links` says how many links the family stands for.

Quantisation
------------
Along each axis a point p has the fractional bin offset q = (p - c0) (1 / step) from the
anchor centre c0, the bin centre nearest 0 (so a symmetric axis quantises the value
itself, sign-symmetrically); the reciprocal of the bin width is taken once per axis.
With tolerance delta (in bins) the point votes for every bin k with
``round(q - (delta - 1/2)) <= k - i0 <= round(q + (delta - 1/2))``, i.e. the bins whose
centres lie within delta bins of it; delta = 1/2 is plain rounding.
``rounding: half_away`` breaks ties away from the anchor (C's ``round``, as
``skimage.transform.hough_line``); ``half_even`` is numpy's ``rint``.  Points outside the
axes are dropped.  Axes a relation enumerates bin by bin are not widened.

Decomposition (Section 4, "Hough Decompositions"): ``readouts`` names readout families
whose winning values b1* the relation also reads, so <a1, b1, f1> followed by
<(a, b1*), b2, f2> is two families in YAML.
"""

from __future__ import annotations

import itertools
import threading

import numpy as np

from netsim.builder.links.base import FIELDS_PARAM, IncomingLink, LinkFamily
from netsim.builder.links.readout import current_step
from netsim.errors import NetsimError, closest
from netsim.registry import link_kind
from netsim.relations import RELATIONS, Axis, Outer, Sources, Space, Votes, relation_names
from netsim.spec.schema import List, Obj, Scalar, check

PARAMS = {
    "relation": Scalar("str", choices=relation_names,
                       doc="Name of a registered relation (netsim.relations)."),
    "fields": FIELDS_PARAM,
    "weight": Scalar("any", default=1.0,
                     doc="Weight of each source's votes: a field of the source (e.g. "
                         "confidence or output) or a number."),
    "min_weight": Scalar("float", default=0.0,
                         doc="Sources whose weight is <= this do not vote (0: every "
                             "non-zero weight votes)."),
    "delta": Scalar("float", default=0.5, exclusive_minimum=0.0,
                    doc="Tolerance in bins, the paper's delta_b: a point votes for every "
                        "bin whose centre lies within delta bins of it (0.5: the nearest "
                        "bin)."),
    "rounding": Scalar("str", default="half_away", choices=("half_away", "half_even"),
                       doc="How ties between two bins are broken: half_away (away from the "
                           "axis's centre nearest 0, as C round and hough_line) or "
                           "half_even (numpy.rint)."),
    "readouts": List(Scalar("str"), default=[],
                     doc="Readout families whose winning values the relation also reads "
                         "(decomposition: <(a, b1*), b2, f2>)."),
    "params": Obj({}, open=True, default={},
                  doc="Parameters of the relation (see its docstring)."),
    "chunk": Scalar("int", default=1_000_000, exclusive_minimum=0,
                    doc="Upper bound on points x bins held in memory at once; sources are "
                        "processed in chunks."),
}


def relation_params(info, params, error=None) -> dict:
    """The relation's parameters validated against its schema, defaults filled.

    Examples
    --------
    >>> from netsim.relations import RELATIONS
    >>> relation_params(RELATIONS["flow_line"], {"origin": [3, 4]})
    {'origin': [3.0, 4.0], 'min_speed': 1e-09}
    >>> relation_params(RELATIONS["flow_line"], {"orign": [3, 4]})  # doctest: +ELLIPSIS
    Traceback (most recent call last):
        ...
    netsim.errors.NetsimError: params.orign: relation 'flow_line' has no parameter 'orign'; ...
    """
    out = {}
    for key in params:
        if key not in info.params:
            msg = (f"relation '{info.name}' has no parameter '{key}'; expected one of "
                   f"{', '.join(info.params) or '(none)'}" + closest(key, info.params))
            if error:
                raise error(("params", key), msg)
            raise NetsimError(msg, key=f"params.{key}")
    for key, node in info.params.items():
        try:
            out[key] = check(_thaw(params[key]), node) if key in params else \
                check(_thaw(node.default), node)
        except NetsimError as exc:
            if error:
                raise error(("params", key), exc.message) from None
            raise
    return out


def _thaw(x):
    if isinstance(x, tuple):
        return [_thaw(v) for v in x]
    if hasattr(x, "items"):
        return {k: _thaw(v) for k, v in x.items()}
    return x


def space_of(pop) -> Space:
    """The :class:`~netsim.relations.Space` of a built parameter or value population.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "t", "populations": {"h": {
    ...     "kind": "parameter", "axes": [{"name": "a", "range": [-1, 1], "bins": 3},
    ...                                   {"name": "r", "range": [0, 10], "bins": 2,
    ...                                    "units": "px"}]}}}))
    >>> space = space_of(model.populations["h"])
    >>> space.shape, [(a.name, a.step, a.units) for a in space.axes]
    ((3, 2), [('a', 1.0, ''), ('r', 10.0, 'px')])
    >>> space.axes[0].centres.tolist()
    [-1.0, 0.0, 1.0]
    """
    return Space(tuple(Axis(a["name"], float(a["range"][0]), float(a["range"][1]),
                            int(a["bins"]), a.get("units", "")) for a in pop.axes))


def source_coords(pop) -> np.ndarray:
    """Positions of every unit, ``(ndim, size)``: (x, y) = (column, row) for a retinotopic
    population, bin centres for parameter and value populations.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "t", "retina": [2, 3], "populations": {
    ...     "img": {"kind": "retinotopic", "fields": ["x"]},
    ...     "h": {"kind": "parameter", "axes": [{"name": "a", "range": [-1, 1], "bins": 3},
    ...                                         {"name": "r", "range": [0, 10], "bins": 2}]}}}))
    >>> source_coords(model.populations["img"]).tolist()  # x = column, y = row
    [[0.0, 1.0, 2.0, 0.0, 1.0, 2.0], [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]]
    >>> source_coords(model.populations["h"]).tolist()  # bin centres, C order
    [[-1.0, -1.0, 0.0, 0.0, 1.0, 1.0], [0.0, 10.0, 0.0, 10.0, 0.0, 10.0]]
    """
    if pop.kind == "retinotopic":
        rows, cols = np.indices(pop.shape, dtype=np.float64)
        return np.stack([cols.ravel(), rows.ravel()])
    grids = np.meshgrid(*pop.axis_centres(), indexing="ij")
    return np.stack([g.ravel() for g in grids])


def coords_of(pop, idx: np.ndarray) -> tuple[np.ndarray, ...]:
    """:func:`source_coords` of the units with flat indices ``idx`` only (the same
    numbers, without building every unit's position).

    Examples
    --------
    Flat index 5 of a 2 x 3 retina is row 1, column 2; of a 3 x 2 parameter space, bin
    (2, 1):

    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "t", "retina": [2, 3], "populations": {
    ...     "img": {"kind": "retinotopic", "fields": ["x"]},
    ...     "h": {"kind": "parameter", "axes": [{"name": "a", "range": [-1, 1], "bins": 3},
    ...                                         {"name": "r", "range": [0, 10], "bins": 2}]}}}))
    >>> idx = np.array([5, 1])
    >>> [c.tolist() for c in coords_of(model.populations["img"], idx)]
    [[2.0, 1.0], [1.0, 0.0]]
    >>> [c.tolist() for c in coords_of(model.populations["h"], idx)]
    [[1.0, -1.0], [10.0, 10.0]]
    """
    if pop.kind == "retinotopic":
        rows, cols = np.divmod(idx, pop.shape[1])
        return cols.astype(np.float64), rows.astype(np.float64)
    sub = np.unravel_index(idx, pop.shape)
    return tuple(c[i] for c, i in zip(pop.axis_centres(), sub))


def _round_int(q: np.ndarray, mode: str) -> np.ndarray:
    """Nearest integer as int64: ties away from zero (C ``round``) or to even."""
    if mode == "half_away":
        t = np.copysign(0.5, q)
        t += q
        return t.astype(np.int64)  # the cast truncates toward zero, as C's does
    return np.rint(q).astype(np.int64)


@link_kind("constraint", params=PARAMS)
class ConstraintLinks(LinkFamily):
    """The constraint transform <a, b, f> of Section 2 as a link family (scatter-add).

    ``from`` is the source population (its ``fields`` are the relation's inputs, in order),
    ``to`` a site of a parameter or value population (usually an ``accumulator``), and
    each source votes with ``weight`` for the bins of its consistent set within ``delta``.

    Example (YAML), level 1 of the focus of expansion in ``networks/foe.yaml``::

        line_votes:
          kind: constraint
          from: flow
          fields: [u, v]
          to: lines.votes
          relation: flow_line
          delta: 0.5
    """

    @staticmethod
    def quantity_params(link) -> list[tuple[str, str]]:
        """``("params", key)`` of the relation's parameters given as expressions over
        stimulus quantities (a ``"quantity"`` slot, e.g. ``velocity_noise:
        velocity_noise``), which :func:`netsim.spec.network.resolve_network` resolves."""
        from netsim.spec.network import _is_expression

        info = RELATIONS.get(link.params.get("relation"))
        given = link.params.get("params") or {}
        if info is None:
            return []
        return [("params", k) for k, v in given.items()
                if _is_expression(info.params.get(k), v)]

    @staticmethod
    def check_spec(spec, link, error):
        p = link.params
        info = RELATIONS[p["relation"]]
        src = spec.populations[link.source]
        tgt = spec.populations[link.target]
        if tgt.kind not in ("parameter", "value"):
            raise error(("to",), f"constraint links vote into a parameter or value "
                        f"population; '{tgt.name}' is {tgt.kind}")
        if tgt.sites[link.site] != "sum":
            raise error(("to",), f"site '{tgt.name}.{link.site}' reduces with "
                        f"'{tgt.sites[link.site]}'; votes add up: use function: sum")
        LinkFamily.check_fields(spec, link, error)
        fields = p.get("fields")
        if fields is None:
            missing = [f for f in info.inputs if f not in src.fields]
            if missing:
                raise error(("fields",), f"relation '{info.name}' reads "
                            f"{', '.join(info.inputs)}; population '{src.name}' has no "
                            f"field {missing[0]}: name the fields to read in 'fields'")
        elif not len(info.inputs) <= len(fields) <= len(info.inputs) + len(
                info.optional_inputs):
            extra = (f", optionally then {', '.join(info.optional_inputs)}"
                     if info.optional_inputs else "")
            raise error(("fields",), f"relation '{info.name}' reads {len(info.inputs)} "
                        f"fields ({', '.join(info.inputs) or 'none'}{extra}); "
                        f"found {len(fields)}")
        w = p.get("weight", 1.0)
        if isinstance(w, str):
            if w not in src.fields:
                raise error(("weight",), f"population '{src.name}' has no field '{w}'; "
                            f"expected a number or one of {', '.join(src.fields)}"
                            + closest(w, src.fields))
        elif isinstance(w, bool) or not isinstance(w, (int, float)):
            raise error(("weight",), f"expected a number or a field name, found {w!r}")
        readouts = LinkFamily.check_readouts(spec, link, error)
        if info.readouts is not None and len(readouts) != info.readouts:
            raise error(("readouts",), f"relation '{info.name}' reads {info.readouts} "
                        f"readout(s); found {len(readouts)}")
        relation_params(info, p.get("params") or {}, error)

    def __init__(self, spec, source, target, readouts=None, kernels: str = "numpy"):
        p = spec.params
        self.kernels = kernels  # resolved: "numpy" (reference) or "numba" (same numbers)
        info = RELATIONS[p["relation"]]
        read = tuple(p.get("fields") or info.inputs)
        self.read_fields = read
        super().__init__(_with_fields(spec, read or (source.output,)), source, target)
        self.spec = spec
        self.info = info
        self.params = relation_params(info, p.get("params") or {})
        unresolved = [k for k, v in self.params.items() if isinstance(v, str)
                      and isinstance(info.params[k], Scalar)
                      and info.params[k].type in ("quantity", "int_quantity")]
        if unresolved:
            raise NetsimError(f"link '{spec.name}': params.{unresolved[0]} is "
                              f"{self.params[unresolved[0]]!r}, an expression over stimulus "
                              "quantities not resolved for a stimulus (build through "
                              "netsim.experiment, which resolves it)",
                              key=f"links.{spec.name}.params.{unresolved[0]}")
        self.delta = float(p.get("delta", 0.5))
        self.rounding = p.get("rounding", "half_away")
        self.chunk = int(p.get("chunk", 1_000_000))
        # Whether the compiled path found this family's votes lazy ones of weight 1 on
        # its last call (:meth:`_compiled_votes`): then it takes them in one call.
        self._lazy_votes = False
        self.min_weight = float(p.get("min_weight", 0.0))
        w = p.get("weight", 1.0)
        self.weight_field = source.index[w] if isinstance(w, str) else None
        self.weight_value = float(w) if not isinstance(w, str) else 1.0
        self.readout_names = tuple(p.get("readouts") or ())
        self.readouts = {n: readouts[n] for n in self.readout_names} if readouts else {}
        self.space = space_of(target)
        if info.check is not None:
            problem = info.check(tuple(source.shape), self.space, self.params)
            if problem:
                raise NetsimError(f"relation '{info.name}' from '{source.name}': {problem}",
                                  key=f"populations.{target.name}.axis"
                                  if len(self.space.axes) == 1 else
                                  f"populations.{target.name}.axes")
        self._coords = None  # every unit's position, built only for the n_links probe
        self._value_rows = [source.index[f] for f in read]
        self._anchor = []
        for a in self.space.axes:
            i0 = int(np.argmin(np.abs(a.centres)))
            self._anchor.append((i0, float(a.centres[i0])))
        self.n_out = 1
        self.last_votes = 0
        self._per_source = None

    # ------------------------------------------------------------------ interface
    @property
    def upstream(self) -> set[str]:
        """Populations whose state this family reads (the source and readouts' sources)."""
        return {self.source.name}.union(*(r.upstream for r in self.readouts.values()))

    @property
    def n_links(self) -> int:
        """Links the family stands for: source units x bins in one source's consistent set.

        The consistent-set size is that of the relation's output for one source (the
        source unit farthest from the origin of its coordinates, values 1), times the
        bins delta adds along spread axes: what an explicit network would need to carry
        these votes, none of which is built.
        """
        if self._per_source is None:
            self._per_source = self._probe_size()
        return int(self.source.size * self._per_source)

    def _probe_size(self) -> int:
        if self._coords is None:
            self._coords = source_coords(self.source)
        k = int(np.argmax(np.sum(self._coords ** 2, axis=0)))
        src = Sources(tuple(np.ones(1) for _ in self._value_rows), tuple(self._coords[:, [k]]),
                      np.ones(1), np.array([k]), self._readout_values(probe=True))
        try:
            out = self.info.fn(src, self.space, self.params)
        except Exception:  # noqa: BLE001 - a probe; the real call reports errors
            return 1
        total = 0
        for votes in out if isinstance(out, (list, tuple)) else [out]:
            if votes.rows is not None and not len(votes.rows):
                continue
            shape = np.broadcast_shapes(*(np.shape(p) for p in votes.points))
            k_pts = int(np.prod(shape[1:])) if len(shape) > 1 else 1
            total = max(total, k_pts * self._box_size(votes))
        return max(total, 1)

    def _box_size(self, votes: Votes) -> int:
        m = 1
        spread = votes.spread or (True,) * len(self.space.axes)
        for s in spread:
            if np.any(s):
                m *= self._width()
        return m

    def _width(self) -> int:
        w = 2.0 * self.delta - 1.0
        return 1 if w <= 0 else int(np.floor(w)) + 2

    def _readout_values(self, probe: bool = False) -> dict:
        out = {}
        for name, ro in self.readouts.items():
            out[name] = ro.read(probe=probe)
        return out

    def sources(self, ignore_mask: bool = False) -> Sources:
        """The voting sources from the current state: weight above ``min_weight``, finite
        values and, unless ``ignore_mask``, enabled by the family's masks (one bit per
        source unit; a disabled source is not among them, so it is not in
        :meth:`Sources.everyone` either)."""
        state = self.source.state
        masked = self.masked and not ignore_mask
        rows = tuple(self._value_rows) + ((self.weight_field,) if self.weight_field
                                          is not None else ())
        # Families reading the same fields of one population in one step (the rigid
        # network's ten families of records) share one set of sources: taken once, and
        # one object, so that what relations compute over all of them (a centroid, an
        # estimate, keyed on Sources.everyone()) is computed once too.  Shared while the
        # rows read hold the same bits; a masked family keeps its own.
        key = (tuple(self._value_rows), self.weight_field, self.weight_value,
               self.min_weight, id(self) if masked else None)
        cache = self.source.__dict__.setdefault("_shared_sources", {})
        # Families evaluated on several threads at once (the populations of one step)
        # take them one at a time: the first takes the sources, the others reuse them.
        with _SOURCES_LOCK:
            hit = cache.get(key)
            # Within one simulator step no unit writes a population's state (the
            # synchronous contract), so sources taken earlier in the same step need no
            # comparison.
            step = current_step()
            if hit is not None and step is not None and hit[3] is step and \
                    (not masked or _same_bits(self.enabled, hit[1])):
                base = hit[2]
            elif hit is not None and len(hit[0]) == len(rows) and \
                    all(_same_bits(state[r], hit[0][j]) for j, r in enumerate(rows)) and \
                    (not masked or _same_bits(self.enabled, hit[1])):
                base = hit[2]
                cache[key] = (*hit[:3], step)
            else:
                base = self._take_sources(state, masked)
                cache[key] = (self._reference_rows(state, rows, base),
                              self.enabled.copy() if masked else None, base, step)
        return Sources(base.values, base.coords, base.weight, base.index,
                       self._readout_values(), base.whole, base.position)

    def _reference_rows(self, state: np.ndarray, rows: tuple, base: Sources) -> tuple:
        """The rows ``rows`` of ``state`` as they were when ``base`` was taken from them,
        for the next call's comparison: when every unit votes, the sources' own copies
        (the values, and the weight field's), shaped as the state's rows, else copies."""
        shape = state.shape[1:]
        if base.n == self.source.size:
            own = [v.reshape(shape) for v in base.values]
            if self.weight_field is not None:
                own.append(base.weight.reshape(shape))
            if len(own) == len(rows) and all(a.dtype == state.dtype for a in own):
                return tuple(own)
        return tuple(state[r].copy() for r in rows)

    def _take_sources(self, state: np.ndarray, masked: bool) -> Sources:
        n = self.source.size
        values = [state[r].reshape(n) for r in self._value_rows]
        if self.weight_field is not None:
            w = state[self.weight_field].reshape(n)
        else:
            w = np.full(n, self.weight_value)
        active = (w > self.min_weight) if self.min_weight > 0 else (w != 0)
        for v in values:
            active &= np.isfinite(v)
        if masked:  # a source a mask disabled casts no vote
            active &= self.enabled.reshape(n)
        idx = np.flatnonzero(active)
        # Every unit voting (the rigid network's records): copies, the values a gather
        # by idx = arange(n) gives, at a fraction of its cost.
        take = (lambda a: a.copy()) if idx.size == n else (lambda a: a[idx])
        base = Sources(tuple(take(v) for v in values), coords_of(self.source, idx),
                       take(w), idx, {})
        for a in (*base.values, *base.coords, base.weight, base.index):
            a.flags.writeable = False  # shared: a relation must not write into them
        # Itself as everyone: the object relations key their per-call caches on, the
        # same for every family sharing these sources.
        return Sources(base.values, base.coords, base.weight, base.index, {}, base,
                       np.arange(base.n))

    def votes(self, src: Sources | None = None) -> np.ndarray:
        """H contributed by this family: the scattered weights, target-shaped.

        Sources are taken in chunks of at most ``chunk`` points x bins; each chunk's
        votes for each group a relation returns are added with one ``numpy.bincount``
        into an accumulator per flat-index order (the reference), or by the compiled
        kernel of :mod:`netsim.kernels.scatter` in the same order (``kernels: numba``).
        """
        src = self.sources() if src is None else src
        shape = self.space.shape
        size = int(np.prod(shape))
        compiled = self.kernels == "numba"
        totals: dict[tuple[int, ...], np.ndarray] = {}
        count = 0
        if src.n:
            chunk = max(1, self.chunk // max(1, self.n_links // max(1, self.source.size)))
            if src.whole is None and src.n > chunk:  # positions among all: once, not per chunk
                src = Sources(src.values, src.coords, src.weight, src.index, src.readouts,
                              src, np.arange(src.n))
            # Votes that were lazy last time (below) are taken in one call from the
            # start: the relation once, one kernel call, no first chunk to find it out.
            counted = None
            if compiled and self._lazy_votes:
                counted = self._compiled_votes(src, size, src.n, totals, attempt=True)
                if counted is None:  # not lazy after all: chunked, as the reference is
                    totals.clear()
            if counted is None:
                counted = (self._compiled_votes(src, size, chunk, totals) if compiled
                           else self._reference_votes(src, size, chunk, totals))
            count = counted
        self.last_votes = count
        if compiled:  # accumulators in C order already
            if len(totals) == 1:
                return next(iter(totals.values())).reshape(shape)
            out = np.zeros(shape, np.float64)
            for acc in totals.values():
                out += acc.reshape(shape)
            return out
        out = np.zeros(shape, np.float64)
        for order, acc in totals.items():
            # ``order``: the axes of the flat index space, slowest first.
            out += np.transpose(acc.reshape([shape[d] for d in order]), np.argsort(order))
        return out

    def _reference_votes(self, src: Sources, size: int, chunk: int, totals: dict) -> int:
        """The numpy path: each chunk's votes added with ``numpy.bincount``; the votes
        cast."""
        count = 0
        for start in range(0, src.n, chunk):
            for flat, weight, order in self.bins(_take(src, slice(start, start + chunk))):
                count += flat.size
                acc = totals.setdefault(order, np.zeros(size, np.float64))
                if weight is None:
                    acc += np.bincount(flat, minlength=size)
                else:
                    acc += np.bincount(flat, weights=weight, minlength=size)
        return count

    def _compiled_votes(self, src: Sources, size: int, chunk: int, totals: dict,
                        attempt: bool = False) -> int | None:
        """The compiled kernels: each chunk's votes added in the reference's order; the
        votes cast.  Votes the kernel computes as it adds them (no (N, K) array held)
        and ones into whole-number sums are exact in any grouping, so once a chunk's are
        such, the rest of the sources go in one call: the same numbers without the
        per-chunk overhead (the relation's, the kernel call's, the threads').  Whether
        they were is kept (``_lazy_votes``) for the next call.  With ``attempt`` (every
        source in one chunk because the last call's votes were such), None as soon as
        a group's are not (the caller starts again with the reference's chunks)."""
        scatter = _Scatter(self, size)
        count, start = 0, 0
        while start < src.n:
            sub = _take(src, slice(start, start + chunk))
            lazy = True
            for n_src, weight, votes in self._groups(sub):
                if attempt and not scatter.lazy(n_src, weight, votes):
                    self._lazy_votes = False
                    return None
                count += scatter.add(totals, n_src, weight, votes)
                lazy = lazy and scatter.last_lazy
            if start == 0:
                self._lazy_votes = lazy
            start += chunk
            if lazy:
                chunk = max(chunk, src.n - start)
        return count

    def _groups(self, src: Sources):
        """The relation's votes for ``src``: (number of sources, their weights, Votes) for
        each group it returns, in order."""
        for _, n, weight, votes in self._groups_rows(src):
            yield n, weight, votes

    def _groups_rows(self, src: Sources):
        """As :meth:`_groups`, each group led by the rows of ``src`` it votes for (None:
        every row, in order)."""
        from netsim.kernels import using

        with using(self.kernels):  # a relation's own compiled twins follow the family's
            out = self.info.fn(src, self.space, self.params)
        for votes in out if isinstance(out, (list, tuple)) else [out]:
            if votes.rows is None:
                yield None, src.n, src.weight, votes
            elif len(votes.rows):
                yield np.asarray(votes.rows), len(votes.rows), src.weight[votes.rows], votes

    def _check_votes(self, votes: Votes, materialise: bool = True) -> list:
        """The relation's points per axis as float64 arrays (``Outer`` kept lazy unless
        ``materialise``)."""
        ndim = len(self.space.axes)
        if len(votes.points) != ndim:
            raise NetsimError(f"relation '{self.info.name}' returned {len(votes.points)} "
                              f"coordinates for a {ndim}-axis space", key=f"links.{self.name}")
        return [p if isinstance(p, Outer) and not materialise else np.asarray(p, np.float64)
                for p in votes.points]

    def _widened(self, sp: np.ndarray) -> bool:
        """Whether delta widens votes along an axis with spread flags ``sp``."""
        return self.delta != 0.5 and bool(sp.any())

    def _order(self, points, spreads, shape) -> tuple[int, ...]:
        """The flat-index axis order of the reference path (slowest axis first): an axis
        whose indices fill the whole (N, K) shape goes last (stride 1), so the others add
        a small broadcast offset to it in place."""
        big = []
        for d, (p, sp) in enumerate(zip(points, spreads)):
            s = p.shape
            if self._widened(sp) and not sp.all():
                s = np.broadcast_shapes(sp.shape, s)
            if s == shape:
                big.append(d)
        return tuple([d for d in range(len(points)) if d not in big[-1:]] + big[-1:])

    def bins(self, src: Sources) -> list[tuple[np.ndarray, np.ndarray | None, tuple]]:
        """For each group of votes the relation returns: the flat bin indices of every
        vote of ``src``, their weights (None: all 1) and the axis order of the flat index
        (slowest axis first; a permutation of the axes).  The numpy reference path."""
        return [self._bins(n_src, weight, votes) for n_src, weight, votes in self._groups(src)]

    def _bins(self, n_src: int, src_weight: np.ndarray, votes: Votes):
        flat, ok, weight, order = self._bin_rows(n_src, src_weight, votes)
        if flat is None:
            return np.empty(0, np.int64), None, order
        if ok is None:
            if weight is None:  # the order of unweighted votes does not matter
                return flat.ravel(order="K"), None, order
            return flat.ravel(), np.broadcast_to(weight, flat.shape).ravel(), order
        return flat[ok], None if weight is None else weight[ok], order

    def _bin_rows(self, n_src: int, src_weight: np.ndarray, votes: Votes):
        """:meth:`_bins` one row per source: the flat bin indices ``(n_src, M)``, which of
        them vote (None: all), their weights (None: all 1) and the axis order; the flat
        indices are None when no source casts a vote."""
        ndim = len(self.space.axes)
        points = self._check_votes(votes)
        shape = np.broadcast_shapes((n_src, 1), *(p.shape for p in points))
        spread = votes.spread or (True,) * ndim
        spreads = [np.asarray(sp) for sp in spread]
        if 0 in shape:  # an empty consistent set (K = 0) casts no vote
            return None, None, None, self._order(points, spreads, shape)
        width = self._width()
        # Per axis, at the points' own (broadcastable) shape: the lowest bin index, the
        # highest where delta spreads the vote (else None), and a validity mask or None.
        axes = []
        for d, (axis, p) in enumerate(zip(self.space.axes, points)):
            i0, c0 = self._anchor[d]
            bad = None
            if not votes.finite:
                finite = np.isfinite(p)
                if not finite.all():
                    bad = ~finite
                    p = np.where(finite, p, 0.0)
            q = p - c0 if c0 != 0.0 else p
            if axis.step != 1.0:  # times 1/step: one division per axis, not per vote
                q = q * (1.0 / axis.step)
            sp = spreads[d]
            if self._widened(sp):
                half = self.delta - 0.5
                lo = _round_int(q - half, self.rounding)
                hi = _round_int(q + half, self.rounding)
                if not sp.all():
                    k = _round_int(q, self.rounding)
                    lo, hi = np.where(sp, lo, k), np.where(sp, hi, k)
                axes.append((lo, hi, width, bad, i0))  # bin indices less i0 (the anchor)
            else:
                axes.append((_round_int(q, self.rounding), None, 1, bad, i0))
        order = self._order(points, spreads, shape)
        dims = [self.space.axes[d].bins for d in order]
        stride = {d: int(np.prod(dims[i + 1:])) for i, d in enumerate(order)}
        flats, masks = [], []
        # The anchors' offsets, sum_d i0_d stride_d, join the smallest term (one add).
        const = sum(ax[4] * stride[d] for d, ax in enumerate(axes))
        for offs in itertools.product(*(range(m) for _, _, m, _, _ in axes)):
            flat = None
            ok = None
            added = const == 0
            for d in reversed(order):
                lo, hi, _, bad, i0 = axes[d]
                o = offs[d]
                idx = lo + o if o else lo
                n = self.space.axes[d].bins
                if hi is not None or bad is not None or idx.min() < -i0 or \
                        idx.max() >= n - i0:
                    m = (idx >= -i0) & (idx < n - i0)
                    if hi is not None:
                        m &= idx <= hi
                    if bad is not None:
                        m &= ~bad
                    ok = m if ok is None else ok & m
                term = idx * stride[d] if stride[d] != 1 else idx
                if not added and term.size < np.prod(shape):
                    term = term + const
                    added = True
                if flat is None:
                    flat = term.copy() if (term is lo and len(flats) + 1 < _n_combos(axes)) \
                        else term
                elif flat.shape == shape:
                    flat += term
                else:
                    flat = flat + term
            if not added:
                flat = flat + const
            flats.append(np.broadcast_to(flat, shape))
            masks.append(None if ok is None else np.broadcast_to(ok, shape))
        flat = flats[0] if len(flats) == 1 else np.concatenate(flats, axis=1)
        if all(m is None for m in masks):
            ok = None
        elif len(masks) == 1:
            ok = masks[0]
        else:
            ok = np.concatenate([np.ones(shape, bool) if m is None else m for m in masks],
                                axis=1)
        weight = None
        if votes.weight is not None or not bool(np.all(src_weight == 1.0)):
            weight = np.broadcast_to(src_weight[:, None], shape)
            if votes.weight is not None:
                # In float64 whatever the network's dtype: the votes are summed in float64,
                # and the compiled kernels multiply there too.
                weight = weight * np.broadcast_to(np.asarray(votes.weight, np.float64), shape)
            if len(flats) > 1:
                weight = np.concatenate([weight] * len(flats), axis=1)
        if not votes.distinct and flat.shape[1] > 1:
            flat = flat.copy() if ok is None else np.where(ok, flat, -1)
            srt = np.argsort(flat, axis=1, kind="stable")
            flat = np.take_along_axis(flat, srt, axis=1)
            first = np.ones(flat.shape, bool)
            first[:, 1:] = flat[:, 1:] != flat[:, :-1]
            ok = first & (flat >= 0)
            if weight is not None:
                weight = np.take_along_axis(np.broadcast_to(weight, flat.shape), srt, axis=1)
        return flat, ok, weight, order

    def evaluate(self, function, normalise):
        if function != "sum":
            raise NetsimError(f"constraint links add votes; site '{self.target.name}."
                              f"{self.site}' must use function: sum", key=f"links.{self.name}")
        return self.votes()[None]

    def _source_values(self, s_idx: tuple[int, ...]) -> tuple[tuple, tuple]:
        """What source unit ``s_idx`` votes from, with names: the fields the relation
        reads; for a parameter or value source whose relation reads its position (no
        fields), its axis values; then the weight field, if the votes are weighted by one."""
        src = self.source
        if self._value_rows:
            values = [float(v) for v in src.state[(self._value_rows,) + s_idx]]
            labels = list(self.read_fields)
        elif src.axes:
            values = [float(c[i]) for c, i in zip(src.axis_centres(), s_idx)]
            labels = [a["name"] for a in src.axes]
        else:
            values, labels = [], []
        if self.weight_field is not None and src.fields[self.weight_field] not in labels:
            values.append(float(src.state[(self.weight_field,) + s_idx]))
            labels.append(src.fields[self.weight_field])
        return tuple(values), tuple(labels)

    def incoming(self, index):
        """The sources whose votes reach parameter unit ``index`` (first 1000).

        Enabled sources are listed with the votes they cast (they add up to the unit's
        votes).  Sources a mask disabled are listed too, with ``enabled=False`` and the
        weight they would cast were they enabled (the relation evaluated over the
        unmasked sources); they add nothing.
        """
        flat_t = int(np.ravel_multi_index(tuple(index), self.space.shape))
        out = []
        groups = [(self.sources(), True)]
        if self.masked:
            every = self.sources(ignore_mask=True)
            off = ~self.enabled.reshape(-1)[every.index]
            groups.append((every, off))
        for src, which in groups:
            # The relation over chunks of sources, as votes() evaluates it (relations that
            # pair sources see all of them through Sources.everyone), one row per source.
            for start in range(0, src.n, INSPECT_CHUNK):
                part = _take(src, slice(start, min(start + INSPECT_CHUNK, src.n)))
                w = np.zeros(part.n)
                for rows, n_src, weight, votes in self._groups_rows(part):
                    flat, ok, wt, order = self._bin_rows(n_src, weight, votes)
                    if flat is None:
                        continue
                    hit = flat == _flat_in(flat_t, order, self.space.shape)
                    if ok is not None:
                        hit &= ok
                    per = hit.sum(axis=1) if wt is None else \
                        np.where(hit, np.broadcast_to(wt, hit.shape), 0.0).sum(axis=1)
                    if rows is None:
                        w += per
                    else:
                        np.add.at(w, rows, per)
                for j in np.flatnonzero(w):
                    k = start + int(j)
                    if which is not True and not which[k]:
                        continue
                    s_idx = tuple(int(i) for i in np.unravel_index(int(src.index[k]),
                                                                    self.source.shape))
                    values, labels = self._source_values(s_idx)
                    out.append(IncomingLink(self.name, self.site, self.source.name, s_idx,
                                            float(w[j]), which is True, values,
                                            per_source=True, source_labels=labels))
                    if len(out) >= 1000:
                        return out
        return out


#: Sources whose votes :meth:`ConstraintLinks.incoming` computes at once (a chunk's
#: (sources, samples) arrays of bins, no more).
INSPECT_CHUNK = 1024
#: Votes (sources x samples) per thread below which one thread is used.
PARALLEL_MIN = 100_000
#: Votes per accumulator bin below which one thread is used: each extra thread zeroes
#: and adds an accumulator of every bin (about 3 ns a bin, a vote about 1.2 ns on the
#: development machine), so a split pays only when the votes outnumber the bins several
#: times (the 2,000-pixel line transform of bench/hough.py, 1.4 votes a bin, was 1.25x
#: slower on two threads than on one on a quiet machine).
PARALLEL_PER_BIN = 8
def _parts(shape: tuple[int, int], weighted: bool, distinct: bool, size: int = 0
           ) -> list[tuple[int, int]]:
    """Row ranges of one kernel call for the threads: several only for unweighted,
    distinct votes (whole-number sums), at least ``PARALLEL_MIN`` votes a thread and
    ``PARALLEL_PER_BIN`` times more votes than accumulator bins (each extra thread zeroes
    and adds one of ``size`` bins); four ranges a thread, which the threads take as they
    come (:func:`_shared`)."""
    from netsim.kernels import sharers

    n, k = shape
    m = 1
    if not weighted and distinct and n * k >= PARALLEL_PER_BIN * size:
        m = min(sharers(), n * k // PARALLEL_MIN, n)
    if m <= 1:
        return [(0, n)]
    m = min(n, 4 * m)
    edges = np.linspace(0, n, m + 1).astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]


#: Held while a family looks up or takes its shared sources (:meth:`ConstraintLinks.sources`).
_SOURCES_LOCK = threading.Lock()


def _shared(run, n_parts: int, target: np.ndarray, size: int):
    """Run ``run(accumulator, j)`` for every part j on this thread and the pool's, each
    thread taking the next part when it is free; returns (the summed counts, the
    accumulators of the pool threads that took part, to be added to ``target``).

    This thread works into ``target`` and never waits for a pool thread that has not
    started (on a busy machine it may then do every part itself), only for one busy
    with a part.  While the step's populations hold every thread (a board is up,
    :mod:`netsim.kernels.board`), the parts go on the board instead, for the threads
    that run out of populations."""
    import itertools
    import threading

    from netsim.kernels import current_board, pool, threads

    if (b := current_board()) is not None:  # every thread is taken: those that run out help
        from netsim.kernels.board import Job

        return b.share(Job(run, n_parts, size), target)
    nxt = itertools.count()  # next() of a count is atomic under the GIL
    lock = threading.Lock()
    closed, started = [False], []

    def work(acc):
        done = 0
        while (j := next(nxt)) < n_parts:
            done += run(acc, j)
        return done

    def helper():
        with lock:
            if closed[0]:
                return None
            acc = np.zeros(size, np.float64)
            started.append(acc)
        return acc, work(acc)

    futures = [pool().submit(helper) for _ in range(threads() - 1)]
    count = work(target)
    with lock:
        closed[0] = True
        mine = list(started)
    extra = []
    for f in futures:
        if not mine:
            break
        got = f.result() if f.running() or f.done() else None
        if got is not None:
            count += got[1]
            extra.append(got[0])
            mine = [a for a in mine if a is not got[0]]
    return count, extra


def _rows(args: list, a: int, b: int, none: np.ndarray) -> list:
    """The kernel's per-axis arguments (points, Outer a-terms, b-terms, spread flags) for
    sources ``a:b``: per-source arrays are cut, per-sample ones and placeholders kept."""
    out = []
    for j, x in enumerate(args):
        role = j % 4
        if x is none or role == 2:  # placeholder, or b-terms (terms, K)
            out.append(x)
        elif role == 1:  # Outer a-terms (terms, N)
            out.append(x[:, a:b])
        else:  # points or spread flags, broadcast to (N, K)
            out.append(x[a:b])
    return out


def _flat_in(flat: int, order: tuple[int, ...], shape: tuple[int, ...]) -> int:
    """A C-order flat index of ``shape`` re-expressed in the axis order ``order``."""
    idx = np.unravel_index(flat, shape)
    return int(np.ravel_multi_index([idx[d] for d in order], [shape[d] for d in order]))


def _n_combos(axes) -> int:
    return int(np.prod([ax[2] for ax in axes]))


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two arrays of one shape and dtype hold the same bits (NaN equal to the same
    NaN, -0.0 unequal to 0.0)."""
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    size = a.dtype.itemsize
    kind = np.dtype(f"u{size}") if size in (1, 2, 4, 8) else np.dtype(np.uint8)
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return bool(np.array_equal(a.reshape(-1).view(kind), b.reshape(-1).view(kind)))


def _take(src: Sources, sl: slice) -> Sources:
    """Sources ``sl`` of ``src``, knowing where they stand among all of them
    (:meth:`Sources.everyone`), so that relations pairing sources ignore the chunking."""
    whole, position = src.everyone()
    return Sources(tuple(v[sl] for v in src.values), tuple(c[sl] for c in src.coords),
                   src.weight[sl], src.index[sl], src.readouts, whole, position[sl])


def _with_fields(spec, fields):
    from dataclasses import replace
    from types import MappingProxyType

    params = dict(spec.params)
    params["fields"] = tuple(fields)
    return replace(spec, params=MappingProxyType(params))


class _Scatter:
    """The compiled path of :meth:`ConstraintLinks.votes`: per group of votes, one call
    of the kernel of :mod:`netsim.kernels.scatter`, accumulating exactly as the
    reference does (one accumulator per flat-index order; a group's votes summed from
    zero before they join an accumulator holding non-integer sums, as
    ``acc += bincount(...)``)."""

    def __init__(self, family: ConstraintLinks, size: int) -> None:
        from netsim.kernels import scatter

        self.mod = scatter
        self.family = family
        self.size = size
        axes = family.space.axes
        self.c0 = np.array([c for _, c in family._anchor], np.float64)
        self.i0 = np.array([i for i, _ in family._anchor], np.int64)
        self.step = np.array([a.step for a in axes], np.float64)
        self.bins = np.array([a.bins for a in axes], np.int64)
        self.cstride = np.array([int(np.prod(self.bins[d + 1:])) for d in range(len(axes))],
                                np.int64)
        self.stamp = None
        self.base = 0
        self.integral: dict[tuple[int, ...], bool] = {}
        self.none = np.zeros((1, 1))  # placeholder for arrays an axis does not use
        self.no_stamp = np.empty(0, np.int64)
        self.last_lazy = False  # the last group: lazy points, ones into whole numbers

    def _tiled(self, kinds: list, widen: tuple, weighted: bool, distinct: bool) -> bool:
        """Whether to take the votes tile by tile: wherever that gives the same numbers
        (:func:`netsim.kernels.scatter.tileable`).  It pays on both benchmarks: the
        (|Omega|, v_Tk) lines of the rigid network, whose computed axis is the
        accumulator's fastest (one sample's votes fall in one row of bins), and the line
        transform, whose computed r is the slow axis (one sample's votes fall in one
        column, 46 KiB at 2,000 pixels: in the first-level cache)."""
        return self.mod.tileable(tuple(kinds), widen, weighted, distinct, self.size)

    def _kinds(self, n_src: int, votes: Votes):
        """How each axis's points vary (:class:`netsim.kernels.scatter.Layout` kinds),
        with the points, the (N, K) shape, the spread flags and which axes delta widens
        (and with flags that vary point to point)."""
        fam, mod = self.family, self.mod
        ndim = len(fam.space.axes)
        points = fam._check_votes(votes, materialise=False)
        shape = np.broadcast_shapes((n_src, 1), *(p.shape for p in points))
        spreads = [np.asarray(sp) for sp in (votes.spread or (True,) * ndim)]
        widen = tuple(fam._widened(sp) for sp in spreads)
        spread_full = tuple(w and not bool(sp.all()) for w, sp in zip(widen, spreads))
        kinds = []
        for d, p in enumerate(points):
            if isinstance(p, Outer):
                kinds.append(mod.OUTER)
                continue
            eff = np.broadcast_shapes(p.shape, (1, 1))
            if spread_full[d]:
                eff = np.broadcast_shapes(eff, spreads[d].shape)
            kinds.append(mod.ROW if eff[0] == 1 else mod.COL if eff[1] == 1 else mod.FULL)
        return kinds, points, shape, spreads, widen, spread_full

    @staticmethod
    def _weighted(src_weight: np.ndarray, votes: Votes) -> bool:
        return votes.weight is not None or not bool(np.all(src_weight == 1.0))

    def lazy(self, n_src: int, src_weight: np.ndarray, votes: Votes) -> bool:
        """Whether :meth:`add` would find these votes lazy ones of weight 1
        (:attr:`last_lazy`) into a fresh accumulator, without adding them."""
        return not self._weighted(src_weight, votes) and \
            self.mod.FULL not in self._kinds(n_src, votes)[0]

    def add(self, totals: dict, n_src: int, src_weight: np.ndarray, votes: Votes) -> int:
        fam, mod = self.family, self.mod
        kinds, points, shape, spreads, widen, spread_full = self._kinds(n_src, votes)
        order = fam._order(points, spreads, shape)
        terms, args = [], []
        for d, p in enumerate(points):
            sp = np.broadcast_to(spreads[d].astype(bool), shape)
            if kinds[d] == mod.OUTER:
                terms.append(len(p.terms))
                args += [self.none, np.stack([a for a, _ in p.terms]),
                         np.stack([b for _, b in p.terms]), sp]
            else:
                terms.append(0)
                args += [np.broadcast_to(p, shape), self.none, self.none, sp]
        weighted = self._weighted(src_weight, votes)
        vote_weight = np.broadcast_to(
            np.asarray(votes.weight if votes.weight is not None else 1.0, np.float64), shape)
        distinct = bool(votes.distinct) or shape[1] <= 1
        if not distinct and self.stamp is None:
            self.stamp = np.full(self.size, -1, np.int64)
        tiled = self._tiled(kinds, widen, weighted, distinct)
        # A tiled kernel skips the product with a first b-term of ones (a line's
        # intercept) and with a stride of 1: the same numbers (scatter._tiled).
        d_out = kinds.index(mod.OUTER) if tiled else -1
        ones = tiled and bool(np.all(points[d_out].terms[0][1] == 1.0))
        unit_stride = tiled and int(self.cstride[d_out]) == 1
        layout = mod.Layout(tuple(kinds), tuple(terms), widen, spread_full,
                            tuple(bool(c != 0.0) for c in self.c0),
                            tuple(bool(st != 1.0) for st in self.step), weighted, distinct,
                            fam.rounding == "half_away", not votes.finite,
                            tiled, self.size < 2 ** 31, ones, unit_stride)
        acc = totals.get(order)
        direct = acc is None or (self.integral[order] and not weighted)
        if acc is None:
            acc = totals[order] = np.zeros(self.size, np.float64)
            self.integral[order] = True
        target = acc if direct else np.zeros(self.size, np.float64)
        kernel = mod.kernel(layout)
        src_weight = np.ascontiguousarray(src_weight, np.float64)
        stamp = self.stamp if self.stamp is not None else self.no_stamp
        tail = (self.c0, self.step, self.i0, self.bins, self.cstride, fam.delta - 0.5,
                fam._width())
        parts = _parts(shape, weighted, distinct, self.size)
        if len(parts) == 1:
            count = kernel(target, stamp, self.base, shape[0], shape[1], *args, src_weight,
                           vote_weight, *tail)
        else:
            # Votes of weight 1 into accumulators of whole numbers: the sums are exact in
            # any order, so rows split between threads (the kernel releases the GIL), each
            # into its own accumulator, give the one-thread numbers bit for bit.
            def run(tgt, j):
                a, b = parts[j]
                return kernel(tgt, stamp, self.base + a, b - a, shape[1],
                              *_rows(args, a, b, self.none), src_weight[a:b],
                              vote_weight[a:b], *tail)

            count, extra = _shared(run, len(parts), target, self.size)
            for t in extra:
                target += t
        self.base += n_src
        if not direct:
            acc += target
        self.integral[order] = self.integral[order] and not weighted
        self.last_lazy = self.integral[order] and mod.FULL not in kinds
        return int(count)
