"""Unit functions for Horn-Schunck with warping, as network dynamics
(``networks/combined_warped.yaml``).

Horn-Schunck's constraint (2.9), ``f_x u + f_y v + f_t = 0``, is the first-order Taylor
expansion of brightness constancy; it fails when the displacement is more than about a
pixel (the scenes of ``docs/combined.md`` move 1-2 px per frame).  The standard fix
(beyond the paper) is to linearise about a current estimate ``w`` instead of about 0:
sample the second frame at ``x + w`` and write the constraint for the whole flow,

    f_x u + f_y v + (f_t^w - f_x w_u - f_y w_v) = 0,

``f_t^w`` the temporal derivative between frame 0 and frame 1 warped by ``w``.  The
relaxation (2.16)-(2.17) is unchanged: it reads these derivatives at its ``grad`` site.
``w`` is a population that follows the flow slowly (``leaky_follow``), so that warping
runs at the same time as the relaxation (no outer loop run to convergence first).

- ``warped_derivatives``: the derivatives (2.9) of frame 0 and frame 1 sampled at
  ``x + w`` (cubic, :func:`netsim.builder.units.sampling.sample_at`, after the
  presmoothing), ``f_t``
  linearised about ``w``; and ``residual``, ``|f_t^w|`` (the brightness change left
  after the warp).
- ``leaky_follow``: ``w <- w + rate (input - w)``, a first-order low-pass of its input.
- ``brightness_residual``: per pixel, the brightness-constancy residual
  ``|f_x u + f_y v + f_t|`` of the current flow (in brightness levels per frame), and a
  record confidence ``output`` = 1 where it is at most ``threshold``.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from netsim.builder.units.horn_schunck import CENTRAL4, derivatives_original
from netsim.builder.units.sampling import sample_at
from netsim.errors import NetsimError
from netsim.registry import unit_function
from netsim.spec.schema import Scalar


def warped_derivatives_of(f0: np.ndarray, f1: np.ndarray, wu: np.ndarray, wv: np.ndarray,
                          variant: str = "modified", sigma: float = 1.0, order: int = 3
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(f_x, f_y, f_t, f_t^w)``: the derivatives (2.9) of ``f0`` and ``f1`` sampled at
    ``x + w`` (columns ``wu``, rows ``wv``; spline of ``order``, nearest edge value
    outside), with ``f_t = f_t^w - f_x w_u - f_y w_v``, the constraint linearised about
    ``w``.

    ``modified``: both frames are presmoothed (Gaussian ``sigma``) *before* the second is
    sampled, so the sampling interpolates a band-limited image; ``f_t^w = g1(x + w) -
    g0(x)``, ``f_x, f_y`` the 4-point central differences of their mean (as
    :func:`~netsim.builder.units.horn_schunck.derivatives_modified` with two frames).
    Sampling the raw frame instead, bilinearly, blurs it by an amount that changes with
    the fractional part of ``w``, a brightness change of its own: on ``camera_translate``
    by (0.4, 0.3) px that made warped Horn-Schunck worse than plain (endpoint error
    0.23 px against 0.026); smoothed first and cubic, 0.014 px.  ``original``: the 2 x 2
    x 2 stencils on ``f0`` and the sampled ``f1``.

    Examples
    --------
    A ramp 10 x + 2 y moved 3 px to the right: the first-order constraint about 0 is
    exact for a ramp, and so is the warped one about any w (here 2.5 px):

    >>> y, x = np.indices((32, 32), dtype=float)
    >>> f0 = 10 * x + 2 * y
    >>> f1 = 10 * (x - 3) + 2 * y
    >>> fx, fy, ft, ftw = warped_derivatives_of(f0, f1, np.full((32, 32), 2.5),
    ...                                         np.zeros((32, 32)))
    >>> [round(float(a[16, 16]), 3) for a in (fx, fy, ftw, ft)]
    [10.0, 2.0, -5.0, -30.0]
    >>> round(float(-ft[16, 16] / fx[16, 16]), 3)   # u = 3: f_x u + f_t = 0 (v = 0)
    3.0
    """
    f0 = np.asarray(f0, float)
    f1 = np.asarray(f1, float)
    if variant == "original":
        (g,), _ = sample_at(f1[None], wu, wv, order)
        fx, fy, ftw = derivatives_original(f0, g)
    else:
        g0 = ndimage.gaussian_filter(f0, sigma, mode="nearest")
        g1 = ndimage.gaussian_filter(f1, sigma, mode="nearest")
        (g,), _ = sample_at(g1[None], wu, wv, order)
        mid = 0.5 * (g0 + g)
        fx = ndimage.correlate1d(mid, CENTRAL4, axis=1, mode="nearest")
        fy = ndimage.correlate1d(mid, CENTRAL4, axis=0, mode="nearest")
        ftw = g - g0
    return fx, fy, ftw - fx * wu - fy * wv, ftw


@unit_function(
    "warped_derivatives",
    fields=("fx", "fy", "ft", "residual"),
    sites=("frames", "at"),
    site_fields={"frames": ("frame t", "frame t + dt"), "at": ("w_u (columns)", "w_v (rows)")},
    params={
        "variant": Scalar("str", default="modified", choices=("original", "modified"),
                          doc="The derivative stencils, as brightness_derivatives': "
                              "original (2x2x2 first differences) or modified (Gaussian "
                              "presmoothing, 4-point central difference)."),
        "sigma": Scalar("float", default=1.0, exclusive_minimum=0.0,
                        doc="Spatial Gaussian sigma in px (modified variant), applied before "
                            "the sampling."),
        "order": Scalar("int", default=3, minimum=1, maximum=5,
                        doc="Spline order of the sampling of frame t + dt at x + w (3: "
                            "cubic; 1, bilinear, leaves a brightness change of its own)."),
    },
    stateless=True,
    pure=True,
)
def warped_derivatives(ctx):
    """Brightness derivatives (2.9) linearised about the flow ``w`` at the ``at`` site.

    The ``frames`` site reads two frames (t, t + dt), the ``at`` site a displacement
    ``w`` in pixels (``leaky_follow`` of the flow).  Frame t + dt is sampled at
    ``x + w`` (cubic, after the presmoothing), the derivatives of the pair are taken as
    ``brightness_derivatives`` takes them, and ``f_t`` is written for the whole flow:
    ``f_t = f_t^w - f_x w_u - f_y w_v``, so that a Horn-Schunck population reading
    ``(fx, fy, ft)`` at its ``grad`` site relaxes to the flow that satisfies brightness
    constancy to first order about ``w`` instead of about 0 (the standard fix for
    displacements above a pixel; beyond the paper).  ``residual`` is ``|f_t^w|``.  With
    ``w = 0`` the fields are ``brightness_derivatives``' (two frames).

    Example network: ``networks/combined_warped.yaml``.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "w", "retina": [32, 32], "populations": {
    ...     "image": {"kind": "retinotopic", "fields": ["f0", "f1"]},
    ...     "w": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "grad": {"kind": "retinotopic", "fields": ["fx", "fy", "ft", "residual"],
    ...              "unit": {"function": "warped_derivatives"},
    ...              "sites": {"frames": {}, "at": {}}}},
    ...     "links": {"f": {"kind": "one_to_one", "from": "image", "fields": ["f0", "f1"],
    ...                     "to": "grad.frames"},
    ...               "a": {"kind": "one_to_one", "from": "w", "fields": ["u", "v"],
    ...                     "to": "grad.at"}}}))
    >>> y, x = np.indices((32, 32), dtype=float)
    >>> model.populations["image"].state[:] = [4 * x, 4 * (x - 2)]   # 2 px to the right
    >>> model.populations["w"].state[0] = 2.0                        # w = (2, 0)
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> [round(float(sim["grad"].field(f)[16, 16]), 3) for f in ("fx", "ft", "residual")]
    [4.0, -8.0, 0.0]
    """
    frames = ctx.site("frames")
    at = ctx.site("at")
    if frames.shape[0] < 2 or at.shape[0] < 2:
        raise NetsimError(f"warped_derivatives: population '{ctx.pop.name}' needs two frames "
                          f"at its frames site (found {frames.shape[0]}) and (w_u, w_v) at "
                          f"its at site (found {at.shape[0]})",
                          key=f"populations.{ctx.pop.name}.sites")
    p = ctx.params
    fx, fy, ft, ftw = warped_derivatives_of(frames[0], frames[1], at[0], at[1],
                                            p["variant"], p["sigma"], int(p["order"]))
    ctx.out[ctx.index("fx")] = fx
    ctx.out[ctx.index("fy")] = fy
    ctx.out[ctx.index("ft")] = ft
    if "residual" in ctx.pop.index:
        ctx.out[ctx.index("residual")] = np.abs(ftw)


@unit_function(
    "leaky_follow",
    sites=("input",),
    params={
        "rate": Scalar("float", default=0.01, exclusive_minimum=0.0, maximum=1.0,
                       doc="Fraction of the gap to the input closed per step (1: a one-step "
                           "delay)."),
    },
)
def leaky_follow(ctx):
    """``x <- x + rate (input - x)`` per field: a slow copy of the input.

    The population's fields follow the ``input`` site's fields in order.  In
    ``networks/combined_warped.yaml`` it holds the flow ``w`` the derivatives are
    linearised about: a rate well below the relaxation's own speed keeps warping and
    relaxation from chasing each other (measured on one_body, 128 x 128, lambda 3, 300
    steps: rate 0.01 gives the body's median endpoint error 0.28 px, 0.03 gives 0.30 and
    0.1 0.34 with the boundary error tripled; docs/combined.md).

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "l", "retina": [1, 1], "populations": {
    ...     "x": {"kind": "retinotopic", "fields": ["a"]},
    ...     "w": {"kind": "retinotopic", "fields": ["a"],
    ...           "unit": {"function": "leaky_follow", "rate": 0.5}, "sites": {"input": {}}}},
    ...     "links": {"i": {"kind": "one_to_one", "from": "x", "to": "w.input"}}}))
    >>> model.populations["x"].state[:] = 8.0
    >>> sim = Simulator(model)
    >>> [(sim.step(), float(sim["w"].field("a")[0, 0]))[1] for _ in range(3)]
    [4.0, 6.0, 7.0]
    """
    x = ctx.site("input")
    n = min(x.shape[0], ctx.out.shape[0])
    r = float(ctx.params["rate"])
    ctx.out[:n] = ctx.prev[:n] + r * (x[:n] - ctx.prev[:n])
    ctx.out[n:] = ctx.prev[n:]


@unit_function(
    "brightness_residual",
    fields=("residual", "output"),
    sites=("grad", "flow"),
    site_fields={"grad": ("fx", "fy", "ft"), "flow": ("u", "v")},
    params={
        "threshold": Scalar("float", default=1.0, minimum=0.0,
                            doc="output = 1 where the residual is at most this (brightness "
                                "levels per frame, on the frames' scale)."),
    },
    stateless=True,
    pure=True,
)
def brightness_residual(ctx):
    """Record confidence from brightness constancy (2.9): ``residual = |f_x u + f_y v +
    f_t|`` of the flow at the ``flow`` site with the derivatives at the ``grad`` site
    (``warped_derivatives``' linearised ones, or ``brightness_derivatives``'), and
    ``output`` 1 where it is at most ``threshold``, else 0: where the flow does not
    explain the brightness change (occlusion, the fringe a smoothing carried across a
    boundary, a flow not yet relaxed) the record is not trusted.

    Examples
    --------
    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "r", "retina": [1, 2], "populations": {
    ...     "g": {"kind": "retinotopic", "fields": ["fx", "fy", "ft"]},
    ...     "f": {"kind": "retinotopic", "fields": ["u", "v"]},
    ...     "ok": {"kind": "retinotopic", "fields": ["residual", "output"],
    ...            "unit": {"function": "brightness_residual", "threshold": 1.0},
    ...            "sites": {"grad": {}, "flow": {}}}},
    ...     "links": {"a": {"kind": "one_to_one", "from": "g", "to": "ok.grad",
    ...                     "fields": ["fx", "fy", "ft"]},
    ...               "b": {"kind": "one_to_one", "from": "f", "to": "ok.flow",
    ...                     "fields": ["u", "v"]}}}))
    >>> model.populations["g"].state[:, 0] = [[10.0, 10.0], [0.0, 0.0], [-20.0, -25.0]]
    >>> model.populations["f"].state[0] = 2.0   # u = 2: explains f_t = -20, not -25
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> sim["ok"].field("residual").tolist(), sim["ok"].field("output").tolist()
    ([[0.0, 5.0]], [[1.0, 0.0]])
    """
    g = ctx.site("grad")
    f = ctx.site("flow")
    r = np.abs(g[0] * f[0] + g[1] * f[1] + g[2])
    ctx.out[ctx.index("residual")] = r
    ctx.out[ctx.index("output")] = r <= ctx.params["threshold"]
