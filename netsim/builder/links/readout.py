"""``readout``: the winning value(s) of a parameter population, handed on to later links.

A readout family reads a parameter (or value) population's previous state, finds its
peaks (the units a ``winner_take_all`` population leaves on, or local maxima of an
accumulator), refines each to sub-bin precision and offers them, in axis units, to the
relations of ``constraint`` families that name it in ``readouts`` (the b1* of a Hough
decomposition, Section 4) and to ``result.json``.  Like every link it reads only the
previous state: a relation evaluated in step t + 1 sees the peaks of the state after
step t.  It has no target site (no ``to``).
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator

import numpy as np
from skimage.feature import peak_local_max

from netsim.errors import closest
from netsim.registry import link_kind
from netsim.relations import ReadoutValue
from netsim.spec.schema import Scalar

PARAMS = {
    "field": Scalar("str", default=None, nullable=True,
                    doc="Field whose peaks are read; default: the population's output."),
    "k": Scalar("int", default=1, exclusive_minimum=0, doc="Number of peaks (top-k)."),
    "min_separation": Scalar("int", default=1, exclusive_minimum=0,
                             doc="Peaks are local maxima in a (2s+1)^d box and at least s "
                                 "bins apart (skimage.feature.peak_local_max's "
                                 "min_distance)."),
    "threshold": Scalar("float", default=0.0,
                        doc="A peak's value (e.g. its confidence C) must exceed this."),
    "refine": Scalar("str", default="centroid", choices=("centroid", "quadratic", "none"),
                     doc="Sub-bin refinement: centroid of the values in a (2 radius + 1)^d "
                         "window, a 3-point parabola per axis, or none (the bin centre)."),
    "radius": Scalar("int", default=1, minimum=0,
                     doc="Half-width in bins of the centroid window."),
    "values_from": Scalar("str", default=None, nullable=True,
                          doc="Population (same axes) whose values are used for the "
                              "refinement and the confidence, e.g. the accumulator behind "
                              "a winner-take-all population; default: the source."),
    "values_field": Scalar("str", default=None, nullable=True,
                           doc="Field of values_from; default: its output."),
    "offset_by": Scalar("str", default=None, nullable=True,
                        doc="A readout of a coarser space whose best value this space's "
                            "axes are offsets from (coarse-to-fine re-centring): the values "
                            "read are that value plus the offsets, on its axes. No peak "
                            "there: none here."),
}

#: The step a simulator is computing (an object unique to that step) while its units run,
#: else None.  A readout reads its source's *state*, which no unit writes during a step
#: (they write ``next``), so within one step every read of a readout has one answer:
#: it is computed once and handed to every later reader of that step.
_STEP: contextvars.ContextVar = contextvars.ContextVar("netsim_step", default=None)


@contextlib.contextmanager
def one_step() -> Iterator[None]:
    """Within this block, each readout's peaks are computed at most once (the simulator
    wraps its units' evaluation and the masks in it, not the swap after them).

    Examples
    --------
    >>> with one_step():
    ...     _STEP.get() is not None
    True
    >>> _STEP.get() is None
    True
    """
    token = _STEP.set(object())
    try:
        yield
    finally:
        _STEP.reset(token)


def current_step() -> object | None:
    """The token of the simulator step being evaluated (inside :func:`one_step`), else
    None: objects computed from the state within one step may be reused for the rest of
    it, since no unit writes a population's state before the swap.

    Examples
    --------
    >>> current_step() is None
    True
    >>> with one_step():
    ...     a = current_step()
    ...     a is current_step() and a is not None
    True
    """
    return _STEP.get()


def refine_peak(values: np.ndarray, peak: tuple[int, ...], method: str, radius: int = 1
                ) -> np.ndarray:
    """Sub-bin position of ``peak`` in ``values`` as fractional bin indices, ``(ndim,)``.

    ``centroid``: the values-weighted mean index over the window (negative values count
    0); ``quadratic``: per axis, the vertex of the parabola through the peak and its two
    neighbours, clamped to half a bin (no shift at an edge or where it is not concave).

    Examples
    --------
    >>> v = np.array([0.0, 1.0, 3.0, 2.0, 0.0])
    >>> float(refine_peak(v, (2,), "centroid")[0])
    2.1666666666666665
    >>> float(refine_peak(v, (2,), "quadratic")[0])
    2.1666666666666665
    """
    peak = tuple(int(i) for i in peak)
    out = np.array(peak, np.float64)
    if method == "none":
        return out
    if method == "centroid":
        window = tuple(slice(max(0, i - radius), min(n, i + radius + 1))
                       for i, n in zip(peak, values.shape))
        w = np.clip(values[window], 0.0, None)
        total = w.sum()
        if total > 0:
            grids = np.meshgrid(*(np.arange(s.start, s.stop) for s in window), indexing="ij")
            out = np.array([(g * w).sum() / total for g in grids])
        return out
    for d, (i, n) in enumerate(zip(peak, values.shape)):
        if i == 0 or i == n - 1:
            continue
        idx = list(peak)
        idx[d] = i - 1
        fm = values[tuple(idx)]
        idx[d] = i + 1
        fp = values[tuple(idx)]
        f0 = values[peak]
        den = fm - 2.0 * f0 + fp
        if den < 0:
            out[d] = i + float(np.clip(0.5 * (fm - fp) / den, -0.5, 0.5))
    return out


@link_kind("readout", params=PARAMS, no_target=True)
class ReadoutLinks:
    """Peaks of a parameter population with sub-bin refinement: b1* for later transforms.

    The maxima b* of <a1, b1, f1> that a decomposed transform <(a, b1*), b2, f2> reads
    (Section 4, "Hough Decompositions"); also the FOE and time to adjacency of Section 3.

    Example (YAML), the focus of expansion in ``networks/foe.yaml``::

        foe_star: {kind: readout, from: foe_peaks, values_from: foe, refine: centroid,
                   radius: 2}
    """

    @staticmethod
    def check_spec(spec, link, error):
        src = spec.populations[link.source]
        if src.kind not in ("parameter", "value"):
            raise error(("from",), f"a readout reads a parameter or value population; "
                        f"'{src.name}' is {src.kind}")
        p = link.params
        f = p.get("field")
        if f is not None and f not in src.fields:
            raise error(("field",), f"population '{src.name}' has no field '{f}'; expected "
                        f"one of {', '.join(src.fields)}" + closest(f, src.fields))
        vf = p.get("values_from")
        if vf is not None:
            if vf not in spec.populations:
                raise error(("values_from",), f"no population named '{vf}'; expected one "
                            f"of {', '.join(spec.populations)}" + closest(vf, spec.populations))
            other = spec.populations[vf]
            if other.kind == "retinotopic" or spec.shape_of(vf) != spec.shape_of(src.name):
                raise error(("values_from",), f"population '{vf}' must have the axes of "
                            f"'{src.name}' ({list(spec.shape_of(src.name))} bins)")
            g = p.get("values_field")
            if g is not None and g not in other.fields:
                raise error(("values_field",), f"population '{vf}' has no field '{g}'"
                            + closest(g, other.fields))
        base = p.get("offset_by")
        if base is not None:
            readouts = [n for n, ls in spec.links.items() if ls.kind == "readout"]
            if base not in readouts or base == link.name:
                raise error(("offset_by",), f"no other readout named '{base}'; expected one "
                            f"of {', '.join(r for r in readouts if r != link.name)}"
                            + closest(base, readouts))
            seen, name = {link.name}, base
            while name is not None:  # a chain of offsets must end
                if name in seen:
                    raise error(("offset_by",), f"readouts offset each other in a circle "
                                f"through '{name}'")
                seen.add(name)
                name = spec.links[name].params.get("offset_by")
            other = spec.populations[spec.links[base].source]
            if len(other.axes) != len(src.axes):
                raise error(("offset_by",), f"readout '{base}' has {len(other.axes)} axes "
                            f"but '{src.name}' has {len(src.axes)}; offsets add axis by axis")

    def __init__(self, spec, source, values=None):
        self.name = spec.name
        self.spec = spec
        self.source = source
        self.target = None
        p = spec.params
        self.field = source.index[p.get("field") or source.output]
        self.values_pop = values if values is not None else source
        vf = p.get("values_field") or self.values_pop.output
        self.values_field = self.values_pop.index[vf]
        self.k = int(p.get("k", 1))
        self.sep = int(p.get("min_separation", 1))
        self.threshold = float(p.get("threshold", 0.0))
        self.refine = p.get("refine", "centroid")
        self.radius = int(p.get("radius", 1))
        self.axes = tuple(a["name"] for a in source.axes)
        self.offset_by = None  # the coarse readout, wired by the builder (offset_by)

    @property
    def n_links(self) -> int:
        return self.source.size

    @property
    def upstream(self) -> set[str]:
        """Populations this readout's value depends on (its source, values_from and the
        readouts it is an offset from)."""
        out = {self.source.name, self.values_pop.name}
        if self.offset_by is not None:
            out |= self.offset_by.upstream
        return out

    @property
    def base(self) -> ReadoutLinks:
        """The readout at the end of this one's ``offset_by`` chain (itself when it has
        none): the space whose axes and units its values are reported on."""
        ro = self
        while ro.offset_by is not None:
            ro = ro.offset_by
        return ro

    @property
    def peak_sources(self) -> set[str]:
        """The populations whose peaks this readout reports (its source, and those of the
        readouts it is an offset from): the path its value takes through the network."""
        out = {self.source.name}
        if self.offset_by is not None:
            out |= self.offset_by.peak_sources
        return out

    @property
    def reads(self):
        return (f"{self.source.name}.{self.source.fields[self.field]}",)

    def read(self, probe: bool = False) -> ReadoutValue:
        """The peaks of the source's current state (the previous state during a step)."""
        step = _STEP.get()
        if not probe and step is not None:
            memo = self.__dict__.get("_memo")
            if memo is not None and memo[0] is step:
                return memo[1]
            value = self._read()
            self._memo = (step, value)
            return value
        return self._read(probe)

    def _read(self, probe: bool = False) -> ReadoutValue:
        centres = self.source.axis_centres()
        if probe:
            mid = np.array([[c[c.size // 2] for c in centres]])
            return ReadoutValue(self.axes, mid, np.ones(1), np.zeros((1, len(centres)), int))
        x = self.source.state[self.field]
        vals = self.values_pop.state[self.values_field]
        # Peaks depend only on these two arrays: reuse the last answer while they are equal
        # (a relation reading several readouts evaluates them every step).
        last = getattr(self, "_last", None)
        base = self.offset_by.read() if self.offset_by is not None else None
        if last is not None and np.array_equal(last[0], x) and np.array_equal(last[1], vals) \
                and _same(last[3], base):
            return last[2]
        result = self._peaks(x, vals, centres)
        if self.offset_by is not None:
            result = _offset(result, base)
        self._last = (x.copy(), vals.copy(), result, base)
        return result

    def _peaks(self, x: np.ndarray, vals: np.ndarray, centres: list) -> ReadoutValue:
        peaks = best_peak(x, self.sep, self.threshold) if self.k == 1 else \
            peak_local_max(x, min_distance=self.sep, threshold_abs=self.threshold,
                           num_peaks=self.k, exclude_border=False)
        if peaks.size:
            # Strictly above the threshold and positive; best first (peak_local_max sorts).
            conf = x[tuple(peaks.T)]
            keep = (conf > self.threshold) & (conf > 0)
            peaks = peaks[keep]
        pos, conf = [], []
        for pk in peaks:
            f = refine_peak(vals, tuple(pk), self.refine, self.radius)
            pos.append([np.interp(fi, np.arange(c.size), c) if c.size > 1 else c[0]
                        for fi, c in zip(f, centres)])
            conf.append(float(vals[tuple(pk)]))
        ndim = len(centres)
        return ReadoutValue(self.axes, np.array(pos, np.float64).reshape(-1, ndim),
                            np.array(conf, np.float64), np.asarray(peaks, int).reshape(-1, ndim))

    def report(self) -> dict:
        """``result.json``'s entry: axes, values, confidences and bins of the peaks."""
        r = self.read()
        return {"population": self.source.name, "axes": list(r.axes),
                "values": r.values.tolist(), "confidence": r.confidence.tolist(),
                "bins": r.bins.tolist()}


def best_peak(x: np.ndarray, min_distance: int, threshold: float) -> np.ndarray:
    """``peak_local_max(x, min_distance=min_distance, threshold_abs=threshold,
    num_peaks=1, exclude_border=False)``, the same peak, without its maximum filter.

    The global maximum is always a local maximum, and of several equal ones
    ``peak_local_max`` keeps the first in C order (a stable sort of the candidates in
    ``numpy.nonzero`` order): ``numpy.argmax``'s.  It finds none when the maximum is not
    above the threshold, or when the image is constant (with a window wider than one
    bin: every bin is then its window's maximum, "a trivial image").  A space with a
    non-finite value goes to ``peak_local_max`` itself.  Every readout of one winner (the
    default ``k: 1``) reads its space at every step it changes; the maximum filter was
    most of that time.

    Examples
    --------
    >>> x = np.array([[0.0, 2.0, 1.0], [2.0, 0.0, 0.0]])
    >>> best_peak(x, 1, 0.0).tolist(), peak_local_max(x, 1, 0.0, num_peaks=1,
    ...                                               exclude_border=False).tolist()
    ([[0, 1]], [[0, 1]])
    >>> best_peak(np.ones((3, 3)), 1, 0.0).shape
    (0, 2)
    """
    flat = x.reshape(-1)
    if not np.isfinite(flat).all():
        return peak_local_max(x, min_distance=min_distance, threshold_abs=threshold,
                              num_peaks=1, exclude_border=False)
    none = np.zeros((0, x.ndim), np.intp)
    if flat.size == 0:
        return none
    j = int(np.argmax(flat))
    top = flat[j]
    if not top > threshold:
        return none
    if flat.size > 1 and min_distance >= 1 and top == flat.min():  # a trivial image
        return none
    return np.array([np.unravel_index(j, x.shape)], np.intp)


def _same(a: ReadoutValue | None, b: ReadoutValue | None) -> bool:
    if a is None or b is None:
        return a is b
    return np.array_equal(a.values, b.values)


def _offset(fine: ReadoutValue, base: ReadoutValue) -> ReadoutValue:
    """``fine``'s offsets added to ``base``'s best value, on ``base``'s axes."""
    if not base.found:
        ndim = len(base.axes)
        return ReadoutValue(base.axes, np.zeros((0, ndim)), np.zeros(0),
                            np.zeros((0, ndim), int))
    return ReadoutValue(base.axes, fine.values + base.best[None, :], fine.confidence,
                        fine.bins)


def readout_report(model, stimulus=None) -> dict:
    """Every readout of ``model`` and, where the stimulus's ``meta["truth"]`` names the
    readout's axes, the errors of the best peak against it.

    Examples
    --------
    >>> readout_report(type("M", (), {"readouts": {}})())
    {}
    """
    truth = (getattr(stimulus, "meta", None) or {}).get("truth") or {}
    out = {}
    for name, ro in getattr(model, "readouts", {}).items():
        entry = ro.report()
        known = [i for i, a in enumerate(entry["axes"]) if a in truth]
        if known and entry["values"]:
            best = entry["values"][0]
            errs = {entry["axes"][i]: best[i] - float(truth[entry["axes"][i]]) for i in known}
            entry["truth"] = {a: float(truth[a]) for a in errs}
            entry["error"] = errs
            entry["error_norm"] = float(np.sqrt(sum(e * e for e in errs.values())))
        out[name] = entry
    return out
