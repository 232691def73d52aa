"""``stencil``: a neighbourhood of offsets with weights, one enabled bit per unit and offset.

Target unit ``i`` receives from source unit ``i + offset`` for each offset.  A link whose
source would lie outside the population does not exist; that is the border rule: a
``mean`` site averages over the links that exist *and* are enabled, so at the image edge
Horn and Schunck's 1/6, 1/12 average renormalises over the neighbours present, and once a
``mask`` clears some bits (recursive filtering) it averages over the rest.

Speed: a 2-D family whose links are all enabled is summed by :class:`FlatSum`, which works
on the flattened (row-major) source with contiguous 1-D slices; every other case (masked
links, other numbers of axes, ``max``/``min``/``product`` sites) uses 2-D shifted slices.
``bench/hs.py`` measures the difference.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from netsim.builder.links.base import FIELDS_PARAM, IDENTITY, WEIGHT_PARAM, IncomingLink, LinkFamily
from netsim.registry import link_kind
from netsim.spec.schema import List, Scalar

PARAMS = {
    "fields": FIELDS_PARAM,
    "offsets": List(List(Scalar("int"), min_items=1), min_items=1,
                    doc="Offsets [d_row, d_col] (one entry per population axis) from the "
                        "target unit to its source."),
    "weights": List(Scalar("float"), default=None, nullable=True,
                    doc="One weight per offset (numbers or fractions such as 1/6); "
                        "default: all 1."),
    "weight": WEIGHT_PARAM,
}

#: :class:`FlatSum` keeps one (n_fields, H, W) buffer per distinct list of column offsets;
#: a stencil needing more than this many falls back to 2-D slices (memory, not speed).
MAX_FLAT_BUFFERS = 4


def _slices(offset, shape, pad):
    """Source slices into an array padded by ``pad`` for every target unit (the masked
    path and ``mask`` use them)."""
    return tuple(slice(p + d, p + d + n) for d, n, p in zip(offset, shape, pad))


def _crop(offset, shape):
    """``(target, source)`` boxes of the units whose link at ``offset`` exists.

    Examples
    --------
    >>> _crop((1, -1), (4, 5))
    ((slice(0, 3, None), slice(1, 5, None)), (slice(1, 4, None), slice(0, 4, None)))
    >>> _crop((7,), (4,))  # an offset longer than the axis: no link exists
    ((slice(0, 0, None),), (slice(0, 0, None),))
    """
    tgt, src = [], []
    for d, n in zip(offset, shape):
        lo = min(n, max(0, -d))
        hi = max(lo, n - max(0, d))
        tgt.append(slice(lo, hi))
        src.append(slice(lo + d, hi + d) if hi > lo else slice(0, 0))
    return tuple(tgt), tuple(src)


def _horner(terms):
    """Order ``(weight, key)`` terms for a nested sum with one multiply per weight.

    Returns ``(steps, w_last)`` with ``steps`` a list of ``(ratio, keys)``: start from
    zero; for each step multiply by ``ratio`` (None: the first step, nothing to scale)
    and add the terms ``keys``.  The result times ``w_last`` is ``sum_k w_k x_k``.  Zero
    weights are dropped.

    Examples
    --------
    >>> _horner([(1/12, "a"), (1/6, "b"), (1/12, "c")])
    ([(None, ['a', 'c']), (0.5, ['b'])], 0.16666666666666666)
    """
    groups = defaultdict(list)
    for w, key in terms:
        if w != 0.0:
            groups[float(w)].append(key)
    steps, prev = [], None
    for w, keys in sorted(groups.items()):
        steps.append((None if prev is None else prev / w, keys))
        prev = w
    return steps, (1.0 if prev is None else prev)


class FlatSum:
    """``sum_k w_k x[r + dr_k, c + dc_k]`` over the links that exist, for a 2-D stencil.

    numpy is fastest on contiguous 1-D slices, so the (n_fields, H, W) source is viewed as
    (n_fields, H * W): a shift by whole rows is then a contiguous slice whose rows outside
    the image simply fall outside the flat range.  Column shifts would wrap into the
    neighbouring row, so the offsets are split by row: for each distinct list ``D`` of
    column offsets that some (weight, dr) uses, ``z_D[r, c] = sum_{dc in D} x[r, c + dc]``
    is formed once with flat slices and its few wrapped columns are recomputed exactly;
    then each (weight, dr) adds ``z_D`` shifted by ``dr`` rows.  Terms of equal weight are
    added before one multiply (:func:`_horner`).  The result is exact (float rounding
    aside), including the border rule: a link whose source is outside does not exist.

    Call it with ``x`` (n_fields, H, W) and ``out`` (n_fields, H, W), both C-contiguous;
    it writes ``sum / w_last`` into ``out`` and returns ``w_last``.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(12.0).reshape(1, 3, 4)
    >>> flat = FlatSum([(0, -1), (0, 1), (-1, 0)], [1.0, 1.0, 1.0], (3, 4), 1, x.dtype)
    >>> out = np.empty_like(x)
    >>> scale = flat(x, out)
    >>> (scale * out)[0, 1].tolist()  # left + right + up, neighbours missing at the edge
    [5.0, 11.0, 14.0, 9.0]
    """

    def __init__(self, offsets, weights, shape, n_fields, dtype) -> None:
        H, W = self.shape = tuple(int(n) for n in shape)
        N = H * W
        rows = defaultdict(list)  # (weight, dr) -> column offsets
        for (dr, dc), w in zip(offsets, weights):
            if w != 0.0 and abs(dr) < H and abs(dc) < W:
                rows[(float(w), int(dr))].append(int(dc))
        profiles: dict[tuple[int, ...], None] = {}  # distinct column-offset lists, in order
        terms = []
        for (w, dr), dcs in rows.items():
            D = tuple(sorted(dcs))
            profiles[D] = None
            terms.append((w, (dr, D)))
        self._profiles = []
        for D in profiles:
            if D == (0,):
                continue
            lo, hi = max(0, -D[0]), N - max(0, D[-1])
            fix = []
            for c in range(W):
                if any(not 0 <= c + dc < W for dc in D):
                    fix.append((c, [c + dc for dc in D if 0 <= c + dc < W]))
            self._profiles.append((D, lo, hi, fix))
        self._buffers = {D: np.empty((n_fields, N), dtype) for D, *_ in self._profiles}
        steps, self.w_last = _horner(terms)
        plan, self.plan = [], []
        for ratio, keys in steps:
            keys = sorted(keys, key=lambda k: abs(k[0]))  # widest coverage first
            ops = []
            for dr, D in keys:
                s = dr * W
                t0, t1 = max(0, -s), N - max(0, s)
                ops.append((D, slice(t0, t1), slice(t0 + s, t1 + s)))
            plan.append((ratio, ops))
            self.plan.append((ratio, tuple(keys)))
        self._plan = plan
        # The same plan as (ratio, ((d_row, column offsets), ...)) per step: the order of
        # the operations, which the fused kernels (netsim.kernels.relax) follow.
        self.plan = tuple(self.plan)
        first = plan[0][1][0][1] if plan else slice(0, 0)
        self._blank = [r for r in (slice(0, first.start), slice(first.stop, N))
                       if r.stop > r.start]

    def __call__(self, x: np.ndarray, out: np.ndarray) -> float:
        n_f = x.shape[0]
        xf = x.reshape(n_f, -1)
        of = out.reshape(n_f, -1)
        if not self._plan:
            of.fill(0.0)
            return 1.0
        src = {(0,): xf}
        for D, lo, hi, fix in self._profiles:
            z = self._buffers[D]
            if len(D) == 1:
                np.copyto(z[:, lo:hi], xf[:, lo + D[0]:hi + D[0]])
            else:
                np.add(xf[:, lo + D[0]:hi + D[0]], xf[:, lo + D[1]:hi + D[1]], out=z[:, lo:hi])
                for dc in D[2:]:
                    z[:, lo:hi] += xf[:, lo + dc:hi + dc]
            z3 = z.reshape(x.shape)
            for c, cols in fix:
                if not cols:
                    z3[:, :, c] = 0.0
                    continue
                np.copyto(z3[:, :, c], x[:, :, cols[0]])
                for cc in cols[1:]:
                    z3[:, :, c] += x[:, :, cc]
            src[D] = z
        first = True
        for ratio, ops in self._plan:
            if ratio is not None and ratio != 1.0:
                of *= ratio
            for D, t, s in ops:
                if first:
                    np.copyto(of[:, t], src[D][:, s])
                    for r in self._blank:
                        of[:, r] = 0.0
                    first = False
                else:
                    of[:, t] += src[D][:, s]
        return self.w_last


@link_kind("stencil", params=PARAMS)
class StencilLinks(LinkFamily):
    """Neighbourhood links with per-offset weights (Horn-Schunck's averaging, (2.16)).

    Example (YAML), the Horn & Schunck neighbour average::

        avg:
          kind: stencil
          from: flow
          fields: [u, v]
          to: flow.avg
          offsets: [[-1, 0], [1, 0], [0, -1], [0, 1], [-1, -1], [-1, 1], [1, -1], [1, 1]]
          weights: [1/6, 1/6, 1/6, 1/6, 1/12, 1/12, 1/12, 1/12]
    """

    per_source = False  # one enabled bit per unit and offset: a mask cuts single links

    @staticmethod
    def check_spec(spec, link, error):
        LinkFamily.check_fields(spec, link, error)
        LinkFamily.same_shape(spec, link, error)
        ndim = spec.populations[link.source].ndim
        for i, off in enumerate(link.params["offsets"]):
            if len(off) != ndim:
                raise error(("offsets", i), f"offset {list(off)} has {len(off)} entries but "
                            f"population '{link.source}' has {ndim} axes")
        w = link.params.get("weights")
        if w is not None and len(w) != len(link.params["offsets"]):
            raise error(("weights",), f"{len(w)} weights for {len(link.params['offsets'])} "
                        f"offsets; expected one weight per offset")

    def __init__(self, spec, source, target):
        super().__init__(spec, source, target)
        p = spec.params
        self.offsets = np.array(p["offsets"], dtype=np.int64)
        scale = float(p.get("weight", 1.0))
        w = p.get("weights")
        self.weights = scale * (np.ones(len(self.offsets)) if w is None else np.array(w, float))
        shape = target.shape
        self.pad = tuple(int(np.abs(self.offsets[:, k]).max()) for k in range(len(shape)))
        self._src = [_slices(o, shape, self.pad) for o in self.offsets]
        crops = [_crop(o, shape) for o in self.offsets]
        # Link k exists at the units of box _tgt[k]; their sources are box _from[k].
        self._tgt = [(slice(None),) + t for t, _ in crops]
        self._from = [(slice(None),) + f for _, f in crops]
        # exists[k, i]: the source of link k at unit i lies inside the population.
        K = len(self.offsets)
        self.exists = np.zeros((K,) + shape, bool)
        for k, (t, _) in enumerate(crops):
            self.exists[(k,) + t] = True
        self.enabled = np.ones((K,) + shape, bool)
        self.masked = False  # True once a mask has cleared any bit
        n_f = len(self.fields)
        dt = target.dtype
        self._padded = {}
        self._acc = np.empty((n_f,) + shape, dt)
        self._tmp = np.empty((n_f,) + shape, dt)
        # Unmasked sums: offsets that share a weight are added before one multiply.
        self._steps, self._w_last = _horner([(w, k) for k, w in enumerate(self.weights)])
        self._flat = None
        if len(shape) == 2:
            flat = FlatSum(self.offsets, self.weights, shape, n_f, dt)
            if len(flat._buffers) <= MAX_FLAT_BUFFERS:
                self._flat = flat
        self._refresh()

    @property
    def n_links(self) -> int:
        return int(self.exists.sum())

    def set_enabled(self, enabled: np.ndarray) -> bool:
        """Replace the enabled bits; return whether any changed."""
        if np.array_equal(enabled, self.enabled):
            return False
        self.enabled[...] = enabled
        self.masked = not bool(self.enabled[self.exists].all())
        self._refresh()
        return True

    def _refresh(self) -> None:
        live = self.exists & self.enabled
        self._weff = self.weights.reshape((-1,) + (1,) * (live.ndim - 1)) * live
        den = self._weff.sum(axis=0)
        dt = self.target.dtype
        with np.errstate(divide="ignore"):
            inv = np.where(den != 0, 1.0 / np.where(den != 0, den, 1), 0.0)
        self._den = den.astype(dt)
        self._inv_den = inv.astype(dt)
        # The unmasked paths leave the sum divided by their w_last: fold it in once.
        w_last = self._flat.w_last if self._flat is not None else self._w_last
        self._scaled_inv_den = (w_last * inv).astype(dt)
        self._live = live

    def _pad(self, fill: float) -> np.ndarray:
        buf = self._padded.get(fill)
        shape = self.target.shape
        if buf is None:
            full = (len(self.fields),) + tuple(n + 2 * p for n, p in zip(shape, self.pad))
            buf = self._padded[fill] = np.full(full, fill, self.target.dtype)
        inner = (slice(None),) + tuple(slice(p, p + n) for n, p in zip(shape, self.pad))
        buf[inner] = self.x()
        return buf

    def _weighted_sum(self, normalise: bool) -> np.ndarray:
        """``sum_k w_k x[i + offset_k]`` over live links, divided by the summed live
        weights when ``normalise``; a reused buffer."""
        acc = self._acc
        if not self.masked:
            if self._flat is not None:
                w_last = self._flat(np.ascontiguousarray(self.x()), acc)
            else:
                w_last = self._padded_sum(acc)
            if normalise:
                acc *= self._scaled_inv_den
            elif w_last != 1.0:
                acc *= w_last
            return acc
        xp = self._pad(0.0)
        tmp = self._tmp
        acc.fill(0.0)
        for k in range(len(self.offsets)):
            np.multiply(xp[(slice(None),) + self._src[k]], self._weff[k], out=tmp)
            acc += tmp
        if normalise:
            acc *= self._inv_den
        return acc

    def _padded_sum(self, acc: np.ndarray) -> float:
        """Unmasked sum divided by ``w_last`` with shifted slices of a zero-padded copy
        (any number of axes); returns ``w_last``."""
        if not self._steps:
            acc.fill(0.0)
            return 1.0
        xp = self._pad(0.0)
        first = True
        for ratio, ks in self._steps:
            if ratio is not None and ratio != 1.0:
                acc *= ratio
            for k in ks:
                src = xp[(slice(None),) + self._src[k]]
                if first:
                    np.copyto(acc, src)
                    first = False
                else:
                    acc += src
        return self._w_last

    def evaluate(self, function, normalise):
        if function == "sum":
            return self._weighted_sum(False)
        if function == "mean":
            if normalise:
                return self._weighted_sum(True)
            return self._weighted_sum(False).copy(), self._den
        # max / min / product: boxes of existing links, so no padding value is ever
        # weighted (a weight times a padded -inf could otherwise flip sign or give nan).
        ident = IDENTITY[function]
        x = self.x()
        ufunc = {"max": np.maximum, "min": np.minimum, "product": np.multiply}[function]
        out = np.full((len(self.fields),) + self.target.shape, ident, self.target.dtype)
        for k in range(len(self.offsets)):
            t = self._tgt[k]
            v = self.weights[k] * x[self._from[k]]
            if self.masked:
                v = np.where(self._live[(k,) + t[1:]], v, ident)
            o = out[t]
            ufunc(o, v, out=o)
        return out

    def incoming(self, index):
        index = tuple(index)
        out = []
        for k, o in enumerate(self.offsets):
            if not self.exists[(k,) + index]:
                continue
            src = tuple(int(i + d) for i, d in zip(index, o))
            x = self.source.state[(self._rows,) + src]
            out.append(IncomingLink(self.name, self.site, self.source.name, src,
                                    float(self.weights[k]), bool(self.enabled[(k,) + index]),
                                    tuple(np.atleast_1d(x).tolist())))
        return out
