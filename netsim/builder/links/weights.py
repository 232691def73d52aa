"""``weights``: an explicit dense or sparse matrix from source units to target units."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from netsim.builder.links.base import FIELDS_PARAM, IDENTITY, WEIGHT_PARAM, IncomingLink, LinkFamily
from netsim.errors import NetsimError
from netsim.registry import link_kind
from netsim.spec.schema import List, Scalar

PARAMS = {
    "fields": FIELDS_PARAM,
    "matrix": List(List(Scalar("float")), default=None, nullable=True,
                   doc="Dense weights, one row per target unit (flattened in C order), one "
                       "column per source unit."),
    "file": Scalar("str", default=None, nullable=True,
                   doc="A .npz written by scipy.sparse.save_npz, or a .npy dense matrix, "
                       "relative to the network file."),
    "weight": WEIGHT_PARAM,
}


def _matrix_path(spec_file: str | None, file: str) -> Path:
    base = Path(spec_file).parent if spec_file else Path(".")
    return base / file


def _load_matrix(spec_file: str | None, params, key: str) -> sp.csr_matrix:
    """The weight matrix; file errors are located at ``key`` (``links.<name>.file``)."""
    if params.get("matrix") is not None:
        return sp.csr_matrix(np.array(params["matrix"], dtype=float))
    path = _matrix_path(spec_file, params["file"])
    try:
        if path.suffix == ".npy":
            return sp.csr_matrix(np.load(path, allow_pickle=False))
        return sp.load_npz(path).tocsr()
    except (OSError, ValueError, TypeError, KeyError, zipfile.BadZipFile) as exc:
        raise NetsimError(f"cannot read weight matrix '{path}': {exc}", key=key) from None


@link_kind("weights", params=PARAMS)
class WeightLinks(LinkFamily):
    """Links given by a matrix ``W[target_unit, source_unit]`` (dense or scipy.sparse).

    A ``mask`` sets one enabled bit per source unit: a disabled source's column sends
    nothing (it is left out of sums, of a ``mean``'s weights and of ``max``/``min``/
    ``product``).

    Example (YAML)::

        lateral: {kind: weights, from: a, to: b.input, matrix: [[0, 1], [1, 0]]}
    """

    @staticmethod
    def check_spec(spec, link, error):
        LinkFamily.check_fields(spec, link, error)
        p = link.params
        if (p.get("matrix") is None) == (p.get("file") is None):
            raise error((), "give exactly one of 'matrix' or 'file'")
        if p.get("file") is not None and spec.file is not None:
            path = _matrix_path(spec.file, p["file"])
            if not path.is_file():
                raise error(("file",), f"weight matrix file not found (looked for {path})")
        m = p.get("matrix")
        if m is not None:
            widths = {len(r) for r in m}
            if len(widths) > 1:
                raise error(("matrix",), f"rows have different lengths {sorted(widths)}")
            src, tgt = spec.populations[link.source], spec.populations[link.target]
            known = all(q.kind != "retinotopic" or q.shape or spec.retina for q in (src, tgt))
            if known:
                n_s = int(np.prod(spec.shape_of(src.name)))
                n_t = int(np.prod(spec.shape_of(tgt.name)))
                if (len(m), widths.pop() if widths else 0) != (n_t, n_s):
                    raise error(("matrix",), f"shape mismatch: matrix is {len(m)} x "
                                f"{len(m[0]) if m else 0} but expected target units x source "
                                f"units = {n_t} x {n_s}")

    def __init__(self, spec, source, target, network_file=None):
        super().__init__(spec, source, target)
        which = "matrix" if spec.params.get("matrix") is not None else "file"
        key = f"links.{spec.name}.{which}"
        W = _load_matrix(network_file, spec.params, key) * float(spec.params.get("weight", 1.0))
        if W.shape != (target.size, source.size):
            raise NetsimError(f"shape mismatch: weight matrix is {W.shape[0]} x {W.shape[1]} "
                              f"but expected target units x source units = {target.size} x "
                              f"{source.size}", key=key)
        self.W = W.tocsr().astype(target.dtype)
        self.W.eliminate_zeros()
        coo = self.W.tocoo()
        self._rows_t, self._cols_s, self._vals = coo.row, coo.col, coo.data
        self._den = np.asarray(self.W.sum(axis=1)).reshape(target.shape).astype(target.dtype)

    @property
    def n_links(self) -> int:
        return int(self.W.nnz)

    def _bits_changed(self) -> None:
        on = self.enabled.reshape(-1)
        W = self.W if not self.masked else self.W @ sp.diags(on.astype(self.W.dtype))
        self._Weff = W.tocsr()
        self._den_eff = np.asarray(W.sum(axis=1)).reshape(self.target.shape).astype(
            self.target.dtype)
        self._live = on[self._cols_s]

    def evaluate(self, function, normalise):
        nf = len(self.fields)
        x = self.x().reshape(nf, -1)
        shape = (nf,) + self.target.shape
        W, den = (self._Weff, self._den_eff) if self.masked else (self.W, self._den)
        if function in ("sum", "mean"):
            num = (W @ x.T).T.reshape(shape)
            if function == "sum":
                return num
            if normalise:
                with np.errstate(divide="ignore", invalid="ignore"):
                    return np.where(den != 0, num / np.where(den != 0, den, 1), 0.0)
            return num, den
        ident = IDENTITY[function]
        ufunc = {"max": np.maximum, "min": np.minimum, "product": np.multiply}[function]
        out = np.full((nf, self.target.size), ident, self.target.dtype)
        rows, cols, vals = self._rows_t, self._cols_s, self._vals
        if self.masked:
            rows, cols, vals = rows[self._live], cols[self._live], vals[self._live]
        for f in range(nf):
            ufunc.at(out[f], rows, vals * x[f, cols])
        return out.reshape(shape)

    def incoming(self, index):
        flat = int(np.ravel_multi_index(index, self.target.shape))
        row = self.W.getrow(flat).tocoo()
        out = []
        for j, w in zip(row.col, row.data):
            src = tuple(int(i) for i in np.unravel_index(int(j), self.source.shape))
            x = self.source.state[(self._rows,) + src]
            out.append(IncomingLink(self.name, self.site, self.source.name, src, float(w),
                                    bool(self.enabled[src]), tuple(np.atleast_1d(x).tolist()),
                                    per_source=True))
        return out
