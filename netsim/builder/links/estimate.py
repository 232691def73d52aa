"""``rigid_estimate``: the rigid motion a decomposition's readouts hold, sent to every unit.

The (|Omega|, v_Tk) decomposition of Section 4 leaves its answer in readouts: the axis
omega (coarse, and rescaled around the maximum), the three (|Omega|, v_Tk) maxima and their
finer offsets.  This family combines them into one motion, exactly as the relations of
:mod:`netsim.relations.rigid` do (:func:`~netsim.relations.rigid.estimate_from_readouts`:
the sign of the folded axis from the magnitude stage, |Omega| agreed by the three spaces
with the spread of their slopes as weights), advances the origin by (4.2) to the frame's
time (:func:`~netsim.relations.rigid.advanced_translation`), and delivers the result as
:data:`ESTIMATE_FIELDS` to *every* unit of its target site: one link from the readouts to
each unit.  That is how a per-record unit (``consistency``, ``axis_consistency``) is fed
the winning parameters, and how a one-unit value population holds the estimate as network
state (``networks/rigid_bodies.yaml``: ``motion_<b>``; ``networks/rigid_motion.yaml``:
``motion`` and ``motion_frames``).

Two ways to agree on |Omega|.  Without ``magnitude`` the three (|Omega|, v_Tk) maxima are
reconciled (:func:`reconcile`, ``combine: ridge``, the several-bodies network) or averaged
with the spread of their slopes as weights (``combine: slope_spread``).  With
``magnitude`` (the one-body networks' spin stage, signed |Omega| from record pairs) the
spaces' first axis is relative to the spin readout M* and |Omega| is M* itself
(:func:`~netsim.relations.rigid.estimate_from_readouts`, the same function the
translation relations use).  ``origin`` says where the spaces' v_T was voted: at origin0,
at the enabled records' centroid c (carried to origin0 by (2.5), v_T + Omega x (origin0 -
c)), at x_b(t) (``advanced``), or at the screw axis point (``screw``, the nine-frame sums:
only |Omega| and the slide along the axis are known).

Its ``from`` is the records population (fields x, y, z, and t if it has one): the slope
weights are taken over its (enabled) records and the frame's time is their largest ``t``
(without a ``t`` field, ``reference_time``: then x_b = origin0 and v_b = v_T, e.g. one
frame of 3-d flow per pixel).  A mask on it
(one bit per record) leaves records out of both.
"""

from __future__ import annotations

import numpy as np

from netsim.builder.links.base import IncomingLink, LinkFamily
from netsim.errors import closest
from netsim.registry import link_kind
from netsim.rigid.vec import cross3
from netsim.spec.schema import List, Scalar

#: What a ``rigid_estimate`` family delivers, in this order.  ``found``: 0 nothing, 1 the
#: axis only, 2 the whole motion.  ``omega_*``: the unit axis (sign resolved once the
#: magnitude is found); ``Omega_*``: |Omega| omega (0 until found); ``vT_*``: the velocity
#: of the body point at ``origin0`` in the frame (the per-frame spaces' v_T); ``xb_*``:
#: the origin advanced by (4.2), x_b(t) = x_b(t0) + (t - t0) v_b; ``vb_*``: v_b there;
#: ``t``: the frame's time; ``origin_*``: the point the (|Omega|, v_Tk) spaces voted about
#: (``origin``: origin0, the records' centroid, x_b(t); NaN for the screw point) and
#: ``vorigin_*`` the velocity they found there (their v_T as voted); ``mag_*``: the three
#: spaces' signed |Omega| (with ``magnitude``, M* times their relative axis).  Where a
#: field cannot be known (``origin: screw``: v_T at origin0, x_b, v_b) it is NaN.
ESTIMATE_FIELDS = ("found", "omega_x", "omega_y", "omega_z", "Omega_x", "Omega_y", "Omega_z",
                   "vT_x", "vT_y", "vT_z", "xb_x", "xb_y", "xb_z", "vb_x", "vb_y", "vb_z", "t",
                   "origin_x", "origin_y", "origin_z", "vorigin_x", "vorigin_y", "vorigin_z",
                   "mag_x", "mag_y", "mag_z")

_NAMES = List(Scalar("str"), default=[], doc="Readout families (see the roles below).")
PARAMS = {
    "readouts": _NAMES,
    "omega": List(Scalar("str"), min_items=1, max_items=2,
                  doc="Readouts of the omega spaces: [coarse] or [coarse, fine] (tangent "
                      "offsets around the coarse maximum)."),
    "translation": List(Scalar("str"), default=[], max_items=3,
                        doc="Readouts of the (|Omega|, v_Tx), (|Omega|, v_Ty), "
                            "(|Omega|, v_Tz) spaces, in that order (empty: the axis only)."),
    "translation_fine": List(Scalar("str"), default=[], max_items=3,
                             doc="Readouts of the finer offset spaces around them."),
    "origin0": List(Scalar("float"), default=[0.0, 0.0, 0.0], min_items=3, max_items=3,
                    doc="The fixed point the per-frame spaces' v_T is the velocity of, and "
                        "x_b at the reference time (the paper: the viewer's origin)."),
    "reference_time": Scalar("float", default=0.0, doc="Time of origin0 (records' t)."),
    "magnitude": List(Scalar("str"), default=[], max_items=1,
                      doc="The spin space's readout (rigid_magnitude_from_velocity_"
                          "differences), as the translation links' magnitude: the spaces' "
                          "first axis is relative, |Omega| = M* r (fine: M* (1 + dr)), and "
                          "|Omega| is M* itself (combine is then unused)."),
    "origin": Scalar("str", default="fixed",
                     choices=("fixed", "centroid", "advanced", "screw"),
                     doc="The point the translation spaces voted about, as their links' "
                         "origin: fixed (origin0), centroid (the enabled records' "
                         "centroid; v_T carried to origin0 by (2.5), v_T + Omega x "
                         "(origin0 - c)), advanced (x_b(t) by (4.2): their v_T is v_b), "
                         "screw (the screw axis point: their v_T is the slide along it; "
                         "v_T at origin0, x_b, v_b are NaN)."),
    "combine": Scalar("str", default="ridge", choices=("ridge", "slope_spread"),
                      doc="Without magnitude, how the three spaces' |Omega| are agreed: "
                          "ridge (reconcile: weights var(s_k) / (mean(s_k)^2 + a_k^2) about "
                          "the voted point, each v_Tk slid along its ridge) or slope_spread "
                          "(weights var(s_k) about origin0, v_T as read: "
                          "netsim.relations.rigid.estimate_from_readouts)."),
    "sign": Scalar("str", default="peak", choices=("peak", "fit"),
                   doc="The sense of rotation: peak, the sign of the (|Omega|, v_Tk) "
                       "maxima (against the axis read now); fit, of Omega and -Omega the one "
                       "whose (4.6) residual over the enabled records is smaller at the "
                       "median (needs origin: centroid, where v_T does not depend on it).  "
                       "The spaces were voted with the axis of the step before: when the "
                       "readout turns it end for end between the two (an axis near the "
                       "chart's fold), peak gives -Omega for a step or two."),
}
_RECORD = ("x", "y", "z", "t")


@link_kind("rigid_estimate", params=PARAMS)
class RigidEstimateLinks(LinkFamily):
    """The rigid motion of a decomposition's readouts, at every unit of the target site.

    The target site receives :data:`ESTIMATE_FIELDS` (26 fields, the same at every unit);
    ``from`` is the records population (its fields x, y, z and, if it has one, t).

    Example (YAML), from ``networks/rigid_bodies.yaml``::

        motion_est_1:
          kind: rigid_estimate
          from: records
          to: consistent_1.motion
          readouts: [omega_star_1, omega_fine_star_1, Tx_star_1, ...]
          omega: [omega_star_1, omega_fine_star_1]
          translation: [Tx_star_1, Ty_star_1, Tz_star_1]
          translation_fine: [Tx_fine_star_1, Ty_fine_star_1, Tz_fine_star_1]

    Examples
    --------
    A coarse axis readout and three (|Omega|, v_Tk) peaks agreeing on |Omega| = 0.05: every
    unit of the target receives the motion (found = 2, Omega = 0.05 omega).

    >>> from netsim.builder.builder import build
    >>> from netsim.spec.network import network_from_data
    >>> ax = lambda n: {"name": n, "range": [-1, 1], "bins": 21}
    >>> pops = {"records": {"kind": "retinotopic", "fields": ["x", "y", "z", "t"]},
    ...         "w": {"kind": "parameter", "axes": [ax("omega_y"), ax("omega_z")]},
    ...         "motion": {"kind": "retinotopic", "fields": list(ESTIMATE_FIELDS),
    ...                    "unit": {"function": "delay"}, "sites": {"input": {}}}}
    >>> links = {"w_star": {"kind": "readout", "from": "w", "refine": "none"}}
    >>> for k in "xyz":
    ...     pops[f"T{k}"] = {"kind": "parameter", "axes": [ax("m"), ax("v")]}
    ...     links[f"T{k}_star"] = {"kind": "readout", "from": f"T{k}", "refine": "none"}
    >>> links["est"] = {"kind": "rigid_estimate", "from": "records", "to": "motion.input",
    ...     "readouts": ["w_star", "Tx_star", "Ty_star", "Tz_star"], "omega": ["w_star"],
    ...     "translation": ["Tx_star", "Ty_star", "Tz_star"]}
    >>> model = build(network_from_data({"name": "e", "retina": [1, 3],
    ...                                  "populations": pops, "links": links}))
    >>> P = model.populations
    >>> P["w"].state[P["w"].index["output"], 10, 10] = 1.0         # omega = (1, 0, 0)
    >>> for k in "xyz":                                            # |Omega| = 0.1, v_T = 0.2
    ...     P[f"T{k}"].state[P[f"T{k}"].index["output"], 11, 12] = 1.0
    >>> est = model.links["est"].evaluate("sum", True)
    >>> est.shape, est[:, 0, 2].round(3).tolist()[:7]
    ((26, 1, 3), [2.0, 1.0, 0.0, 0.0, 0.1, 0.0, 0.0])
    >>> est[7:10, 0, 0].round(3).tolist()
    [0.2, 0.2, 0.2]
    """

    #: The builder hands this family the model's readouts (as it does a constraint's).
    reads_readouts = True
    #: Fields every link of the family carries (checked against the target site's).
    carries = len(ESTIMATE_FIELDS)

    @staticmethod
    def check_spec(spec, link, error):
        src = spec.populations[link.source]
        missing = [f for f in _RECORD[:3] if f not in src.fields]
        if missing:
            raise error(("from",), f"population '{src.name}' has no field "
                        f"{', '.join(repr(f) for f in missing)}; a rigid_estimate reads the "
                        f"records' x, y, z (and t when they have it)")
        p = link.params
        names = LinkFamily.check_readouts(spec, link, error)
        for role in ("omega", "translation", "translation_fine", "magnitude"):
            for i, name in enumerate(p.get(role) or ()):
                if name not in names:
                    raise error((role, i), f"'{name}' is not among this link's readouts; "
                                f"expected one of {', '.join(names) or '(none)'}"
                                + closest(name, names))
        if len(p.get("translation") or ()) not in (0, 3):
            raise error(("translation",), "expected three readouts (x, y, z) or none")
        if len(p.get("translation_fine") or ()) not in (0, 3):
            raise error(("translation_fine",), "expected three readouts (x, y, z) or none")
        _check_voters(spec, p, error)
        if p.get("origin", "fixed") in ("advanced", "screw") and not p.get("magnitude") \
                and p.get("combine", "ridge") == "ridge":
            raise error(("origin",), f"origin '{p['origin']}' moves with the body, so the "
                        f"ridge has no fixed point to weigh slopes about; give magnitude "
                        f"(the spin readout) or combine: slope_spread")
        if p.get("sign", "peak") == "fit":
            if p.get("origin", "fixed") != "centroid":
                raise error(("sign",), f"sign 'fit' compares the two senses about the point "
                            f"the spaces voted around, where v_T does not depend on them; "
                            f"expected origin: centroid, found {p.get('origin', 'fixed')!r}")
            missing = [f for f in ("vx", "vy", "vz") if f not in src.fields]
            if missing:
                raise error(("sign",), f"sign 'fit' reads the records' velocities, but "
                            f"population '{src.name}' has no field "
                            f"{', '.join(repr(f) for f in missing)}")

    def __init__(self, spec, source, target, readouts=None):
        super().__init__(spec, source, target)
        p = spec.params
        self.fields = tuple(f for f in _RECORD if f in source.index)  # t is optional
        self.field_index = [source.index[f] for f in self.fields]
        self._rows = self.field_index
        self.n_out = len(ESTIMATE_FIELDS)
        self.readout_names = tuple(p.get("readouts") or ())
        self.readouts = {n: readouts[n] for n in self.readout_names} if readouts else {}
        self.omega = tuple(p["omega"])
        self.translation = tuple(p.get("translation") or ())
        self.translation_fine = tuple(p.get("translation_fine") or ())
        self.origin0 = np.asarray(p.get("origin0", (0.0, 0.0, 0.0)), float)
        self.t0 = float(p.get("reference_time", 0.0))
        self.magnitude = tuple(p.get("magnitude") or ())
        self.origin = str(p.get("origin", "fixed"))
        self.combine = str(p.get("combine", "ridge"))
        self.sign_fit = p.get("sign", "peak") == "fit"
        if self.sign_fit:  # the records' velocities, for the residual of each sense
            self.fields += ("vx", "vy", "vz")  # check_spec: the source has them
            self.field_index = [source.index[f] for f in self.fields]
            self._rows = self.field_index

    @property
    def upstream(self) -> set[str]:
        """Populations this family's value depends on: the records and the readouts'."""
        return {self.source.name}.union(*(r.upstream for r in self.readouts.values()))

    @property
    def n_links(self) -> int:
        return self.target.size

    def value(self) -> np.ndarray:
        """The estimate from the current (previous-step) state, shape ``(26,)``."""
        from netsim.relations.rigid import omega_from_readouts, translation_from_readouts

        out = np.zeros(len(ESTIMATE_FIELDS))
        values = {n: ro.read() for n, ro in self.readouts.items()}
        rec = self.x().reshape(len(self.fields), -1)
        if self.masked:  # unmasked, every record: the same values without a second copy
            rec = rec[:, self.enabled.reshape(-1)]
        w = omega_from_readouts(values, self.omega)
        if w is None:
            return out
        out[0] = 1.0
        out[1:4] = w
        times = rec[3][np.isfinite(rec[3])] if "t" in self.fields else np.zeros(0)
        t = float(np.max(times)) if times.size else self.t0
        out[16] = t
        if self.magnitude or self.combine == "slope_spread" or self.origin != "fixed":
            v = rec[[self.fields.index(f) for f in ("vx", "vy", "vz")]].T \
                if self.sign_fit else None
            return self._estimate(values, rec[:3].T, w, t, out, v)
        tr = translation_from_readouts(values, self.translation, self.translation_fine)
        if tr is None or not rec.shape[1]:
            return out
        magnitude, v_T = reconcile(w, rec[:3].T - self.origin0, *tr, self._aspect())
        return self._motion(out, w, magnitude, v_T, tr[0], t)

    def _motion(self, out: np.ndarray, w: np.ndarray, magnitude: float, v_T: np.ndarray,
                mags: np.ndarray, t: float) -> np.ndarray:
        """The fixed-origin answer (``reconcile``'s): v_T at origin0, (4.2) advanced."""
        from netsim.relations.rigid import advanced_translation
        from netsim.rigid.translation import resolve_sign

        omega, m = resolve_sign(w, magnitude)
        Omega = m * omega
        v_b = advanced_translation(v_T, Omega, t, self.t0)
        out[0] = 2.0
        out[1:4] = omega
        out[4:7] = Omega
        out[7:10] = v_T
        out[10:13] = self.origin0 + (t - self.t0) * v_b
        out[13:16] = v_b
        out[17:20] = self.origin0
        out[20:23] = v_T
        out[23:26] = mags
        return out

    def _estimate(self, values: dict, x: np.ndarray, w: np.ndarray, t: float,
                  out: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
        """The one-body answer, as :func:`netsim.analysis.rigid._estimate` computed it after
        the run: :func:`~netsim.relations.rigid.estimate_from_readouts` (|Omega| the spin
        stage's M* with ``magnitude``, else the spaces' agreed by ``combine``), the spaces'
        v_T carried from the point they voted about to origin0 by (2.5), then (4.2)."""
        from netsim.relations.rigid import (
            RigidEstimate,
            advanced_translation,
            estimate_from_readouts,
            translation_from_readouts,
        )
        from netsim.rigid.translation import resolve_sign

        if not len(x):
            return out
        centre = None
        # As records_centroid: the finite records, their mask and mean column by column
        # (the same bits as the (N, 3) reductions, a fraction of their time).
        cols = x.T
        # The finite records, for what weighs the spaces by rho: not with the spin
        # stage's |Omega| (magnitude), which estimate_from_readouts then takes instead.
        good = None if self.magnitude else \
            x[np.isfinite(cols[0]) & np.isfinite(cols[1]) & np.isfinite(cols[2])]
        if self.origin == "centroid":
            centre = _centroid(cols, self.target.kernels)
        if self.combine == "ridge" and not self.magnitude:  # reconcile about the centroid
            tr = translation_from_readouts(values, self.translation, self.translation_fine)
            if tr is None:
                return out
            m, v_c = reconcile(w, good - centre, *tr, self._aspect())
            omega, mag = resolve_sign(w, m)
            est = RigidEstimate(w, omega, tr[0], mag,
                                v_c + np.cross(mag * omega, self.origin0 - centre), centre, v_c)
        else:
            est = estimate_from_readouts(values, self.omega, self.translation,
                                         self.translation_fine,
                                         rho=None if good is None else good - self.origin0,
                                         magnitude=self.magnitude, origin=centre,
                                         origin0=self.origin0)
        if est.Omega is None:
            return out
        if v is not None and est.origin is not None:
            est = _fitted_sense(est, x, v, self.origin0)
        Omega = est.Omega
        out[0] = 2.0
        out[1:4] = est.omega
        out[4:7] = Omega
        out[23:26] = est.magnitudes
        if self.origin == "screw":  # the slide along the axis, no fixed point to carry it to
            out[7:20] = np.nan
            out[20:23] = est.v_T
            return out
        if self.origin == "advanced":  # the spaces' v_T is v_b at x_b(t) already
            v_b = est.v_T
            x_b = self.origin0 + (t - self.t0) * v_b
            v_T = v_b + np.cross(Omega, self.origin0 - x_b)
            out[7:10], out[10:13], out[13:16] = v_T, x_b, v_b
            out[17:20], out[20:23] = x_b, v_b
            return out
        v_b = advanced_translation(est.v_T, Omega, t, self.t0)
        out[7:10] = est.v_T
        out[10:13] = self.origin0 + (t - self.t0) * v_b
        out[13:16] = v_b
        out[17:20] = self.origin0 if est.origin is None else est.origin
        out[20:23] = est.v_T if est.v_origin is None else est.v_origin
        return out

    def _aspect(self) -> np.ndarray:
        """Per (|Omega|, v_Tk) space, its v_T bin over its |Omega| bin (the coarse ones)."""
        out = np.ones(3)
        for k, name in enumerate(self.translation):
            axes = self.readouts[name].base.source.axes
            steps = [(a["range"][1] - a["range"][0]) / max(a["bins"] - 1, 1) for a in axes]
            out[k] = steps[1] / steps[0]
        return out

    def evaluate(self, function, normalise):
        v = self.value().astype(self.target.dtype)
        x = np.broadcast_to(v.reshape((-1,) + (1,) * len(self.target.shape)),
                            (len(v),) + tuple(self.target.shape)).copy()
        if function == "mean" and not normalise:
            return x, 1.0
        return x

    def incoming(self, index):
        v = self.value()
        # One link from the readouts; the family's bits are per source record (a mask
        # leaves records out of the estimate), so this link is always enabled.
        return [IncomingLink(self.name, self.site, ",".join(self.readout_names) or "-",
                             tuple(index), 1.0, True, tuple(v.tolist()), per_source=True)]


#: What a rigid_estimate must say as the constraint links that voted its translation spaces
#: do: (its key, their params key, the default of both).
_AGREE = (("origin0", "origin0", (0.0, 0.0, 0.0)), ("origin", "origin", "fixed"),
          ("magnitude", "magnitude", ()), ("reference_time", "reference_time", 0.0))


def _centroid(cols, kernels: str) -> np.ndarray:
    """``finite_mean3(cols)``, compiled under ``kernels: numba`` (the same bits:
    :func:`netsim.relations.rigid._centroid`)."""
    from netsim.kernels import using
    from netsim.relations.rigid import _centroid as centroid

    with using(kernels):
        return centroid(cols)


def _check_voters(spec, p, error) -> None:
    """The estimate must combine the translation readouts as they were voted: the same
    origin0, origin, magnitude readout and reference time as every
    ``rigid_translation_component`` link into the spaces they read (a ``--set`` on those
    links alone would otherwise leave the estimate about another point)."""
    for name in p.get("translation") or ():
        space = spec.links[name].source
        for vname, voter in spec.links.items():
            if voter.kind != "constraint" or voter.target != space or \
                    voter.params.get("relation") != "rigid_translation_component":
                continue
            theirs = voter.params.get("params") or {}
            for key, their_key, default in _AGREE:
                if key == "reference_time" and theirs.get("origin") != "advanced":
                    continue
                mine, other = p.get(key, default), theirs.get(their_key, default)
                if isinstance(default, tuple):
                    mine, other = tuple(mine or ()), tuple(other or ())
                if mine != other:
                    raise error((key,), f"{_show(mine)} but link '{vname}', which votes the "
                                f"space '{space}' that readout '{name}' reads, has {their_key} "
                                f"{_show(other)}; give both the same")


def _fitted_sense(est, x: np.ndarray, v: np.ndarray, origin0: np.ndarray):
    """``est`` or the same motion turning the other way, whichever fits (4.6) better at
    the median over the records ``(x, v)`` with finite values: about the point the
    spaces voted around (``est.origin``) the velocity there does not depend on the sense,
    so only Omega and v_T at origin0 (carried by (2.5)) change with it."""
    import dataclasses

    ok = np.all(np.isfinite(x), axis=1) & np.all(np.isfinite(v), axis=1)
    if not ok.any():
        return est
    rho, vel = x[ok] - est.origin, v[ok]

    def residual(Omega):
        return float(np.median(np.linalg.norm(vel - est.v_origin - np.cross(Omega, rho),
                                              axis=1)))

    if residual(-est.Omega) >= residual(est.Omega):
        return est
    omega = -est.omega
    return dataclasses.replace(
        est, omega=omega,
        v_T=est.v_origin + np.cross(est.magnitude * omega, origin0 - est.origin))


def _show(value) -> str:
    return f"[{', '.join(str(v) for v in value)}]" if isinstance(value, tuple) else repr(value)


def reconcile(omega: np.ndarray, rho: np.ndarray, magnitudes: np.ndarray, v_T: np.ndarray,
              aspect: np.ndarray | float = 1.0) -> tuple[float, np.ndarray]:
    """One |Omega| from the three (|Omega|, v_Tk) maxima, and each v_Tk moved to it.

    In the space of component k every record votes the line ``V = v_k + s M`` with slope
    ``s = -(omega x rho)_k``.  When the slopes of a body's records hardly differ (the
    viewer's origin far from the body: ``rho`` nearly the same for all) the lines cross in
    a long ridge of equal votes along the mean slope ``s_k``, and the maximum ``(M_k,
    V_k)`` may sit anywhere on it; a space whose slopes spread widely, relative to their
    mean and to its bins' aspect ``a_k`` (v_T bin over |Omega| bin), fixes M sharply.
    So |Omega| is the mean of the ``M_k`` weighted by ``var(s_k) / (mean(s_k)^2 +
    a_k^2)``, and each ``V_k`` slides along its ridge to it: ``V_k + s_k (M - M_k)``.
    Signed, about the folded axis ``omega`` (the caller resolves the sign).

    Examples
    --------
    A body far along x from the origin, turning about z by 0.1: in the x space the
    slopes are ``rho_y`` (mean 0, spread 0.5), which fixes M; in the y space ``-rho_x``
    (about -5, the same spread: a ridge), whose maximum sits off the crossing at
    M = 0.12; the z space's lines are flat (weight 0).  |Omega| comes out 0.1013 (the
    ridge's error shrunk 15 times) and v_Ty is moved along the ridge to it:

    >>> rng = np.random.default_rng(0)
    >>> rho = np.array([5.0, 0.0, 0.0]) + rng.normal(scale=0.5, size=(50, 3))
    >>> w = np.array([0.0, 0.0, 1.0])
    >>> s_y = float(-np.cross(w, rho)[:, 1].mean())
    >>> m, v = reconcile(w, rho, np.array([0.1, 0.12, 0.1]),
    ...                  np.array([0.01, 0.02 + s_y * 0.02, 0.0]))
    >>> round(m, 4), np.round(v, 4).tolist()
    (0.1013, [0.0101, 0.0135, 0.0])
    """
    s = -cross3(np.asarray(omega, float), np.asarray(rho, float))  # np.cross's bits
    mean, var = s.mean(axis=0), s.var(axis=0)
    weights = var / (mean ** 2 + np.asarray(aspect, float) ** 2)
    mags = np.asarray(magnitudes, float)
    if not np.any(weights > 0):
        weights = np.ones(3)
    m = float(np.sum(weights * mags) / np.sum(weights))
    return m, np.asarray(v_T, float) + mean * (m - mags)


__all__ = ["ESTIMATE_FIELDS", "RigidEstimateLinks", "reconcile"]
