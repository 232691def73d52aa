"""Relations of constraint transforms: which parameter units a source value is consistent with.

A constraint transform <a, b, f> (Ballard & Kimball, Section 2, "Hough Methodology")
lets every source value a_k vote for the set B_k = {b : |f(a_k, b)| <= delta_b} of
parameter values consistent with it.  A *relation* is the f of that triple, written as a
Python function vectorised over all sources: given the source values it returns, for
every source, points of parameter space (in the axes' own units) on the consistent set.
The ``constraint`` link family (:mod:`netsim.builder.links.constraint`) turns the points
into bin indices within the tolerance delta and scatter-adds the votes; no list of
units x bins links is ever built.

A relation is registered under the name a network file uses::

    links:
      votes: {kind: constraint, from: edges, to: lines.votes, relation: line_through_point}

Writing a relation
------------------
``fn(src: Sources, space: Space, params: dict) -> Votes``

* ``src.values[i]``: the i-th field named by the link's ``fields`` (each ``(N,)``), for
  the N sources whose weight is non-zero; ``src.coords``: the sources' positions (a
  retinotopic source: ``(x, y)`` = (column, row) in pixels; a parameter or value source:
  the centre of its bin along each axis, in axis order); ``src.readouts[name]``: the
  winning values of a readout family the link names in ``readouts`` (decomposition,
  Section 4: <(a, b1*), b2, f2>).
* ``space.axes``: the target population's axes (name, centres, step).
* Return :class:`Votes`: one array per target axis, broadcastable to ``(N, K)``: K
  points per source (or a list of Votes for groups of sources, see ``Votes.rows``).
  Where the consistent set is a curve or a surface the relation must sample it so that
  consecutive samples are at most one bin apart along every axis (no bin skipped); the
  family removes repeated bins so a source votes at most once per bin.

Examples
--------
Register a relation that votes for the value of a field, then name it in YAML:

>>> import numpy as np
>>> from netsim.relations import RELATIONS, Votes, relation
>>> @relation("_example_identity_1d", inputs=("value",))
... def identity_1d(src, space, params):
...     '''Each source votes for its own value: <a, b, b = a>.'''
...     return Votes((src.values[0][:, None],))
>>> "_example_identity_1d" in RELATIONS
True
>>> del RELATIONS["_example_identity_1d"]  # (a real module keeps it registered)
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from netsim.spec.schema import Node


@dataclass(frozen=True)
class RelationInfo:
    """What the validator and the constraint family know of a relation.

    ``inputs``: the roles of the source fields it reads, in order (the link's ``fields``
    must name as many); ``readouts``: how many readout families it needs (``None``: any
    number, including none); ``params``: schema of its parameters (YAML ``params:``);
    ``check``: optional ``check(source_shape, space, params) -> str | None``, called when
    the network is built, returning what is wrong with the target's axes for this source
    (e.g. one bin per source unit), or None; ``readout_confidence``: whether its votes
    depend on the readouts' ``confidence`` (not only their peak ``values`` and ``bins``):
    the engine then re-evaluates a target whose readouts' confidences moved;
    ``optional_inputs``: roles the link may add after ``inputs`` (its ``fields`` then
    name ``len(inputs)`` up to ``len(inputs) + len(optional_inputs)`` fields, in order);
    ``domain``: optional ``domain(params) -> {axis index: (lo, hi)} | None``, the values it
    can vote on a target axis whatever the data (a unit vector's components lie in
    [-1, 1]): an axis whose range covers them holds every value the relation can give, so
    a winner on its edge is no sign of a truth outside it
    (:func:`netsim.analysis.answer.space_warnings`).
    """

    name: str
    fn: Callable
    inputs: tuple[str, ...] = ()
    readouts: int | None = 0
    params: Mapping[str, Node] = field(default_factory=dict)
    doc: str = ""
    check: Callable | None = None
    readout_confidence: bool = False
    optional_inputs: tuple[str, ...] = ()
    domain: Callable | None = None


RELATIONS: dict[str, RelationInfo] = {}


def relation(name: str, *, inputs: tuple[str, ...] = (), readouts: int | None = 0,
             params: Mapping[str, Node] | None = None, check: Callable | None = None,
             readout_confidence: bool = False,
             optional_inputs: tuple[str, ...] = (),
             domain: Callable | None = None) -> Callable:
    """Decorator: register ``fn(src, space, params) -> Votes`` as relation ``name``.

    See the module docstring for the contract and an example; ``check`` as
    :class:`RelationInfo`'s.

    Examples
    --------
    >>> from netsim.relations import RELATIONS, Votes, relation, relation_names
    >>> @relation("_example_double", inputs=("value",))
    ... def double(src, space, params):
    ...     '''Each source votes for twice its value: <a, b, b = 2 a>.'''
    ...     return Votes((2 * src.values[0][:, None],))
    >>> info = RELATIONS["_example_double"]
    >>> info.fn is double, info.inputs, info.readouts, info.doc
    (True, ('value',), 0, 'Each source votes for twice its value: <a, b, b = 2 a>.')
    >>> "_example_double" in relation_names()
    True
    >>> del RELATIONS["_example_double"]
    """

    def deco(fn: Callable) -> Callable:
        RELATIONS[name] = RelationInfo(name, fn, tuple(inputs), readouts, dict(params or {}),
                                       (fn.__doc__ or "").strip(), check,
                                       readout_confidence, tuple(optional_inputs), domain)
        return fn

    return deco


def relation_names() -> list[str]:
    """Registered relation names (built-ins included).

    Examples
    --------
    >>> from netsim.relations import relation_names
    >>> [name for name in relation_names() if name.startswith("foe_")]
    ['foe_from_flow', 'foe_from_lines']
    >>> "line_through_point" in relation_names()
    True
    """
    from netsim.registry import _ensure_builtins

    _ensure_builtins()
    return sorted(RELATIONS)


@dataclass(frozen=True)
class Axis:
    """One quantised axis of a target population: ``bins`` centres from ``lo`` to ``hi``.

    ``centres`` is exactly :meth:`netsim.builder.population.Population.axis_centres`
    (``numpy.linspace(lo, hi, bins)``); ``step`` is the spacing between centres.
    """

    name: str
    lo: float
    hi: float
    bins: int
    units: str = ""

    @property
    def centres(self) -> np.ndarray:
        return np.linspace(self.lo, self.hi, self.bins)

    @property
    def step(self) -> float:
        return (self.hi - self.lo) / (self.bins - 1) if self.bins > 1 else 1.0


@dataclass(frozen=True)
class Space:
    """The target parameter space of a constraint family."""

    axes: tuple[Axis, ...]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.bins for a in self.axes)

    def axis(self, name: str) -> Axis:
        for a in self.axes:
            if a.name == name:
                return a
        raise KeyError(name)


@dataclass(frozen=True)
class ReadoutValue:
    """The winning value(s) of a readout family, as relations and result.json see them.

    ``values``: ``(k, ndim)`` in axis units, best first; ``confidence``: ``(k,)`` the
    read field at each peak; ``bins``: ``(k, ndim)`` integer bin indices of the peaks.
    """

    axes: tuple[str, ...]
    values: np.ndarray
    confidence: np.ndarray
    bins: np.ndarray

    @property
    def found(self) -> bool:
        return len(self.confidence) > 0

    @property
    def best(self) -> np.ndarray | None:
        """The highest peak's value, ``(ndim,)``, or None when there is no peak."""
        return self.values[0] if self.found else None


@dataclass
class Sources:
    """The sources a relation sees: only those whose weight is non-zero.

    The family may pass them in chunks (its ``chunk`` bounds the points x bins held at
    once).  A relation whose votes for one source depend on other sources (pairs of
    records; a scale or a sampling density taken over all of them) reads those from
    :meth:`everyone`, so that its votes do not depend on the chunking: ``whole`` is all
    voting sources of the step and ``position`` where these stand among them (both None:
    these are all of them).
    """

    values: tuple[np.ndarray, ...]
    coords: tuple[np.ndarray, ...]
    weight: np.ndarray
    index: np.ndarray
    readouts: Mapping[str, ReadoutValue] = field(default_factory=dict)
    whole: Sources | None = None
    position: np.ndarray | None = None

    @property
    def n(self) -> int:
        return int(self.index.size)

    def everyone(self) -> tuple[Sources, np.ndarray]:
        """``(all voting sources of the step, positions of these among them)``.

        Examples
        --------
        >>> src = Sources((np.array([1.0, 2.0, 3.0]),), (), np.ones(3), np.arange(3))
        >>> whole, position = src.everyone()
        >>> whole is src, position.tolist()
        (True, [0, 1, 2])
        """
        if self.whole is None:
            return self, np.arange(self.n)
        return self.whole, self.position

    def readout(self, i: int = 0) -> ReadoutValue:
        """The i-th readout named by the link's ``readouts`` (in the order given)."""
        return list(self.readouts.values())[i]


class Outer:
    """A lazy ``(N, K)`` coordinate: ``p[i, k] = sum_j a[j][i] * b[j][k]``.

    Many consistent sets are linear in per-source values and per-sample constants: the
    line transform's r = x cos(theta) + y sin(theta) (Section 2), the FOE lines of
    Section 3.  A relation that returns its points as an ``Outer`` lets the compiled
    kernels (:mod:`netsim.kernels.scatter`) compute each point as they vote, as
    ``skimage.transform.hough_line`` does, instead of holding N x K numbers; the numpy
    path materialises it (``numpy.asarray``), the terms added left to right in both.

    Parameters
    ----------
    terms : sequence of (ndarray, ndarray)
        Pairs ``(a_j, b_j)``: ``a_j`` per source ``(N,)``, ``b_j`` per sample ``(K,)``.

    Examples
    --------
    >>> import numpy as np
    >>> x, y = np.array([1.0, 2.0]), np.array([0.0, 3.0])
    >>> theta = np.array([0.0, np.pi / 2])
    >>> r = Outer([(x, np.cos(theta)), (y, np.sin(theta))])
    >>> r.shape
    (2, 2)
    >>> np.round(np.asarray(r), 12).tolist()
    [[1.0, 0.0], [2.0, 3.0]]
    """

    def __init__(self, terms) -> None:
        terms = [(np.asarray(a, np.float64), np.asarray(b, np.float64)) for a, b in terms]
        if not terms or any(a.ndim != 1 or b.ndim != 1 for a, b in terms):
            raise ValueError("Outer needs at least one (a, b) pair of 1-d arrays")
        n, k = terms[0][0].size, terms[0][1].size
        if any(a.size != n or b.size != k for a, b in terms):
            raise ValueError("every a of an Outer has N values and every b K values")
        self.terms = tuple(terms)
        self.shape = (n, k)

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        # (K, N) in memory, returned as its (N, K) transpose: long inner loops for numpy.
        (a, b), rest = self.terms[0], self.terms[1:]
        out = np.multiply.outer(b, a)
        for a, b in rest:
            out += np.multiply.outer(b, a)
        out = out.T
        return out if dtype is None else out.astype(dtype, copy=False)


@dataclass
class Votes:
    """What a relation returns.

    Parameters
    ----------
    points : tuple of ndarray or Outer
        One array per target axis, in the axis's units, all broadcastable to ``(N, K)``:
        K points of the consistent set per source.  NaN marks a point that does not exist.
        An :class:`Outer` gives an ``(N, K)`` coordinate as a sum of outer products
        without materialising it.
    spread : tuple of bool or ndarray, optional
        Per axis, whether the tolerance delta widens the vote along it (a bool, or a
        boolean array broadcastable to ``(N, K)``).  An axis the relation enumerates bin by
        bin is not spread (its points are bin centres); default: every axis is spread.
    weight : ndarray, optional
        A factor on each point's vote, broadcastable to ``(N, K)``.
    distinct : bool
        The relation guarantees no two points of one source fall in the same bin (e.g. it
        enumerates one axis bin by bin and spreads only the others): the family then skips
        removing repeated bins.
    finite : bool
        The relation guarantees every point is finite (no NaN): the family skips checking.
    rows : ndarray of int, optional
        The sources (indices into ``src``) these votes are for; a relation may return a
        list of Votes, one per group of sources whose points have different shapes (e.g.
        lines enumerated along different axes).  Default: all sources.
    """

    points: tuple[np.ndarray, ...]
    spread: tuple[Any, ...] | None = None
    weight: np.ndarray | None = None
    distinct: bool = False
    finite: bool = False
    rows: np.ndarray | None = None


def _register_builtins() -> None:
    from netsim.relations import lines, rigid, time  # noqa: F401


_register_builtins()

__all__ = ["RELATIONS", "Axis", "Outer", "ReadoutValue", "RelationInfo", "Sources", "Space",
           "Votes", "relation", "relation_names"]
