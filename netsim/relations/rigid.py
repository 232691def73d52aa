"""Rigid-body relations (Section 4): rotation axis, (|Omega|, v_Tk), recursive filtering.

The decomposition of the paper's six unknowns (Section 4, "Adapting the Equations of
Motion") as constraint transforms:

1. ``rotation_axis_from_accelerations``: <(a1, a2), omega, (4.4)> (4.5), the pair method
   with the corrected normalisation ``omega = a1 x a2 / |a1 x a2|`` (erratum in (4.4)),
   votes folded onto the hemisphere ``omega_x >= 0`` into the paper's H(omega_y, omega_z)
   over ``[-1, 1]^2`` (axes OY, OZ);
   ``rotation_axis_great_circle``: the alternative constraint ``a . omega = 0`` (each
   acceleration alone votes for its great circle, sampled densely so no bin is skipped).
2. Coarse-to-fine: the paper rescales the omega space "to be more finely distributed
   around the maximum" (Figure 7b).  With ``centre: [readout]`` both relations vote into a
   *tangent* space around the coarse readout ``w0``: gnomonic coordinates
   ``(d1, d2)`` with ``omega = normalise(w0 + d1 e1 + d2 e2)`` (``e1`` the direction of
   increasing omega_y in the tangent plane, ``e2 = w0 x e1``).  Gnomonic coordinates are
   radians to first order, stay well conditioned near the rim of the disc (where
   (omega_y, omega_z) is not), and map great circles to straight lines.
3. ``rigid_translation_component``: for k = x, y, z, <(rho, omega*), (|Omega|, v_Tk),
   (4.6)_k> (4.7): every record votes along ``v_Tk = v_k - |Omega| (omega x rho)_k``,
   per frame with ``rho = x - p`` about a fixed point ``p`` (the viewer's origin), and,
   for the sum over frames (Figure 8b), with ``rho = x - x_b(t)``, the origin advanced by
   (4.2) with ``v_b`` solved from the per-frame readouts (:func:`advanced_translation`),
   so that every frame votes for the same ``v_T = v_b``.  ``|Omega|`` has a symmetric
   range: the sign of the folded axis is the sign of the maximum.  With ``centre`` the
   relation votes into a finer space of offsets around the coarse
   ``(|Omega|, v_Tk)`` maximum.
4. ``rigid_membership``: recursive filtering (Figure 12): a record votes for its own
   index on a value axis of records when it satisfies (4.6) for the found parameters.

Readouts are named in each relation's ``params`` (``omega``, ``translation``, ...), so a
relation reads exactly the readouts it needs, in any order of the link's ``readouts``.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from netsim.errors import NetsimError
from netsim.relations import ReadoutValue, Sources, Space, Votes, relation
from netsim.relations.lines import _line_points, _line_votes
from netsim.rigid.filtering import consistent, velocity_spread
from netsim.rigid.motion import rigid_velocity, screw_axis
from netsim.rigid.rotation import (
    CHARTS,
    chart_to_omega,
    fold_hemisphere,
    omega_to_equal_area,
    pair_axes,
)
from netsim.rigid.translation import resolve_sign
from netsim.rigid.vec import cross3, finite_mean3
from netsim.spec.schema import List, Scalar

__all__ = [
    "RigidEstimate",
    "axis_band_sigma",
    "estimate_from_readouts",
    "omega_from_readouts",
    "advanced_translation",
    "combine_magnitudes",
    "origin_estimate",
    "slope_weights",
    "tangent_basis",
    "translation_from_readouts",
]

A_FIELDS = ("a1x", "a1y", "a1z", "a2x", "a2y", "a2z")
RECORD_FIELDS = ("x", "y", "z", "vx", "vy", "vz", "t")

TRANSLATION_ORIGIN = Scalar("str", default="fixed", choices=("fixed", "centroid"),
                            doc="The origin the translation readouts were voted about "
                                "(their links' origin): fixed (origin0) or centroid.")
MAGNITUDE = List(Scalar("str"), default=[], max_items=1,
                 doc="The spin space's readout (rigid_magnitude_from_velocity_differences): "
                     "when given, the first axis of the (|Omega|, v_Tk) space is relative, "
                     "|Omega| = M* r, M* the signed magnitude it read (with centre: "
                     "offsets dr around r = 1, |Omega| = M* (1 + dr)).")
VELOCITY_NOISE = Scalar("quantity", default=0.0, minimum=0.0,
                        doc="Votes that carry their uncertainty: the per-component standard "
                            "deviation of the velocities as a fraction of the records' RMS "
                            "speed; 0 (default): the paper's exact votes.  The shipped rigid "
                            "networks give the quantity velocity_noise, the noise declared "
                            "once for the data (config measurement.velocity_noise).")
BAND = Scalar("float", default=2.0, exclusive_minimum=0.0,
              doc="Half-width of a vote band in standard deviations of the noise it "
                  "carries (with velocity_noise > 0).")
READOUT_LIST = List(Scalar("str"), default=[], doc="Names of readout families (see text).")
OMEGA = List(Scalar("str"), default=[], max_items=2,
             doc="Readouts of the omega spaces: [coarse] or [coarse, fine]; the coarse one "
                 "has axes (omega_y, omega_z), the fine one tangent offsets (d1, d2).")
CENTRE = List(Scalar("str"), default=[], max_items=1,
              doc="Coarse-to-fine: vote into offsets around this readout's maximum "
                  "(empty: vote into the coarse space itself).")
TRANSLATION = List(Scalar("str"), default=[], max_items=3,
                   doc="Readouts of the coarse (|Omega|, v_Tx), (|Omega|, v_Ty), "
                       "(|Omega|, v_Tz) spaces, in that order (for the origin (4.2)).")
TRANSLATION_FINE = List(Scalar("str"), default=[], max_items=3,
                        doc="Readouts of the fine offset spaces around them, same order.")
ORIGIN0 = List(Scalar("float"), default=[0.0, 0.0, 0.0], min_items=3, max_items=3,
               doc="x_b at the reference time: the paper puts the body's origin at the "
                   "viewer's (0, 0, 0) (4.2).")
T0 = Scalar("float", default=0.0,
            doc="Reference time of origin0 (the records' t field; 0: the first frame).")
MIN_COND = Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                  doc="Pairs whose conditioning |a1 x a2| / (|a1| |a2|) is below this do not "
                      "vote (nearly parallel accelerations: ill-conditioned axis).")
MAX_COND = Scalar("float", default=1.0, minimum=0.0, maximum=1.0,
                  doc="Pairs whose conditioning is above this do not vote: a body turning "
                      "by |Omega| dt per frame has conditioning sin(|Omega| dt), random "
                      "noise pairs mostly near 1 (a filter knob, never a vote weight).")


# ----------------------------------------------------------------------- readout helpers


def tangent_basis(w0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Orthonormal ``(e1, e2)`` of the tangent plane at the unit axis ``w0``.

    ``e1`` is the unit projection of the y axis onto the plane (the z axis if ``w0`` is
    nearly along y), ``e2 = w0 x e1``: near ``w0`` increasing d1 increases omega_y.

    Examples
    --------
    >>> e1, e2 = tangent_basis(np.array([1.0, 0.0, 0.0]))
    >>> e1, e2
    (array([0., 1., 0.]), array([0., 0., 1.]))
    """
    w0 = np.asarray(w0, float)
    ref = np.array([0.0, 1.0, 0.0]) if abs(w0[1]) < 0.9 else np.array([0.0, 0.0, 1.0])
    e1 = ref - (ref @ w0) * w0
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(w0, e1)


def _get(readouts: Mapping[str, ReadoutValue], name: str) -> np.ndarray | None:
    r = readouts.get(name)
    return None if r is None else r.best


def omega_from_readouts(readouts: Mapping[str, ReadoutValue], names: Sequence[str]
                        ) -> np.ndarray | None:
    """The folded unit axis from ``[coarse]`` or ``[coarse, fine]`` readouts (or None).

    A coarse space in the equal-area chart (axes ``lambert_y, lambert_z``) is read by its
    chart and not folded: its maximum may lie beyond the rim (``rim_band``), and the
    refined axis keeps that side (a refinement across omega_x = 0 would otherwise turn it
    end for end), so there the axis may have omega_x < 0.

    Examples
    --------
    >>> from netsim.relations import ReadoutValue
    >>> r = ReadoutValue(("omega_y", "omega_z"), np.array([[0.6, 0.0]]), np.ones(1),
    ...                  np.zeros((1, 2), int))
    >>> omega_from_readouts({"c": r}, ["c"])
    array([0.8, 0.6, 0. ])
    """
    if not names:
        return None
    coarse = _get(readouts, names[0])
    if coarse is None:
        return None
    # The centre the rescaled space was voted around: folded, as the relations fold it;
    # the coarse space's axis names say its chart (orthographic or equal-area).
    axes = readouts[names[0]].axes
    equal_area = CHARTS.get(tuple(axes)) == "equal_area"
    w0 = chart_to_omega(coarse, axes)[0]
    if not equal_area:  # (an equal-area maximum beyond the rim is -w: kept, see rim_band)
        w0 = fold_hemisphere(w0)[0]
    if len(names) > 1:
        fine = _get(readouts, names[1])
        if fine is not None:
            e1, e2 = tangent_basis(w0)
            w = w0 + fine[0] * e1 + fine[1] * e2
            w0 = w / np.linalg.norm(w)
    if equal_area:
        # Not folded: an axis near omega_x = 0 keeps the side of the rim its maximum is
        # on, so the axis the (|Omega|, v_Tk) spaces vote with does not turn end for end
        # as noise moves the refinement across omega_x = 0.
        return w0 + 0.0
    return fold_hemisphere(w0)[0] + 0.0


def translation_from_readouts(readouts: Mapping[str, ReadoutValue], coarse: Sequence[str],
                              fine: Sequence[str] = ()) -> tuple[np.ndarray, np.ndarray] | None:
    """``(magnitudes (3,), v_T (3,))`` of the three (|Omega|, v_Tk) spaces, or None.

    A fine readout (offsets) is added to its coarse one when it has a peak.

    Examples
    --------
    >>> from netsim.relations import ReadoutValue
    >>> def peak(m, v):
    ...     return ReadoutValue(("m", "v"), np.array([[m, v]]), np.ones(1), np.zeros((1, 2), int))
    >>> readouts = {"tx": peak(0.5, 1.0), "ty": peak(0.5, -2.0), "tz": peak(0.5, 0.0),
    ...             "fx": peak(0.25, 0.25)}  # a fine peak for x only
    >>> mags, v_T = translation_from_readouts(readouts, ["tx", "ty", "tz"], ["fx", "fy", "fz"])
    >>> mags.tolist(), v_T.tolist()
    ([0.75, 0.5, 0.5], [1.25, -2.0, 0.0])
    >>> translation_from_readouts(readouts, ["tx", "ty", "missing"]) is None
    True
    """
    if len(coarse) != 3:
        return None
    mags, vts = np.zeros(3), np.zeros(3)
    for k in range(3):
        c = _get(readouts, coarse[k])
        if c is None:
            return None
        m, v = float(c[0]), float(c[1])
        if len(fine) == 3:
            f = _get(readouts, fine[k])
            if f is not None:
                m, v = m + float(f[0]), v + float(f[1])
        mags[k], vts[k] = m, v
    return mags, vts


def advanced_translation(v_p: np.ndarray, Omega: np.ndarray, t: float, t0: float
                         ) -> np.ndarray:
    """``v_b`` from the velocity ``v_p`` found at a fixed point ``p = x_b(t0)``, (4.2).

    With the origin advanced by (4.2), ``x_b(t) = x_b(t0) + (t - t0) v_b`` (constant
    ``v_b``, as the acceleration stage assumes), the body point at ``p`` moves with
    ``v_p = v_b + Omega x (p - x_b(t)) = (I - (t - t0) [Omega]_x) v_b``: one 3 x 3 solve.

    Examples
    --------
    >>> W, v_b = np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.0])
    >>> v_p = v_b - 2.0 * np.cross(W, v_b)
    >>> advanced_translation(v_p, W, 2.0, 0.0)
    array([1., 0., 0.])
    """
    W = np.asarray(Omega, float) * (float(t) - float(t0))
    skew = np.array([[0.0, -W[2], W[1]], [W[2], 0.0, -W[0]], [-W[1], W[0], 0.0]])
    return np.linalg.solve(np.eye(3) - skew, np.asarray(v_p, float))


def origin_estimate(t: np.ndarray, v_b: np.ndarray | None, origin0: Sequence[float],
                    t0: float) -> np.ndarray:
    """The origin (4.2) at the records' times: ``x_b(t) = x_b(t0) + (t - t0) v_b``.

    (4.2), ``x_b(t + dt) = x_b(t) + v_b dt``, iterated with a constant translation; without
    an estimate the origin stays at ``origin0``.

    Returns
    -------
    ndarray, shape (N, 3)

    Examples
    --------
    >>> origin_estimate(np.array([0.0, 2.0]), np.array([1.0, 0, 0]), [0, 0, 0], 0.0)
    array([[0., 0., 0.],
           [2., 0., 0.]])
    """
    x0 = np.asarray(origin0, float)
    t = np.asarray(t, float)
    if v_b is None:
        return np.broadcast_to(x0, t.shape + (3,)).copy()
    return x0 + (t - t0)[:, None] * np.asarray(v_b, float)


@dataclass(frozen=True)
class RigidEstimate:
    """Everything the network found, from its readouts (``None`` fields: not yet found).

    ``omega`` is sign-resolved (``Omega = magnitude * omega``) when the magnitude stage
    has a peak, else folded; ``magnitudes`` the three spaces' signed |Omega|;
    ``magnitude`` their combination (weights: the spread of the lines' slopes, see
    :func:`combine_magnitudes`).
    """

    omega_folded: np.ndarray | None
    omega: np.ndarray | None
    magnitudes: np.ndarray | None
    magnitude: float | None
    v_T: np.ndarray | None
    #: The point the (|Omega|, v_Tk) spaces voted about (``origin: centroid``: the
    #: records' centroid of the frame) and the velocity found there; ``v_T`` is always
    #: the velocity at ``origin0`` (the viewer's origin, (4.2)).
    origin: np.ndarray | None = None
    v_origin: np.ndarray | None = None

    @property
    def Omega(self) -> np.ndarray | None:
        if self.omega is None or self.magnitude is None:
            return None
        return self.magnitude * self.omega


def combine_magnitudes(magnitudes: np.ndarray, weights: np.ndarray | None = None) -> float:
    """The signed |Omega| agreed by the three spaces: a weighted mean (equal weights by
    default, and when no weight is positive).  The sign is the sign of the weighted mean.

    Examples
    --------
    >>> round(combine_magnitudes([0.1, 0.1, 0.4]), 4)
    0.2
    >>> round(combine_magnitudes([0.1, 0.1, 0.4], weights=[1.0, 1.0, 0.0]), 4)
    0.1
    >>> round(combine_magnitudes([-0.3, -0.3, 0.3]), 4)
    -0.1
    """
    m = np.asarray(magnitudes, float)
    w = np.ones(3) if weights is None else np.asarray(weights, float)
    if not np.any(w > 0):
        w = np.ones(3)
    return float(np.sum(w * m) / np.sum(w))


def slope_weights(omega: np.ndarray, rho: np.ndarray) -> np.ndarray:
    """How well each (|Omega|, v_Tk) space fixes |Omega|: the variance over the records of
    the lines' slopes ``(omega x rho)_k`` (parallel lines meet nowhere), shape (3,).

    Examples
    --------
    >>> slope_weights(np.array([0.0, 0.0, 1.0]), np.array([[1.0, 0, 0], [-1.0, 0, 0]]))
    array([0., 1., 0.])
    """
    return np.var(cross3(np.asarray(omega, float), np.asarray(rho, float)), axis=0)


def estimate_from_readouts(readouts: Mapping[str, ReadoutValue], omega: Sequence[str],
                           translation: Sequence[str] = (), translation_fine: Sequence[str] = (),
                           weights: np.ndarray | None = None, rho: np.ndarray | None = None,
                           magnitude: Sequence[str] = (), origin: np.ndarray | None = None,
                           origin0: Sequence[float] = (0.0, 0.0, 0.0)) -> RigidEstimate:
    """Combine the readouts of the decomposition into one estimate (see :class:`RigidEstimate`).

    The three signed |Omega| are averaged with ``weights``, by default
    :func:`slope_weights` of ``rho`` when given, else equally.  With ``magnitude`` (the
    readout of the spin space, :func:`rigid_magnitude_from_velocity_differences`) the
    (|Omega|, v_Tk) spaces' first axis is relative, ``|Omega| = M* r`` (their finer spaces
    ``M* (1 + dr)``, around r = 1), and |Omega| is the spin stage's M* (the three spaces'
    values stay in ``magnitudes``).  With
    ``origin`` (the point the spaces voted about) their v_T is the velocity there and is
    carried to ``origin0`` by (2.5): ``v_T(origin0) = v_T + Omega x (origin0 - origin)``.

    Examples
    --------
    A coarse axis readout (omega_y, omega_z) = (0.48, 0.6) and three (|Omega|, v_Tk) peaks
    agreeing on |Omega| = -0.5: the negative magnitude flips the folded axis.

    >>> from netsim.relations import ReadoutValue
    >>> def peak(a, b):
    ...     return ReadoutValue(("a", "b"), np.array([[a, b]]), np.ones(1), np.zeros((1, 2), int))
    >>> readouts = {"w": peak(0.48, 0.6), "tx": peak(-0.5, 1.0), "ty": peak(-0.5, 2.0),
    ...             "tz": peak(-0.5, 3.0)}
    >>> est = estimate_from_readouts(readouts, ["w"], ["tx", "ty", "tz"])
    >>> np.round(est.omega_folded, 4).tolist(), np.round(est.omega, 4).tolist(), est.magnitude
    ([0.64, 0.48, 0.6], [-0.64, -0.48, -0.6], 0.5)
    >>> np.round(est.Omega, 4).tolist(), est.v_T.tolist()
    ([-0.32, -0.24, -0.3], [1.0, 2.0, 3.0])
    >>> estimate_from_readouts({"w": readouts["w"]}, ["w"], ["tx", "ty", "tz"]).Omega is None
    True
    """
    w = omega_from_readouts(readouts, omega)
    tr = translation_from_readouts(readouts, translation, translation_fine) if w is not None \
        else None
    spin = magnitude_from_readouts(readouts, magnitude) if magnitude else None
    if tr is None or (magnitude and spin is None):
        return RigidEstimate(w, w, None, None, None)
    mags, v_T = tr
    if spin is not None:
        # The coarse spaces' first axis is r = |Omega| / M*; the fine ones are centred on
        # r = 1 (M* itself) in offsets dr.  |Omega| is the spin stage's M*, the three
        # spaces' r only a consistency check (ill-conditioned when the lines are flat).
        coarse = translation_from_readouts(readouts, translation, ())
        fine = translation_from_readouts(readouts, translation_fine, ()) \
            if len(translation_fine) == 3 else None
        mags = spin * (1.0 + fine[0]) if fine is not None else spin * coarse[0]
        signed = spin
    else:
        if weights is None and rho is not None and len(rho):
            weights = slope_weights(w, rho)
        signed = combine_magnitudes(mags, weights)
    omega, mag = resolve_sign(w, signed)
    if origin is None:
        return RigidEstimate(w, omega, mags, mag, v_T)
    origin = np.asarray(origin, float)
    v0 = v_T + np.cross(mag * omega, np.asarray(origin0, float) - origin)
    return RigidEstimate(w, omega, mags, mag, v0, origin, v_T)


def magnitude_from_readouts(readouts: Mapping[str, ReadoutValue], names: Sequence[str]
                            ) -> float | None:
    """The signed |Omega| M* of the spin space's readout (signed-log axis), or None.

    Examples
    --------
    >>> from netsim.relations import ReadoutValue
    >>> r = ReadoutValue(("spin",), np.array([[-(np.log(0.25) + 16.0)]]), np.ones(1),
    ...                  np.zeros((1, 1), int))
    >>> round(magnitude_from_readouts({"s": r}, ["s"]), 12)
    -0.25
    """
    if not names:
        return None
    r = _get(readouts, names[0])
    if r is None:
        return None
    return float(from_signed_log(float(r[0])))


#: ln of the smallest |Omega| the signed-log spin axis distinguishes from 0: the axis
#: value is sign(M) (ln |M| + SPIN_OFFSET), 0 for |M| <= exp(-SPIN_OFFSET) (~1e-7).
SPIN_OFFSET = 16.0


def signed_log(m: np.ndarray) -> np.ndarray:
    """The spin axis coordinate of signed magnitudes ``m``: ``sign(m) (ln|m| + 16)``.

    Examples
    --------
    >>> np.round(signed_log(np.array([0.5, -0.5, 0.0])), 4).tolist()
    [15.3069, -15.3069, 0.0]
    """
    m = np.asarray(m, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(np.abs(m)) + SPIN_OFFSET
    return np.where(np.isfinite(s), np.sign(m) * np.maximum(s, 0.0),
                    np.where(np.isnan(m), np.nan, 0.0))


def from_signed_log(s: np.ndarray) -> np.ndarray:
    """The inverse of :func:`signed_log`.

    Examples
    --------
    >>> round(float(from_signed_log(signed_log(np.array(-0.125)))), 12)
    -0.125
    """
    s = np.asarray(s, float)
    return np.sign(s) * np.exp(np.abs(s) - SPIN_OFFSET) * (s != 0)


# ---------------------------------------------------------------------- rotation axis


def _tangent_points(omega: np.ndarray, w0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Gnomonic coordinates (d1, d2) of axes ``omega (..., 3)`` about ``w0`` (either sign)."""
    e1, e2 = tangent_basis(w0)
    c = omega @ w0  # the ratios do not depend on the sign of omega
    with np.errstate(divide="ignore", invalid="ignore"):
        d1 = np.where(np.abs(c) > 1e-9, (omega @ e1) / c, np.nan)
        d2 = np.where(np.abs(c) > 1e-9, (omega @ e2) / c, np.nan)
    return d1, d2


def _accelerations(src: Sources) -> tuple[np.ndarray, np.ndarray]:
    a1 = np.stack(src.values[0:3], axis=-1)
    a2 = np.stack(src.values[3:6], axis=-1)
    return a1, a2


def _axis_domain(params: dict) -> dict[int, tuple[float, float]] | None:
    """The coarse omega spaces' domain: the folded unit axis's (omega_y, omega_z) lie in
    [-1, 1] whatever the data (a winner on that range's edge is an axis near the fold,
    omega_x ~ 0, not a truth outside it); tangent offsets (``centre``) have none."""
    return None if params.get("centre") else {0: (-1.0, 1.0), 1: (-1.0, 1.0)}


def _chart(space: Space, relation: str, equal_area: bool = True) -> str:
    """The chart of a coarse axis space, by its axes' names (:data:`CHARTS`): with
    ``equal_area`` False the relation votes the orthographic chart only."""
    names = tuple(a.name for a in space.axes)
    chart = CHARTS.get(names, "orthographic")
    if chart == "equal_area" and not equal_area:
        raise NetsimError(f"{relation}: the equal-area chart (axes {list(names)}) is not "
                          "supported here; name the space's axes omega_y, omega_z")
    return chart


def _centre_axis(src: Sources, params: dict) -> np.ndarray | None | bool:
    """The coarse axis to vote around, ``False`` when voting into the coarse space."""
    names = params["centre"]
    if not names:
        return False
    return omega_from_readouts(src.readouts, names)


@relation("rotation_axis_from_accelerations", inputs=A_FIELDS, readouts=None,
          domain=_axis_domain, params={"min_conditioning": MIN_COND, "max_conditioning": MAX_COND,
                  "centre": CENTRE})
def rotation_axis_from_accelerations(src: Sources, space: Space, params: dict) -> Votes:
    """The pair method (4.3)-(4.5): <(a1, a2), omega, (4.4)>.

    Two successive accelerations of one point, a1 = (v2 - v1)/dt and a2 = (v3 - v2)/dt,
    are both perpendicular to omega when a_b = 0 and dOmega/dt = 0 (4.3), so
    omega = a1 x a2 / |a1 x a2| (the paper's (4.4) divides by |a1| |a2|: an erratum, that
    is not a unit vector).  Each pair votes for one point: in the coarse space the folded
    axis's (omega_y, omega_z) (the paper's H(omega_1, omega_2), Figure 7a); with
    ``centre`` its tangent coordinates (d1, d2) around the coarse maximum (Figure 7b's
    rescaled space).  Pairs outside [min_conditioning, max_conditioning] do not vote.

    Example network: ``networks/rigid_motion.yaml``.
    """
    compiled = _twin("pairs.axis_terms", src.values[0:6])
    if compiled is not None:  # pair_axes's bits in one compiled pass (kernels: numba)
        omega, cond = np.empty((src.n, 3)), np.empty(src.n)
        compiled(*src.values[0:6], omega, cond)
    else:
        a1, a2 = _accelerations(src)
        omega, cond = pair_axes(a1, a2)
    ok = (cond > 0) & (cond >= params["min_conditioning"]) & (cond <= params["max_conditioning"])
    centre = _centre_axis(src, params)
    if centre is None:
        nan = np.full((src.n, 1), np.nan)
        return Votes((nan, nan), distinct=True)
    if centre is False and _chart(space, "rotation_axis_from_accelerations") == "equal_area":
        y, z = np.moveaxis(omega_to_equal_area(omega), -1, 0)
        return Votes((np.where(ok, y, np.nan)[:, None], np.where(ok, z, np.nan)[:, None]),
                     distinct=True)
    if centre is False:
        if compiled is not None:  # the fold and the gate in one compiled pass too
            from netsim.kernels.pairs import folded_plane_votes

            y, z = folded_plane_votes(omega, cond, float(params["min_conditioning"]),
                                      float(params["max_conditioning"]))
            return Votes((y[:, None], z[:, None]), distinct=True)
        folded, _ = fold_hemisphere(omega)
        y = np.where(ok, folded[:, 1], np.nan)
        z = np.where(ok, folded[:, 2], np.nan)
        return Votes((y[:, None], z[:, None]), distinct=True)
    d1, d2 = _tangent_points(omega, centre)
    d1, d2 = np.where(ok, d1, np.nan), np.where(ok, d2, np.nan)
    return Votes((d1[:, None], d2[:, None]), distinct=True)


@relation("rotation_axis_great_circle", inputs=A_FIELDS, readouts=None,
          domain=_axis_domain, params={"centre": CENTRE,
                  "oversample": Scalar("float", default=1.0, minimum=1.0,
                                       doc="Samples per bin along the circle (>= 1: no bin "
                                           "skipped).")})
def rotation_axis_great_circle(src: Sources, space: Space, params: dict
                               ) -> Votes | list[Votes]:
    """The alternative constraint: each acceleration alone, <a, omega, a . omega = 0>.

    Every acceleration of a rigid body (a_b = 0, dOmega/dt = 0) is perpendicular to omega
    (4.3), so it votes for the great circle of axes perpendicular to it; a1 and a2 of a
    record vote separately.  In the coarse (omega_y, omega_z) space (or the equal-area
    chart's (lambert_y, lambert_z), stretched by up to sqrt(2)) the half circle is
    sampled every ``pi / n`` with ``n >= oversample * pi (B - 1) / 2`` (B the larger bin
    count), so consecutive samples are at most one bin apart and no bin is skipped; the
    family counts one vote per bin.  With ``centre`` the circle is a straight line in
    the gnomonic tangent coordinates, ``(a . w0) + d1 (a . e1) + d2 (a . e2) = 0``,
    sampled bin by bin.

    Example network: ``networks/rigid_motion_great_circle.yaml``.
    """
    a1, a2 = _accelerations(src)
    return _circle_votes([a1, a2], _centre_axis(src, params), space, params["oversample"])


def _circle_votes(vectors: list[np.ndarray], centre, space: Space, oversample: float,
                  rim_weight: bool = False, rim_band: float = 0.0) -> Votes | list[Votes]:
    """Every record votes the great circles ``w . d = 0`` of its vectors ``d`` (each (N, 3));
    in the equal-area chart the samples with ``omega_x < rim_band`` vote at the opposite
    rim point too (``rotation_axis_from_velocity_differences``' rim_band)."""
    from netsim.rigid.rotation import great_circle, great_circle_basis

    n = len(vectors[0])
    if centre is None or n == 0:
        nan = np.full((n, 1), np.nan)
        return Votes((nan, nan), distinct=True)
    if centre is False:
        equal_area = _chart(space, "the axis circles") == "equal_area"
        if equal_area and rim_weight:
            raise NetsimError("rim_weight evens out the orthographic chart's rim; the "
                              "equal-area chart (axes lambert_y, lambert_z) needs none: set "
                              "rim_weight: false")
        # The half circle is pi long on the sphere and no longer in the orthographic
        # projection; the equal-area one stretches it by up to sqrt(2) (at the rim).
        stretch = np.sqrt(2.0) if equal_area else 1.0
        k = int(np.ceil(oversample * stretch * np.pi / min(ax.step for ax in space.axes))) + 1
        rim = equal_area and rim_band > 0
        compiled = _twin("circles.circle_chart", vectors, ok=not rim_weight)
        if compiled is not None:  # the same bits in one pass (netsim.kernels.circles)
            # written straight into the columns the numpy path concatenates
            per = 2 * k if rim else k
            y_all, z_all = np.empty((n, per * len(vectors))), np.empty((n, per * len(vectors)))
            theta = np.pi * np.arange(k) / k
            cos, sin = np.cos(theta), np.sin(theta)
            for v, d in enumerate(vectors):
                good = np.linalg.norm(d, axis=1) > 0
                e1, e2 = great_circle_basis(np.where(good[:, None], d,
                                                     np.array([1.0, 0.0, 0.0])))
                y, z = y_all[:, v * per:v * per + k], z_all[:, v * per:v * per + k]
                y2, z2 = (y_all[:, v * per + k:(v + 1) * per],
                          z_all[:, v * per + k:(v + 1) * per]) if rim else (y, z)
                compiled(e1, e2, cos, sin, good, equal_area, float(rim_band), y, z, y2, z2)
            return Votes((y_all, z_all))
        ys, zs, ws = [], [], []
        for d in vectors:
            good = np.linalg.norm(d, axis=1) > 0
            a = np.where(good[:, None], d, np.array([1.0, 0.0, 0.0]))
            circle = great_circle(a, n=k)  # (N, k, 3), folded
            plane = omega_to_equal_area(circle) if equal_area else circle[..., 1:3]
            ys.append(np.where(good[:, None], plane[..., 0], np.nan))
            zs.append(np.where(good[:, None], plane[..., 1], np.nan))
            if rim_weight:
                ws.append(_rim_weight(circle[..., 0]))
            if rim:  # the same axis, -w, beyond the rim
                near = good[:, None] & (circle[..., 0] < rim_band)
                other = omega_to_equal_area(-circle, fold=False)
                ys.append(np.where(near, other[..., 0], np.nan))
                zs.append(np.where(near, other[..., 1], np.nan))
        return Votes((np.concatenate(ys, axis=1), np.concatenate(zs, axis=1)),
                     weight=np.concatenate(ws, axis=1) if rim_weight else None)
    e1, e2 = tangent_basis(centre)
    groups = []
    for d in vectors:  # one line per vector: its circle in gnomonic coordinates
        d = np.where((np.linalg.norm(d, axis=1) > 0)[:, None], d, np.nan)  # no circle
        groups += _line_points(d @ e1, d @ e2, -(d @ centre), space)
    return groups


def _rim_weight(wx: np.ndarray) -> np.ndarray:
    """The weight of a great circle's vote at a bin of the coarse (omega_y, omega_z) space
    where the axis has ``omega_x = wx``: ``2 wx / (1 + wx)``, in steps of 1/64.

    A bin of the projected disc spans ``1/omega_x`` times more of the sphere radially than
    tangentially, so random great circles (noise) cross bins near the rim up to
    ``(1 + 1/omega_x) / 2`` times as often as at the centre, and a noisy body's blurred
    peak loses to the rim.  The weight evens that background out; dyadic steps keep the
    sums exact in any order (chunks).

    Examples
    --------
    >>> _rim_weight(np.array([1.0, 0.5, 0.0])).tolist()
    [1.0, 0.671875, 0.015625]
    """
    w = np.round(64.0 * 2.0 * wx / (1.0 + wx)) / 64.0
    return np.maximum(np.nan_to_num(w, nan=1.0), 1.0 / 64.0)


# ------------------------------------------------- axis votes that carry their uncertainty

#: Band weights are multiples of 1/BAND_QUANTUM, so their sums are exact in any order
#: (chunks, kernels), as the rim weight's dyadic steps.
BAND_QUANTUM = 1024.0

AXIS_BAND_PARAMS = {
    "velocity_noise": VELOCITY_NOISE,
    "band": Scalar("float", default=2.0, exclusive_minimum=0.0,
                   doc="Half-width of an axis band in standard deviations of its angle "
                       "(with velocity_noise > 0)."),
    "max_band": Scalar("float", default=0.5, exclusive_minimum=0.0,
                       doc="Pairs whose band half-width (band standard deviations of the "
                           "angle, radians) exceeds this do not vote (with "
                           "velocity_noise > 0): their measurement hardly fixes the axis."),
    "profile": Scalar("str", default="gaussian", choices=("gaussian", "box"),
                      doc="The weight across a band (with velocity_noise > 0): gaussian, "
                          "exp(-delta^2 / 2 s^2), delta the angle of the bin's axis from "
                          "the pair's great circle and s its standard deviation, cut at "
                          "band s; box, flat within band s.  Either is normalised so that "
                          "every cross-section of the band sums to about one vote (the "
                          "exact great circle's)."),
    "normalise": Scalar("str", default="peak", choices=("peak", "cross_section"),
                        doc="How a band's weight is scaled (with velocity_noise > 0): peak, "
                            "the profile is 1 on the pair's circle (every axis the "
                            "measurement allows gets a whole vote: the Hough set B_k of "
                            "Section 2 with delta from the noise, as the spin stage's "
                            "intervals); cross_section, every cross-section of the band sums "
                            "to about one vote (an uncertain pair spreads its one vote)."),
}


def axis_band_sigma(d: np.ndarray, sigma: float) -> np.ndarray:
    """The angular standard deviation (radians) of the great circle ``w . d = 0`` when
    every component of ``d`` carries Gaussian noise of standard deviation ``sigma``:
    ``w . d`` is then Gaussian with standard deviation ``sigma`` for a unit ``w``, so
    ``sin(angle of w from the circle) = w . d / |d|`` has ``sigma / |d|``.

    For a velocity difference ``d = v_i - v_j`` of two records each with per-component
    noise ``s``, ``sigma = sqrt(2) s``.  NaN where ``d = 0`` (no circle).

    Examples
    --------
    >>> axis_band_sigma(np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 0.0]]), 0.1).tolist()
    [0.05, nan]
    """
    size = np.linalg.norm(np.asarray(d, float), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(size > 0, sigma / size, np.nan)


def _band_weight(delta: np.ndarray, s: np.ndarray, band: float, profile: str,
                 step: float | None) -> np.ndarray:
    """Weight of a band vote at a bin whose axis is ``delta`` (sin of the angle) from the
    pair's circle, ``s`` its standard deviation: 1 on the circle (``step`` None), or
    scaled so that each cross-section sums to about one vote of ``step``-wide bins;
    quantised to 1/BAND_QUANTUM, 0 outside the band.

    Examples
    --------
    >>> _band_weight(np.array([0.0, 0.01, 0.03]), np.array(0.01), 2.0, "gaussian", None)
    array([1.        , 0.60644531, 0.        ])
    """
    x = delta / s
    if profile == "box":
        w = np.where(np.abs(x) <= band, 1.0 if step is None else step / (2.0 * band * s), 0.0)
    else:
        w = np.where(np.abs(x) <= band, np.exp(-0.5 * x * x)
                     * (1.0 if step is None else step / (s * np.sqrt(2.0 * np.pi))), 0.0)
    return np.round(w * BAND_QUANTUM) / BAND_QUANTUM


#: Points of band votes held at once (per batch of pairs).
_BAND_BATCH = 1 << 21


def _band_circle_votes(vectors: list[np.ndarray], sigmas: list[np.ndarray], centre,
                       space: Space, params: dict, rim_weight: bool = False
                       ) -> Votes | list[Votes]:
    """Band votes: every record votes, for each of its vectors ``d`` (each (N, 3)), the
    axes ``w`` within ``band`` standard deviations ``s`` (``sigmas``, radians, (N,)) of
    its great circle ``w . d = 0``, weighted by the profile at each bin's own axis.

    ``s`` is floored at half a bin, so a band is never narrower than the space resolves.
    Pairs whose half-width ``band * s`` exceeds ``max_band`` do not vote.  In the coarse
    (omega_y, omega_z) space the band is sampled as small circles (offsets and angles at
    most ``step / sqrt(2)`` apart on the sphere, so every bin it covers is touched) and
    every sample takes its bin's centre; the family counts one vote per bin.  With
    ``centre`` the band is a strip between two lines of the gnomonic tangent space,
    enumerated bin by bin."""
    n = len(vectors[0])
    if centre is None or n == 0:
        nan = np.full((n, 1), np.nan)
        return Votes((nan, nan), distinct=True)
    band, cap, profile = float(params["band"]), float(params["max_band"]), params["profile"]
    step = min(ax.step for ax in space.axes)
    norm_step = step if params.get("normalise", "peak") == "cross_section" else None
    groups: list[Votes] = []
    for d, s in zip(vectors, sigmas):
        s = np.maximum(np.asarray(s, float), 0.5 * step)
        ok = np.isfinite(s) & (band * s <= cap) & np.all(np.isfinite(d), axis=1)
        rows = np.flatnonzero(ok)
        if rows.size == 0:
            continue
        unit = d[rows] / np.linalg.norm(d[rows], axis=1, keepdims=True)
        if centre is False:
            _chart(space, "axis bands (velocity_noise > 0)", equal_area=False)
            groups += _coarse_band(unit, s[rows], rows, space, band, profile, step,
                                   norm_step, rim_weight)
        else:
            groups += _fine_band(unit, s[rows], rows, centre, space, band, profile,
                                 norm_step)
    if not groups:
        nan = np.full((n, 1), np.nan)
        return Votes((nan, nan), distinct=True)
    return groups


def _coarse_band(unit, s, rows, space: Space, band: float, profile: str, step: float,
                 norm_step: float | None, rim_weight: bool) -> list[Votes]:
    ay, az = space.axes
    h = step / np.sqrt(2.0)
    k = int(np.ceil(np.pi / h)) + 1
    theta = np.pi * np.arange(k) / k
    cos_t, sin_t = np.cos(theta), np.sin(theta)
    helper = np.eye(3)[np.argmin(np.abs(unit), axis=1)]
    e1 = np.cross(unit, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(unit, e1)
    half = np.minimum(band * s, 1.0)
    m_all = 2 * np.ceil(half / h).astype(int) + 1  # offsets across the band
    out = []
    for m in np.unique(m_all):
        sel = np.flatnonzero(m_all == m)
        per = max(1, _BAND_BATCH // (m * k))
        for b0 in range(0, sel.size, per):
            g = sel[b0:b0 + per]
            off = np.linspace(-1.0, 1.0, m)[None, :] * half[g, None]  # (G, m)
            ring = cos_t[:, None] * e1[g, None, :] + sin_t[:, None] * e2[g, None, :]  # (G, k, 3)
            w = (np.sin(off)[:, :, None, None] * unit[g, None, None, :]
                 + np.cos(off)[:, :, None, None] * ring[:, None, :, :])  # (G, m, k, 3)
            w = fold_hemisphere(w)[0].reshape(len(g), m * k, 3)
            # Each sample takes its bin's centre, and the weight of that centre's axis.
            yc = ay.lo + np.rint((w[..., 1] - ay.lo) / ay.step) * ay.step
            zc = az.lo + np.rint((w[..., 2] - az.lo) / az.step) * az.step
            r2 = yc * yc + zc * zc
            wx = np.sqrt(np.maximum(1.0 - r2, 0.0))
            norm = np.sqrt(wx * wx + r2)
            delta = np.abs(wx * unit[g, 0, None] + yc * unit[g, 1, None]
                           + zc * unit[g, 2, None]) / norm
            weight = _band_weight(delta, s[g, None], band, profile, norm_step)
            if rim_weight:
                weight = weight * _rim_weight(wx / norm)
            keep = weight > 0
            out.append(Votes((np.where(keep, yc, np.nan), np.where(keep, zc, np.nan)),
                             weight=weight, spread=(False, False), rows=rows[g]))
    return out


def _fine_band(unit, s, rows, centre: np.ndarray, space: Space, band: float, profile: str,
               norm_step: float | None) -> list[Votes]:
    ax, ay = space.axes
    e1, e2 = tangent_basis(centre)
    n1, n2, c0 = unit @ e1, unit @ e2, unit @ centre
    half = np.minimum(band * s, 1.0)
    # |c0 + X n1 + Y n2| <= half sqrt(1 + X^2 + Y^2) within the space: a strip of
    # half-width at most half * R about the line.
    R = np.sqrt(1.0 + max(abs(ax.lo), abs(ax.hi)) ** 2 + max(abs(ay.lo), abs(ay.hi)) ** 2)
    reach = np.hypot(max(abs(ax.lo), abs(ax.hi)), max(abs(ay.lo), abs(ay.hi)))
    size = np.hypot(n1, n2)
    with np.errstate(divide="ignore", invalid="ignore"):
        meets = (size > 0) & (np.abs(c0) <= (reach * size + half * R))
    by_x = np.abs(n1) * ax.step <= np.abs(n2) * ay.step  # a column per X bin
    out = []
    for along_x in (True, False):
        sel = np.flatnonzero(meets & (by_x == along_x))
        if sel.size == 0:
            continue
        run, other = (ax, ay) if along_x else (ay, ax)
        a = n1[sel] if along_x else n2[sel]   # coefficient of the enumerated coordinate
        b = n2[sel] if along_x else n1[sel]   # of the solved one
        grid = run.centres
        # The solved coordinate's centre line and the band's reach along it, in bins.
        width = half[sel] * R / np.abs(b) / other.step
        K_all = np.minimum(2 * np.ceil(width).astype(int) + 2, other.bins)
        for K in np.unique(K_all):
            g0 = np.flatnonzero(K_all == K)
            per = max(1, _BAND_BATCH // (K * grid.size))
            for b0 in range(0, g0.size, per):
                g = g0[b0:b0 + per]
                i = sel[g]
                mid = (-c0[i, None] - a[g, None] * grid[None, :]) / b[g, None]  # (G, B)
                first = np.rint((mid - other.lo) / other.step - width[g, None]) \
                    .astype(np.int64)
                first = np.clip(first, 0, other.bins - K)
                j = first[:, :, None] + np.arange(K)[None, None, :]  # (G, B, K)
                sol = other.lo + j * other.step
                run_c = np.broadcast_to(grid[None, :, None], sol.shape)
                X, Y = (run_c, sol) if along_x else (sol, run_c)
                delta = np.abs(c0[i, None, None] + X * n1[i, None, None]
                               + Y * n2[i, None, None]) / np.sqrt(1.0 + X * X + Y * Y)
                weight = _band_weight(delta, s[i, None, None], band, profile, norm_step)
                keep = weight > 0
                G = len(g)
                out.append(Votes((np.where(keep, X, np.nan).reshape(G, -1),
                                  np.where(keep, Y, np.nan).reshape(G, -1)),
                                 weight=weight.reshape(G, -1), spread=(False, False),
                                 distinct=True, rows=rows[i]))
    return out


@relation("rotation_axis_from_velocity_differences", inputs=("vx", "vy", "vz"),
          optional_inputs=("region",), readouts=None, domain=_axis_domain, params={
              "centre": CENTRE,
              "pairs": Scalar("int", default=2, exclusive_minimum=0,
                              doc="Partners per record (each pair gives one great circle)."),
              "seed": Scalar("int", default=0, minimum=0,
                             doc="Seed of the fixed random pairing of the records."),
              "radius": Scalar("float", default=0.0, minimum=0.0,
                               doc="Partners within this many pixels of the record "
                                   "(retinotopic records: a seeded offset per pixel, "
                                   "uniform over the disc's area, the partner the voting "
                                   "record at that pixel, no pair where none votes); 0 "
                                   "(default): partners over all voting records, a "
                                   "seeded permutation.  A neighbourhood in which the "
                                   "records are mostly of one body, so that pairs do not "
                                   "straddle bodies."),
              "partners_from": Scalar("str", default="radius", choices=("radius", "region"),
                                      doc="Where a record's partners come from.  radius "
                                          "(default): within ``radius`` px (0: all voting "
                                          "records).  region: any voting record of the "
                                          "record's own region, at any distance "
                                          "(:func:`_region_partners`; needs the region "
                                          "field, implies same_region, radius unused): a "
                                          "body's pairs get the levers of its whole "
                                          "surface, and a small region loses no partner to "
                                          "the disc reaching past its edge."),
              "same_region": Scalar("bool", default=False,
                                    doc="Pair records of one region only: the link reads "
                                        "a fourth field, the record's region label (e.g. "
                                        "a depth_regions unit's, passed through the "
                                        "records), and a partner of another label is no "
                                        "pair, as a partner where no record votes.  "
                                        "False (default): the labels are not read."),
              "oversample": Scalar("float", default=1.0, minimum=1.0,
                                   doc="Samples per bin along the circle (>= 1)."),
              "rim_band": Scalar("float", default=0.0, minimum=0.0, maximum=1.0,
                                 doc="Equal-area chart only: a vote at an axis w with "
                                     "omega_x below this is cast at -w too, beyond the "
                                     "rim (the chart unfolded; size the space's range to "
                                     "sqrt(2 / (1 - rim_band))), so an axis near omega_x = "
                                     "0 (on the fold) has the same peak at both ends of "
                                     "the rim and the readout keeps one of them (the first "
                                     "in bin order) instead of hopping between them as "
                                     "noise moves votes across the fold; 0 (default): "
                                     "off."),
              "rim_weight": Scalar("bool", default=False,
                                   doc="Weight the coarse votes 2 omega_x / (1 + omega_x) "
                                       "(_rim_weight): random circles then cross every bin "
                                       "of the projected disc about equally often, so a "
                                       "noise-blurred body peak is not lost to the rim."),
              **AXIS_BAND_PARAMS,
          })
def rotation_axis_from_velocity_differences(src: Sources, space: Space, params: dict
                                            ) -> Votes | list[Votes]:
    """Beyond the paper: the axis from velocity differences within one frame.

    For two points of one rigid body (2.5) gives ``v_i - v_j = Omega x (x_i - x_j)``, so
    every velocity difference is perpendicular to omega, at any instant and whatever
    ``a_b`` and ``dOmega/dt``: <(v_i, v_j), omega, (v_i - v_j) . omega = 0>, a great circle
    of votes per pair (as ``rotation_axis_great_circle``, which uses accelerations, i.e.
    differences in time).  Each record is paired with ``pairs`` partners by a fixed random
    permutation (seeded), so pairs mixing bodies or noise are spread evenly; only one
    difference of the velocities is taken, where the pair method takes two differences
    and a cross product.  With ``radius`` > 0 (retinotopic records) each partner is
    the voting record at a seeded offset within ``radius`` pixels instead
    (:func:`_near_partners`): on an image of several bodies, pairs then seldom straddle
    two bodies (docs/combined.md, "Closer to the acceptance").  With ``same_region``
    the link's fourth field is a region label per record (the depth-continuous regions
    of ``depth_regions``: an occluding boundary is a depth discontinuity) and only
    partners of the record's own label make a pair, so pairs never straddle an
    occluding boundary (docs/combined.md, "Several bodies"); with ``partners_from:
    region`` the partners are any of the region's voting records, at any distance
    (:func:`_region_partners`).  The coarse space may be the paper's orthographic
    (omega_y, omega_z) plane or the equal-area chart (axes ``lambert_y, lambert_z``,
    :func:`netsim.rigid.rotation.omega_to_equal_area`), which needs no ``rim_weight``.

    With ``velocity_noise`` > 0 (``sigma``, that fraction of the records' RMS speed, per
    component) a pair's circle is uncertain by ``s = sqrt(2) sigma / |v_i - v_j|``
    radians (:func:`axis_band_sigma`) and it votes the band of axes within ``band * s``
    of it, weighted by ``profile`` (:func:`_band_circle_votes`); pairs whose band is
    wider than ``max_band`` do not vote.  velocity_noise 0: the exact great circles.

    Example network: ``networks/rigid_motion_velocity_pairs.yaml``.
    """
    # Partners are drawn among all voting records (Sources.everyone), not among the
    # family's chunk, so the pairs do not depend on its chunk size.
    whole, position = src.everyone()
    v_all = np.stack(whole.values[0:3], axis=-1)
    v = v_all[position]
    diffs = []
    radius = float(params.get("radius", 0.0))
    by_region = params.get("partners_from", "radius") == "region"
    region = None
    if params.get("same_region", False) or by_region:
        if len(whole.values) < 4:
            what = "partners_from: region" if by_region else "same_region"
            raise NetsimError(f"rotation_axis_from_velocity_differences: {what} needs "
                              "a fourth field, the records' region label (fields: [vx, vy, "
                              "vz, region])")
        region = np.asarray(whole.values[3])
    if by_region:
        partners = _region_partners(int(params["seed"]), whole.coords, region,
                                    int(params["pairs"]))
    elif radius > 0:
        partners = _near_partners(int(params["seed"]), whole.coords, int(params["pairs"]),
                                  radius)
    else:
        partners = _partners(int(params["seed"]), len(v_all), int(params["pairs"]))
    for perm in partners:
        partner = perm[position]
        if region is not None:  # another region's partner: no pair
            partner = np.where(region[np.maximum(partner, 0)] == region[position],
                               partner, -1)
        d = v - v_all[np.maximum(partner, 0)]
        d[(partner == position) | (partner < 0)] = 0.0
        diffs.append(d)
    sigma = float(params.get("velocity_noise", 0.0)) * _rms_speed(whole, v_all)
    if sigma > 0:
        sigmas = [axis_band_sigma(d, np.sqrt(2.0) * sigma) for d in diffs]
        return _band_circle_votes(diffs, sigmas, _centre_axis(src, params), space, params,
                                  bool(params.get("rim_weight", False)))
    return _circle_votes(diffs, _centre_axis(src, params), space, params["oversample"],
                         bool(params.get("rim_weight", False)),
                         float(params.get("rim_band", 0.0)))


@relation("rigid_magnitude_from_velocity_differences",
          inputs=("x", "y", "z", "vx", "vy", "vz"), readouts=None, params={
              "omega": OMEGA,
              "pairs": Scalar("int", default=4, exclusive_minimum=0,
                              doc="Partners per record (each pair gives one vote)."),
              "seed": Scalar("int", default=0, minimum=0,
                             doc="Seed of the fixed random pairing of the records."),
              "min_lever": Scalar("float", default=0.1, minimum=0.0,
                                  doc="Pairs whose lever |omega x (x_i - x_j)| is below "
                                      "this fraction of the pairs' RMS lever do not vote "
                                      "(nearly along the axis: no rotation to see)."),
              "velocity_noise": VELOCITY_NOISE,
              "band": BAND,
              "max_band": Scalar("float", default=0.5, exclusive_minimum=0.0,
                                 doc="Pairs whose band half-width exceeds this fraction of "
                                     "their M do not vote (with velocity_noise > 0)."),
          })
def rigid_magnitude_from_velocity_differences(src: Sources, space: Space, params: dict
                                              ) -> Votes:
    """The signed |Omega| with omega known, from velocity differences (decomposition).

    For two points of one rigid body (2.5) gives ``v_i - v_j = |Omega| omega x d``,
    ``d = x_i - x_j``, whatever v_T and whatever origin: with omega* known every pair of
    records votes for ``M = (v_i - v_j) . (omega x d) / |omega x d|^2`` (exact for a body
    pair, signed by the folded axis).  This splits (4.6)'s four unknowns once more, as the
    paper's decomposition <(a, b1*), b2, f2> does (Section 4, "Hough Decompositions"):
    |Omega| first, free of v_T, then the (|Omega|, v_Tk) spaces around it.  The space's
    one axis is signed-log, ``sign(M) (ln|M| + 16)`` (:func:`signed_log`), so one space
    holds every scale of rotation at the same relative resolution.  Pairs are drawn as
    in ``rotation_axis_from_velocity_differences`` (seeded permutations of all records).
    With ``velocity_noise`` > 0 each pair votes a band ``M +- band * sqrt(2) sigma /
    |omega x d|`` (``sigma`` that fraction of the records' RMS speed): the interval its
    measurement allows.

    Example network: ``networks/rigid_motion.yaml``.
    """
    n = src.n
    nan = Votes((np.full((n, 1), np.nan),), distinct=True)
    omega = _omega_once(src.readouts, params["omega"])
    if omega is None or n == 0:
        return nan
    whole, position = src.everyone()
    # Per coordinate (columns, not (N, 3) rows): the same operations in the same order
    # as np.cross and a sum over three components, so the same bits, in fewer passes.
    x_all, v_all = whole.values[0:3], whole.values[3:6]
    compiled = _twin("pairs.pair_terms", (*x_all, *v_all))
    if compiled is None:
        x, v = [c[position] for c in x_all], [c[position] for c in v_all]
    else:  # the records in rows: a partner drawn at random is one cache line
        xv = np.stack((*x_all, *v_all), axis=1)
    sigma = float(params["velocity_noise"]) * _rms_speed_of(v_all)
    o0, o1, o2 = omega[0], omega[1], omega[2]

    perms = list(_partners(int(params["seed"]), len(x_all[0]), int(params["pairs"])))
    # The compiled path writes each pairing's signed-log M into its column of the votes.
    stacked = np.empty((n, len(perms))) if compiled is not None and sigma <= 0 else None

    def one_pairing(job: tuple[int, np.ndarray]):
        """The votes of the pairs (record, perm[record]): their signed-log M (into
        column j of ``stacked`` when there is one), or with velocity noise the ends
        (lo, hi) of their bands."""
        j, perm = job
        if compiled is not None:  # the same bits in one compiled pass (kernels: numba)
            m, w2, same = np.empty(n), np.empty(n), np.empty(n, bool)
            compiled(xv, position, perm, float(o0), float(o1), float(o2), m, w2, same)
        else:
            partner = perm[position]
            same = partner == position
            d0, d1, d2 = (x[j] - x_all[j][partner] for j in range(3))
            w0, w1, w2_ = o1 * d2 - o2 * d1, o2 * d0 - o0 * d2, o0 * d1 - o1 * d0  # omega x d
            w2 = w0 * w0 + w1 * w1 + w2_ * w2_
            with np.errstate(divide="ignore", invalid="ignore"):
                m = ((v[0] - v_all[0][partner]) * w0 + (v[1] - v_all[1][partner]) * w1
                     + (v[2] - v_all[2][partner]) * w2_) / w2
        # The floor is min_lever of the RMS lever over every record's pair, not the
        # chunk's: a chunk's votes must not depend on how the family split the records.
        w2_all = w2 if n == len(x_all[0]) else _pair_levers2(x_all, perm, omega)
        with np.errstate(divide="ignore", invalid="ignore"):
            rms_lever = float(np.sqrt(np.nanmean(w2_all))) if np.any(np.isfinite(w2_all)) \
                else 0.0
        if compiled is not None and sigma <= 0:  # the gate and the signed log compiled
            from netsim.kernels.pairs import gated_magnitudes, signed_log_of

            gated, size = gated_magnitudes(m, w2, same, params["min_lever"] * rms_lever)
            with np.errstate(divide="ignore"):
                log_abs = np.log(size)  # numpy's log: the reference's bits
            signed_log_of(gated, log_abs, stacked[:, j])
            return None
        lever = np.sqrt(w2)
        with np.errstate(divide="ignore", invalid="ignore"):
            bad = ~(lever > params["min_lever"] * rms_lever) | same
        m = np.where(bad, np.nan, m)
        if sigma <= 0:
            return signed_log(m)  # elementwise: the bits of the stacked columns'
        with np.errstate(divide="ignore", invalid="ignore"):
            e = params["band"] * np.sqrt(2.0) * sigma / lever
            # A band wider than max_band of its own value says almost nothing (and
            # would cover thousands of bins): such pairs do not vote.
            wide = ~(e <= params["max_band"] * np.abs(m))
        return np.where(wide, np.nan, m - e), np.where(wide, np.nan, m + e)

    # The pairings are independent (numpy and the compiled pass release the GIL): on
    # the pool's threads too when the step has not taken them (map_threads keeps the
    # order, so the votes are the same).
    from netsim.kernels import map_threads

    cols = map_threads(one_pairing, list(enumerate(perms)))
    if stacked is not None:
        return Votes((stacked,), distinct=True)
    if sigma <= 0:
        return Votes((np.stack(cols, axis=1),), distinct=True)
    los, his = [lo for lo, _ in cols], [hi for _, hi in cols]
    return _band_votes(np.concatenate(los), np.concatenate(his), space, len(cols), n)


def _pair_levers2(x_all: Sequence[np.ndarray], perm: np.ndarray, omega) -> np.ndarray:
    """``|omega x (x_i - x_perm(i))|^2`` for every record ``i`` (the numpy path's
    operations, so the values the unchunked relation computes)."""
    o0, o1, o2 = omega[0], omega[1], omega[2]
    d0, d1, d2 = (x_all[j] - x_all[j][perm] for j in range(3))
    w0, w1, w2_ = o1 * d2 - o2 * d1, o2 * d0 - o0 * d2, o0 * d1 - o1 * d0
    return w0 * w0 + w1 * w1 + w2_ * w2_


def _twin(name: str, arrays, ok: bool = True):
    """The compiled twin ``netsim.kernels.<name>`` (``"pairs.pair_terms"``) of a loop of
    the numpy path, when the family runs with ``kernels: numba`` (:func:`netsim.kernels.
    active`), ``ok``, and every array of ``arrays`` is float64 (the numpy path's dtype),
    else None: the numpy path, the reference.  Every twin gives its bits
    (``tests/kernels/``)."""
    from netsim import kernels

    if not ok or kernels.active() != "numba" or \
            any(np.asarray(a).dtype != np.float64 for a in arrays):
        return None
    import importlib

    module, function = name.split(".")
    return getattr(importlib.import_module(f"netsim.kernels.{module}"), function)


def _centroid(cols: Sequence[np.ndarray]) -> np.ndarray:
    """:func:`~netsim.rigid.vec.finite_mean3` of the position columns, compiled
    (:func:`netsim.kernels.membership.finite_mean3`, the same bits) under ``kernels:
    numba`` with float64 columns."""
    compiled = _twin("membership.finite_mean3", cols)
    return finite_mean3(cols) if compiled is None else compiled(*cols)


def _band_votes(lo: np.ndarray, hi: np.ndarray, space: Space, groups: int, n: int
                ) -> list[Votes]:
    """Interval votes ``[lo, hi]`` (signed magnitudes, ``groups`` per record, stacked
    group by group) on the signed-log axis, every bin between the ends."""
    ax = space.axes[0]
    a, b = signed_log(lo), signed_log(hi)
    width = np.where(np.isfinite(a) & np.isfinite(b), np.abs(b - a), 0.0)
    k = int(min(np.max(width, initial=0.0) / ax.step, ax.bins)) + 2
    t = np.linspace(0.0, 1.0, k)
    pts = a[:, None] + (b - a)[:, None] * t[None, :]  # (groups * n, k)
    out = []
    for g in range(groups):
        out.append(Votes((pts[g * n:(g + 1) * n],), rows=np.arange(n)))
    return out


def _records_xv(src: Sources) -> tuple[np.ndarray, np.ndarray, None]:
    return np.stack(src.values[0:3], axis=-1), np.stack(src.values[3:6], axis=-1), None


def _rms_speed_of(v: Sequence[np.ndarray]) -> float:
    """:func:`_rms_speed` of velocity columns ``(vx, vy, vz)`` (the same bits)."""
    s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    s = s[np.isfinite(s)]
    return float(np.sqrt(s.mean())) if s.size else 0.0


def _rms_speed(whole: Sources, v_all: np.ndarray) -> float:
    """The RMS speed of all voting records (finite ones): the noise level's scale."""
    s = np.sum(v_all * v_all, axis=1)
    s = s[np.isfinite(s)]
    return float(np.sqrt(s.mean())) if s.size else 0.0


@functools.lru_cache(maxsize=8)
def _partners(seed: int, n: int, pairs: int) -> tuple[np.ndarray, ...]:
    """The ``pairs`` seeded permutations of ``n`` records (cached: the family calls the
    relation once per chunk, and ``netsim inspect`` once per record)."""
    rng = np.random.default_rng(seed)
    perms = tuple(rng.permutation(n) for _ in range(pairs))
    for p in perms:
        p.flags.writeable = False
    return perms


def _pixel_uniform(seed: int, draw: int, x: np.ndarray, y: np.ndarray, salt: int
                   ) -> np.ndarray:
    """A uniform number in [0, 1) for each pixel (x, y), a hash (splitmix64's finaliser)
    of the seed, the draw, the pixel and ``salt``: the same for a pixel whatever else is
    in the call."""
    with np.errstate(over="ignore"):
        z = (np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15)
             + np.uint64(draw * 4 + salt) * np.uint64(0xD1B54A32D192ED03)
             + x.astype(np.uint64) * np.uint64(0xAEF17502108EF2D9)
             + y.astype(np.uint64) * np.uint64(0x94D049BB133111EB))
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)).astype(np.float64) * 2.0 ** -53


def _near_partners(seed: int, coords: tuple[np.ndarray, ...], pairs: int, radius: float
                   ) -> list[np.ndarray]:
    """For each of the records at pixel positions ``coords`` ((x, y) = (column, row)),
    ``pairs`` partners: the record at the pixel a seeded offset away, uniform over the
    area of the disc of ``radius`` px (rounded to a pixel, never (0, 0)), -1 where no
    record stands there.  The offsets belong to the pixels (a hash of the seed, the draw
    and the pixel, :func:`_pixel_uniform`), not to the records, so which records vote
    does not move the others' partners.

    Examples
    --------
    >>> y, x = (a.ravel().astype(float) for a in np.indices((4, 4)))
    >>> p, = _near_partners(0, (x, y), 1, 1.5)
    >>> bool(np.all(np.maximum(np.abs(x[p] - x), np.abs(y[p] - y))[p >= 0] <= 1))
    True
    >>> bool(np.all(p != np.arange(16))), bool(np.any(p < 0)), bool(np.all(p < 16))
    (True, True, True)
    """
    cx = np.rint(np.asarray(coords[0], float)).astype(np.int64)
    cy = np.rint(np.asarray(coords[1], float)).astype(np.int64)
    if cx.size == 0:
        return [np.zeros(0, np.int64) for _ in range(pairs)]
    h, w = int(cy.max()) + 1, int(cx.max()) + 1
    where = np.full((h, w), -1, np.int64)
    where[cy, cx] = np.arange(cx.size)
    out = []
    for k in range(pairs):
        r = radius * np.sqrt(_pixel_uniform(seed, k, cx, cy, 0))
        a = 2.0 * np.pi * _pixel_uniform(seed, k, cx, cy, 1)
        dx, dy = np.rint(r * np.cos(a)).astype(np.int64), np.rint(r * np.sin(a)).astype(np.int64)
        zero = (dx == 0) & (dy == 0)
        dx[zero] = np.where(np.cos(a[zero]) >= 0, 1, -1)  # the nearest pixel off centre
        px, py = cx + dx, cy + dy
        inside = (px >= 0) & (px < w) & (py >= 0) & (py < h)
        p = np.full(cx.size, -1, np.int64)
        p[inside] = where[py[inside], px[inside]]
        out.append(p)
    return out


def _region_partners(seed: int, coords: tuple[np.ndarray, ...], region: np.ndarray,
                     pairs: int) -> list[np.ndarray]:
    """For each record, ``pairs`` partners among the records of its own ``region`` label:
    the one at rank ``floor(u n)`` of the region's ``n`` records (in the records' order),
    ``u`` a uniform number hashed from the seed, the draw and the record's pixel
    (:func:`_pixel_uniform`), the next rank when that is the record itself, -1 in a
    region of one record.  A pixel keeps its partner while the region's voters stay the
    same, and records of other regions never move it.

    Examples
    --------
    >>> x = np.arange(6.0); y = np.zeros(6); region = np.array([1, 1, 2, 2, 2, 3])
    >>> p, = _region_partners(0, (x, y), region, 1)
    >>> bool(np.all(region[p[:5]] == region[:5])), bool(np.all(p[:5] != np.arange(5)))
    (True, True)
    >>> int(p[5])
    -1
    """
    cx = np.rint(np.asarray(coords[0], float)).astype(np.int64)
    cy = np.rint(np.asarray(coords[1], float)).astype(np.int64)
    n = cx.size
    if n == 0:
        return [np.zeros(0, np.int64) for _ in range(pairs)]
    order = np.argsort(region, kind="stable")  # the records grouped by label
    _, start, group, count = np.unique(region[order], return_index=True,
                                       return_inverse=True, return_counts=True)
    rank_of = np.empty(n, np.int64)
    rank_of[order] = np.arange(n) - start[group]
    g = np.empty(n, np.int64)
    g[order] = group
    size, first = count[g], start[g]
    out = []
    for k in range(pairs):
        rank = np.minimum((_pixel_uniform(seed, k, cx, cy, 2) * size).astype(np.int64),
                          size - 1)
        rank = np.where(rank == rank_of, (rank + 1) % size, rank)  # never itself
        p = order[first + rank]
        out.append(np.where(size > 1, p, -1))
    return out


# ------------------------------------------------------------------- magnitude and v_T

_COMPONENT = {"x": 0, "y": 1, "z": 2}


def _records(src: Sources) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    x = np.stack(src.values[0:3], axis=-1)
    v = np.stack(src.values[3:6], axis=-1)
    return x, v, src.values[6]


_ESTIMATES: list = []  # one entry: (key, whole, readout values, result); see _estimate
#: Held while a per-step cache (_ESTIMATES, _CENTROIDS) is filled: the families of one
#: step that run on several threads at once (the nine-frame spaces, the members) and ask
#: for the same estimate wait for the first one's instead of each computing it.
_FILLING = threading.RLock()
_OMEGAS: list = []  # one entry: (readouts, names, omega); see _omega_once


def _omega_once(readouts, names) -> np.ndarray | None:
    """:func:`omega_from_readouts`, computed once for the readouts of one family call
    (the same dict for all its chunks) and reused for the other chunks."""
    names = tuple(names)
    hit = _OMEGAS[0] if _OMEGAS else None  # one read: another thread may replace it
    if hit is not None and hit[0] is readouts and hit[1] == names:
        return hit[2]
    omega = omega_from_readouts(readouts, names)
    _OMEGAS[:] = [(readouts, names, omega)]
    return omega


_CENTROIDS: list = []  # one entry: (whole, centroid); see records_centroid


def records_centroid(src: Sources) -> np.ndarray:
    """The centroid of the positions of all voting records of the call
    (:meth:`Sources.everyone`, non-finite records left out): the origin ``origin:
    centroid`` votes about.  Computed once per call of the family (cached on the
    records object) and the same for all its chunks.

    Examples
    --------
    >>> from netsim.relations import Sources
    >>> x = (np.array([0.0, 2.0, np.nan]), np.array([1.0, 3.0, 0.0]), np.zeros(3))
    >>> src = Sources(x + (np.zeros(3),) * 4, (), np.ones(3), np.arange(3))
    >>> records_centroid(src).tolist()
    [1.0, 2.0, 0.0]
    """
    whole, _ = src.everyone()
    hit = _CENTROIDS[0] if _CENTROIDS else None  # one read: another thread may replace it
    if hit is not None and hit[0] is whole:
        return hit[1]
    with _FILLING:
        hit = _CENTROIDS[0] if _CENTROIDS else None  # filled while this thread waited?
        if hit is not None and hit[0] is whole:
            return hit[1]
        c = _centroid(whole.values[0:3])
        _CENTROIDS[:] = [(whole, c)]
    return c


def _estimate(src: Sources, params: dict
              ) -> tuple[RigidEstimate, Sources, np.ndarray, float | None]:
    """The estimate from the readouts, its |Omega| weighted (:func:`slope_weights`) over
    all voting records, not the family's chunk (:meth:`Sources.everyone`); with those
    records and their ``rho = x - origin0``.

    The family calls the relation once per chunk with the same records and readouts
    (the same objects), and the families of one step that read the same records and
    readouts (the nine-frame spaces and the members: one readout value object per step,
    ``readout.one_step``) ask for the same estimate: it is computed once and reused while
    the records object and the value object of every readout it reads are the same (the
    cache holds those objects, so their ids stay theirs)."""
    whole, _ = src.everyone()
    names = (*params["omega"], *params["translation"], *params["translation_fine"],
             *params.get("magnitude", ()))
    key = (id(whole), tuple(params["origin0"]), tuple(params["omega"]),
           tuple(params["translation"]), tuple(params["translation_fine"]),
           tuple(params.get("magnitude", ())), params.get("translation_origin", "fixed"))
    values = tuple(src.readouts.get(name) for name in names)

    def cached():
        hit = _ESTIMATES[0] if _ESTIMATES else None  # one read: another thread may replace it
        if hit is not None and hit[0] == key and hit[1] is whole and \
                all(a is b for a, b in zip(hit[2], values)):
            return hit[3]
        return None

    if (hit := cached()) is not None:
        return hit
    with _FILLING:
        if (hit := cached()) is not None:  # filled while this thread waited
            return hit
        return _fill_estimate(src, params, whole, key, values)


def _fill_estimate(src: Sources, params: dict, whole: Sources, key: tuple, values: tuple):
    """:func:`_estimate` computed, and kept in :data:`_ESTIMATES` (with _FILLING held)."""
    # rho from the three position columns alone (the velocities are not needed here):
    # the same stack and difference as _records(whole)[0] - origin0.  With the spin
    # stage's |Omega| (magnitude) the estimate does not weigh the spaces by rho: then it
    # is left to whoever needs it (None).
    rho = None if params.get("magnitude", ()) else \
        np.stack(whole.values[0:3], axis=-1) - np.asarray(params["origin0"], float)
    centroid = params.get("translation_origin", "fixed") == "centroid"
    origin = records_centroid(src) if centroid else None
    est = estimate_from_readouts(src.readouts, params["omega"], params["translation"],
                                 params["translation_fine"], rho=rho,
                                 magnitude=params.get("magnitude", ()), origin=origin,
                                 origin0=params["origin0"])
    t_all = whole.values[6]
    time = float(np.max(t_all)) if t_all.size else None  # the frame's time: of all records
    result = (est, whole, rho, time)
    _ESTIMATES[:] = [(key, whole, values, result)]
    return result


def _origin(src: Sources, params: dict) -> np.ndarray | None:
    """The origin ``rho = x - origin`` is taken about: ``origin0`` (``origin: fixed``),
    the records' centroid (``centroid``), the screw axis point (``screw``), each shape
    (3,), or ``x_b(t)`` of every record, advanced by (4.2) (``advanced``, shape (N, 3));
    None while the fixed-origin spaces have no peak."""
    if params["origin"] == "fixed":
        return np.asarray(params["origin0"], float)
    if params["origin"] == "centroid":
        return records_centroid(src)
    est, _, _, time = _estimate(src, params)
    if params["origin"] == "screw":
        if est.Omega is None or est.origin is None:
            return None
        p = screw_axis(est.origin, est.v_origin, est.Omega).point
        if not np.all(np.isfinite(p)):  # no rotation, no axis: about the centroid
            p = est.origin
        return p
    if est.Omega is None or time is None:
        return None
    v_b = advanced_translation(est.v_T, est.Omega, time, params["reference_time"])
    return origin_estimate(src.values[6], v_b, params["origin0"], params["reference_time"])


TRANSLATION_PARAMS = {
    "component": Scalar("str", choices=("x", "y", "z"),
                        doc="k of the k-th component of (4.6) this space votes on."),
    "omega": OMEGA,
    "translation": TRANSLATION,
    "translation_fine": TRANSLATION_FINE,
    "centre": CENTRE,
    "origin": Scalar("str", default="fixed", choices=("fixed", "advanced", "centroid", "screw"),
                     doc="fixed: rho = x - origin0 at every frame (the per-frame spaces); "
                         "centroid: rho = x - c, c the centroid of the frame's records (an "
                         "origin inside the data, so v_T is bounded by the records' speeds: "
                         "the range may be [-speed_max, speed_max]); "
                         "advanced: rho = x - x_b(t), the origin advanced by (4.2) with v_b "
                         "from the per-frame spaces' readouts (translation, "
                         "translation_fine), so v_T = v_b is the same in every frame "
                         "(exact when x_b(0) lies on the rotation axis, as in the paper's "
                         "experiments); screw: rho = x - p(t), p the point of the screw "
                         "axis nearest the centroid, from the same readouts (needs "
                         "translation_origin: centroid): v_T is the slide along the axis, "
                         "the same in every frame for any constant motion and at most "
                         "the records' speed (the origin the paper wished for)."),
    "translation_origin": TRANSLATION_ORIGIN,
    "magnitude": MAGNITUDE,
    "origin0": ORIGIN0,
    "reference_time": T0,
}


@relation("rigid_translation_component", inputs=RECORD_FIELDS, readouts=None,
          params=TRANSLATION_PARAMS)
def rigid_translation_component(src: Sources, space: Space, params: dict
                                ) -> Votes | list[Votes]:
    """<(rho, omega*), (|Omega|, v_Tk), k-th component of (4.6)>, (4.7), k = x, y, z.

    With the axis omega* read from the omega readouts (``omega``: coarse, or coarse and
    fine), (4.6) ``v = v_T + |Omega| omega x rho`` leaves four unknowns, split into three
    2-d transforms: each record votes along the line
    ``v_Tk = v_k - |Omega| (omega x rho)_k`` of the (|Omega|, v_Tk) plane (the first axis
    |Omega|, the second v_Tk; a symmetric |Omega| range resolves the sign of the folded
    axis).  ``rho = x - origin0`` (``origin: fixed``), or ``rho = x - x_b(t)`` with the
    origin advanced by (4.2) from the fixed-origin spaces' readouts (``origin: advanced``,
    :func:`advanced_translation`).  With ``centre`` (the coarse (|Omega|, v_Tk) readout)
    the votes go to offsets (d|Omega|, dv_Tk) around it: the finer space.
    Lines are sampled bin by bin along the axis they are flatter in (no bin skipped).
    No votes until omega* has a peak.

    Example network: ``networks/rigid_motion.yaml``.
    """
    n = src.n
    nan = Votes((np.full((n, 1), np.nan), np.full((n, 1), np.nan)), distinct=True)
    omega = _omega_once(src.readouts, params["omega"])
    if omega is None or n == 0:
        return nan
    origin = _origin(src, params)
    if origin is None:
        return nan
    k = _COMPONENT[params["component"]]
    scaled = bool(params.get("magnitude", ()))
    spin = 0.0
    if scaled:  # |Omega| = M* r: the line in (r, V)
        spin = magnitude_from_readouts(src.readouts, params.get("magnitude", ()))
        if spin is None:
            return nan
    m0 = v0 = 0.0
    if params["centre"]:
        centre = _get(src.readouts, params["centre"][0])
        if centre is None:
            return nan
        m0, v0 = float(centre[0]), float(centre[1])
        if scaled:
            m0 = 0.0  # around M* itself: the coarse r is ill-conditioned when lines are flat
    # v_Tk = v_k + slope |Omega|: the k-th component of np.cross(omega, rho) alone, by
    # the same products and difference (the same bits), from the two columns of
    # rho = x - origin it needs (x - origin column by column: the same bits as the
    # (N, 3) difference, without stacking the records).
    i, j = (k + 1) % 3, (k + 2) % 3
    # one origin for all records (an advanced origin, one per record, stays numpy)
    compiled = _twin("lines.translation_line_terms",
                     (src.values[i], src.values[j], src.values[3 + k], origin),
                     ok=np.shape(origin) == (3,))
    if compiled is not None:  # the same bits in one compiled pass (kernels: numba)
        terms = compiled(src.values[i], src.values[j], src.values[3 + k],
                         float(origin[i]), float(origin[j]), float(omega[i]),
                         float(omega[j]), float(spin), scaled, bool(params["centre"]),
                         m0, v0, space.axes[0].step, space.axes[1].step)
        return _line_votes(*terms, space)
    rho_i, rho_j = (src.values[c] - origin[..., c] for c in (i, j))
    slope = -(omega[i] * rho_j - omega[j] * rho_i)
    intercept = src.values[3 + k]
    if scaled:
        if params["centre"]:  # the finer space: |Omega| = M* (1 + dr), around r = 1
            intercept = intercept + slope * spin
        slope = slope * spin
    # The line  slope * M - V = -intercept  in (M, V) = (|Omega|, v_Tk).
    c = -intercept
    if params["centre"]:
        c = c - slope * m0 + v0  # offsets: M = m0 + dM, V = v0 + dV
    return _line_points(slope, -np.ones(n), c, space)


def _one_bin_per_record(source_shape, space: Space, params: dict) -> str | None:
    """rigid_membership votes each record's own index: the target needs one bin each."""
    n = int(np.prod(source_shape))
    axis = space.axes[0]
    if len(space.axes) != 1 or axis.bins != n or axis.lo != 0 or axis.hi != max(n - 1, 1):
        return (f"the members axis has {axis.bins} record bins from {axis.lo:g} to "
                f"{axis.hi:g} but the source has {n} records; expected "
                f"{{bins: {n}, range: [0, {max(n - 1, 1)}]}}")
    return None


@relation("rigid_membership", inputs=RECORD_FIELDS, readouts=None, check=_one_bin_per_record,
          params={
    "omega": OMEGA,
    "translation": TRANSLATION,
    "translation_fine": TRANSLATION_FINE,
    "translation_origin": TRANSLATION_ORIGIN,
    "magnitude": MAGNITUDE,
    "origin0": ORIGIN0,
    "tolerance": Scalar("float", default=0.02, exclusive_minimum=0.0,
                        doc="Relative tolerance of (4.6): |v - v_pred| <= tolerance * "
                            "scale (netsim.rigid.filtering.consistent)."),
    "scale": Scalar("str", default="spread", choices=("spread", "rms_speed"),
                    doc="spread: the RMS spread of the predicted velocities (needs no "
                        "labels); rms_speed: the RMS predicted speed."),
    "speed_floor": Scalar("float", default=0.0, minimum=0.0,
                          doc="The tolerance is at least this fraction of the records' "
                              "largest speed: the resolution of the v_T spaces (sized "
                              "from speed_max), for a body whose velocity spread is far "
                              "below its speed (a fast translation, a slow turn)."),
    "velocity_noise": VELOCITY_NOISE,
    "noise_tolerance": Scalar("float", default=3.4, exclusive_minimum=0.0,
                              doc="With velocity_noise > 0 the tolerance is at least this "
                                  "many standard deviations (3.4: 99 % of a 3-d Gaussian)."),
})
def rigid_membership(src: Sources, space: Space, params: dict) -> Votes:
    """Recursive filtering (Section 4, Figure 12): the records that satisfy (4.6).

    With the found parameters (omega*, |Omega|, v_T and the origin (4.2)) every record
    whose velocity matches ``v_T + Omega x (x - x_b)`` within the tolerance votes for its
    own index on the target's one axis (the records, bins 0..N-1), the others do not: the
    target holds the mask (1: part of the body).  The paper tests each vector with (4.6)
    ("(3.6)" in its text) and highlights the members (Figure 12).

    Example network: ``networks/rigid_motion.yaml``.
    """
    n = src.n
    origin0 = np.asarray(params["origin0"], float)
    # The estimate and the tolerance's scale are taken over all voting records, not the
    # family's chunk or the one record `netsim inspect` asks about.
    est, whole, rho_all, _ = _estimate(src, params)
    if est.Omega is None or n == 0:
        return Votes((np.full((n, 1), np.nan),), distinct=True)
    # the per-record terms compiled, with float64 records and parameters (3-vectors)
    params3 = (origin0, est.Omega, est.v_T)
    spread = _twin("membership.spread_terms",
                   (*src.values[0:6], *whole.values[0:3], *params3),
                   ok=whole.n > 0 and all(np.shape(a) == (3,) for a in params3))
    compiled = None if spread is None else (spread, _twin("membership.member_index", ()))
    # The per-frame spaces found v_T at the fixed point origin0: v = v_T + Omega x rho.
    if compiled is not None:  # the same bits, the per-record terms in compiled loops
        dev, sq = compiled[0](*whole.values[0:3], origin0, est.Omega, est.v_T)
        if params["scale"] == "rms_speed":
            scale = float(np.sqrt(np.mean(sq)))
        else:  # velocity_spread's operations on the same terms
            scale = max(float(np.sqrt(np.mean(dev))), 1e-9 * float(np.sqrt(np.mean(sq))))
    else:
        if rho_all is None:  # not taken by the estimate (magnitude given)
            rho_all = np.stack(whole.values[0:3], axis=-1) - origin0
        predicted = rigid_velocity(rho_all, np.zeros(3), est.v_T, est.Omega)
        if params["scale"] == "rms_speed":
            scale = float(np.sqrt(np.mean(np.sum(predicted ** 2, axis=1))))
        else:
            scale = velocity_spread(predicted)
    tol = params["tolerance"] * scale
    floor = params.get("speed_floor", 0.0)
    noise = params.get("velocity_noise", 0.0)
    if floor or noise:
        # |v| column by column: np.sum over the (N, 3) stack's last axis adds its three
        # components in this order (as norm3), so the same bits without the stack.
        v0, v1, v2 = whole.values[3:6]
        speeds = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        speeds = speeds[np.isfinite(speeds)]
        if floor and speeds.size:
            tol = max(tol, floor * float(speeds.max()))
        if noise and speeds.size:
            sigma = noise * float(np.sqrt(np.mean(speeds ** 2)))
            tol = max(tol, params.get("noise_tolerance", 3.4) * sigma)
    if compiled is not None:
        index = compiled[1](*src.values[0:6], src.index, origin0, est.Omega, est.v_T,
                            max(tol, 1e-300))
        return Votes((index[:, None],), distinct=True)
    x, v, _ = _records(src)
    mask = consistent(x - origin0, v, np.zeros(3), est.v_T, est.Omega, tolerance=1.0,
                      scale=max(tol, 1e-300))
    index = np.where(mask, src.index.astype(float), np.nan)
    return Votes((index[:, None],), distinct=True)


