"""Horn-Schunck optic flow as two populations: brightness derivatives and flow records.

Equations (2.9)-(2.17) of Ballard & Kimball, after Horn & Schunck (1981).
"""

from __future__ import annotations

import numpy as np
import scipy.ndimage as ndi

from netsim.registry import unit_function
from netsim.spec.schema import Scalar

#: Barron et al.'s 4-point central difference as a correlation kernel:
#: f'(x) ~ (f(x-2) - 8 f(x-1) + 8 f(x+1) - f(x+2)) / 12.  (Their text writes the
#: convolution form (-1, 8, 0, -8, 1)/12; correlating with that would flip the sign.)
CENTRAL4 = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0


def derivatives_original(e0: np.ndarray, e1: np.ndarray) -> tuple[np.ndarray, ...]:
    """Horn & Schunck's estimates of E_x, E_y, E_t: averages of four first differences
    over the 2x2x2 cube of two frames (their eq. 9), at the cube centre.

    The last row and column are edge-replicated.  ``e0``, ``e1``: (H, W); rows are y.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.arange(4.0)[None, :].repeat(3, 0)
    >>> fx, fy, ft = derivatives_original(x, x + 1)
    >>> float(fx[0, 0]), float(fy[0, 0]), float(ft[0, 0])
    (1.0, 0.0, 1.0)
    """
    a = np.pad(e0, ((0, 1), (0, 1)), mode="edge")
    b = np.pad(e1, ((0, 1), (0, 1)), mode="edge")
    # c[r][c] names the corner (row offset r, column offset c) of each frame.
    a00, a01, a10, a11 = a[:-1, :-1], a[:-1, 1:], a[1:, :-1], a[1:, 1:]
    b00, b01, b10, b11 = b[:-1, :-1], b[:-1, 1:], b[1:, :-1], b[1:, 1:]
    fx = 0.25 * ((a01 - a00) + (a11 - a10) + (b01 - b00) + (b11 - b10))
    fy = 0.25 * ((a10 - a00) + (a11 - a01) + (b10 - b00) + (b11 - b01))
    ft = 0.25 * ((b00 - a00) + (b10 - a10) + (b01 - a01) + (b11 - a11))
    return fx, fy, ft


def derivatives_modified(frames: np.ndarray, sigma: float, sigma_t: float
                         ) -> tuple[np.ndarray, ...]:
    """Barron et al.'s "modified" Horn-Schunck derivatives: Gaussian presmoothing and the
    4-point central difference (:data:`CENTRAL4`).

    ``frames`` is a window (n, H, W).  With n >= 5 the window is smoothed in space
    (``sigma``) and time (``sigma_t``) and all three derivatives are taken at the centre
    frame c = (n - 1) // 2.  With n < 5 there are too few frames for a temporal 5-tap
    kernel: each frame is smoothed in space, f_t = g[c+1] - g[c] and f_x, f_y are the
    central differences of (g[c] + g[c+1]) / 2 (the estimate sits at t + 1/2, as in the
    original variant).  Borders use ``mode='nearest'``.

    Examples
    --------
    The ramp E = 2 x + 3 y, one brightness level darker in the second frame: away from
    the borders smoothing leaves it a ramp and the 4-point difference is exact:

    >>> y, x = np.indices((16, 16), dtype=float)
    >>> e0 = 2 * x + 3 * y
    >>> fx, fy, ft = derivatives_modified(np.stack([e0, e0 - 1]), sigma=1.0, sigma_t=1.0)
    >>> float(fx[8, 8]), float(fy[8, 8]), float(ft[8, 8])
    (2.0, 3.0, -1.0)
    >>> round(float(fx[8, 0]), 2)  # at the border 'nearest' flattens the ramp
    0.66
    """
    n = frames.shape[0]
    c = (n - 1) // 2
    if n >= 5:
        g = ndi.gaussian_filter(frames, (sigma_t, sigma, sigma), mode="nearest")
        mid = g[c]
        ft = ndi.correlate1d(g, CENTRAL4, axis=0, mode="nearest")[c]
    else:
        g = ndi.gaussian_filter(frames[c:c + 2], (0, sigma, sigma), mode="nearest")
        mid = 0.5 * (g[0] + g[1])
        ft = g[1] - g[0]
    fx = ndi.correlate1d(mid, CENTRAL4, axis=1, mode="nearest")
    fy = ndi.correlate1d(mid, CENTRAL4, axis=0, mode="nearest")
    return fx, fy, ft


@unit_function(
    "brightness_derivatives",
    fields=("fx", "fy", "ft"),
    sites=("frames",),
    params={
        "variant": Scalar("str", default="original", choices=("original", "modified"),
                          doc="original: Horn & Schunck's 2x2x2 first differences; "
                              "modified: Barron et al.'s Gaussian presmoothing and 4-point "
                              "central difference."),
        "sigma": Scalar("float", default=1.5, exclusive_minimum=0.0,
                        doc="Spatial Gaussian sigma in px (modified variant)."),
        "sigma_t": Scalar("float", default=1.5, exclusive_minimum=0.0,
                          doc="Temporal Gaussian sigma in frames (modified, window >= 5)."),
    },
    stateless=True,
    pure=True,
)
def brightness_derivatives(ctx):
    """Units holding E_x, E_y, E_t of (2.9) at each retinal position.

    The ``frames`` site carries a window of frames (one field per frame, oldest first);
    a window of n gives derivatives at frame (n - 1) // 2 (between it and the next for
    the original variant).

    Example (YAML): ``unit: {function: brightness_derivatives, variant: modified}``

    Examples
    --------
    Two frames of the ramp E = 2 x + 3 y, the second one level darker: E_x = 2, E_y = 3,
    E_t = -1, except E_x = 0 in the edge-replicated last column:

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.network import network_from_data
    >>> model = build(network_from_data({"name": "d", "retina": [3, 4], "populations": {
    ...     "image": {"kind": "retinotopic", "fields": ["f0", "f1"]},
    ...     "grad": {"kind": "retinotopic", "fields": ["fx", "fy", "ft"], "sites": {
    ...         "frames": {"function": "sum"}}, "unit": {"function": "brightness_derivatives"}}},
    ...     "links": {"in": {"kind": "one_to_one", "from": "image", "fields": ["f0", "f1"],
    ...                      "to": "grad.frames"}}}))
    >>> y, x = np.indices((3, 4), dtype=float)
    >>> model.populations["image"].state[:] = [2 * x + 3 * y, 2 * x + 3 * y - 1]
    >>> sim = Simulator(model)
    >>> sim.step()
    >>> [float(sim["grad"].field(f)[1, 1]) for f in ("fx", "fy", "ft")]
    [2.0, 3.0, -1.0]
    >>> sim["grad"].field("fx")[1].tolist()
    [2.0, 2.0, 2.0, 0.0]
    """
    frames = ctx.site("frames")
    if frames.shape[0] < 2:
        from netsim.errors import NetsimError  # a network mistake: one line, exit 2

        raise NetsimError(f"brightness_derivatives needs a window of at least two frames; "
                          f"found {frames.shape[0]}",
                          key=f"populations.{ctx.pop.name}.sites.frames")
    p = ctx.params
    if p["variant"] == "original":
        c = (frames.shape[0] - 1) // 2
        fx, fy, ft = derivatives_original(frames[c], frames[c + 1])
    else:
        fx, fy, ft = derivatives_modified(frames, p["sigma"], p["sigma_t"])
    ctx.out[ctx.index("fx")] = fx
    ctx.out[ctx.index("fy")] = fy
    ctx.out[ctx.index("ft")] = ft


@unit_function(
    "horn_schunck",
    fields=("u", "v"),
    sites=("avg", "grad"),
    site_fields={"avg": ("u", "v"), "grad": ("fx", "fy", "ft")},
    params={
        "lambda": Scalar("float", exclusive_minimum=0.0, default=10.0,
                         doc="Smoothness weight lambda of (2.13); D = lambda^2 + f_x^2 + "
                             "f_y^2. Barron et al. call it alpha and use 0.5 on 0..255 "
                             "images."),
    },
    stateless=True,
    pure=True,
)
def horn_schunck(ctx):
    """Flow records relaxing by (2.16)-(2.17), a synchronous (Jacobi) update:

    u <- u_ave - f_x P / D,  v <- v_ave - f_y P / D,
    P = f_x u_ave + f_y v_ave + f_t,  D = lambda^2 + f_x^2 + f_y^2.

    ``avg`` is the stencil site holding (u_ave, v_ave); ``grad`` holds (f_x, f_y, f_t).
    f_x / D and f_y / D are cached until the derivative units change.

    Example (YAML): ``unit: {function: horn_schunck, lambda: 0.5}``

    Examples
    --------
    ``networks/horn_schunck.yaml`` (lambda = 10) on the ramp E = 10 x moving right by one
    pixel: f_x = 10, f_y = 0, f_t = -10.  The first relaxation from u = 0 gives
    u = f_x^2 / (lambda^2 + f_x^2) = 0.5, the next (u_ave = 0.5) 0.75, away from the
    last column (where the edge-replicated f_x is 0):

    >>> from netsim.builder.builder import build
    >>> from netsim.simulate.simulator import Simulator
    >>> from netsim.spec.config import load_network
    >>> model = build(load_network("networks/horn_schunck.yaml"), retina=(4, 6))
    >>> x = 10.0 * np.indices((4, 6))[1]
    >>> model.populations["image"].state[:] = [x, x - 10.0]
    >>> sim = Simulator(model)
    >>> sim.step(2)  # one step for the derivative units, one relaxation
    >>> float(sim["flow"].field("u")[1, 2]), float(sim["flow"].field("v")[1, 2])
    (0.5, 0.0)
    >>> sim.step()
    >>> float(sim["flow"].field("u")[1, 2])
    0.75
    """
    cache = ctx.cache
    if "cx" not in cache or ctx.site_changed("grad"):
        fx, fy, ft = (np.array(a) for a in ctx.site("grad"))
        d = ctx.params["lambda"] ** 2 + fx * fx + fy * fy
        cache.update(fx=fx, fy=fy, ft=ft, cx=fx / d, cy=fy / d)
    fx, fy, ft, cx, cy = (cache[k] for k in ("fx", "fy", "ft", "cx", "cy"))
    fused = _fused(ctx)
    if fused is not None:  # the same numbers in one pass (netsim.kernels.relax)
        run, link, args = fused
        run(link.source.state, *args[:2], fx, fy, ft, cx, cy, *args[2:],
            ctx.out[ctx.index("u")], ctx.out[ctx.index("v")])
        return
    avg = ctx.site("avg")
    ua, va = avg[0], avg[1]
    u, v = ctx.out[ctx.index("u")], ctx.out[ctx.index("v")]
    # ``out`` is read by no one during the step, so u and v double as the temporaries:
    # one array fewer to stream through the cache than with a separate scratch buffer.
    p = ctx.scratch("P")
    np.multiply(fx, ua, out=p)
    np.multiply(fy, va, out=v)
    p += v
    p += ft
    np.multiply(cx, p, out=u)
    np.subtract(ua, u, out=u)
    np.multiply(cy, p, out=v)
    np.subtract(va, v, out=v)


def _fused(ctx):
    """(kernel, stencil family, its constant arguments) when the fused relaxation kernel
    applies: numba kernels, one unmasked 3 x 3 stencil family on two fields at a ``mean``
    avg site; else None (the numpy path)."""
    pop = ctx.pop
    if getattr(pop, "kernels", "numpy") != "numba":
        return None
    site = pop.sites["avg"]
    if site.function != "mean" or len(site.links) != 1:
        return None
    link = site.links[0]
    flat = getattr(link, "_flat", None)
    if flat is None or getattr(link, "masked", True) or link.source.shape != pop.shape:
        return None
    key = ("fused", id(link), id(link._scaled_inv_den))  # new bits: a new array
    got = ctx.cache.get(key, False)
    if got is not False:
        return got
    rows = link._rows
    idx = list(range(rows.start, rows.stop)) if isinstance(rows, slice) else list(rows)
    from netsim.kernels import relax

    for k in [k for k in ctx.cache if isinstance(k, tuple) and k[0] == "fused"]:
        del ctx.cache[k]  # an older enabled-bit state's entry
    if not relax.fusable(flat.plan, len(idx)) or link.source.dtype != pop.dtype:
        ctx.cache[key] = None
        return None
    from netsim.kernels import threads

    sid = np.ascontiguousarray(link._scaled_inv_den)
    H, W = pop.shape
    s_in = sid[1, 1] if H > 2 and W > 2 else sid.dtype.type(0)
    parallel = pop.size >= relax.PARALLEL_MIN and threads() > 1
    got = ctx.cache[key] = (relax.kernel(flat.plan, parallel), link,
                            (idx[0], idx[1], sid, s_in, relax.ratios(flat.plan, pop.dtype)))
    return got
