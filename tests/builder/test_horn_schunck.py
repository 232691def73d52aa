"""The network's Horn-Schunck against an independent plain-numpy Horn-Schunck.

Ballard & Kimball (2.9)-(2.17): P = f_x u_ave + f_y v_ave + f_t, D = lambda^2 + f_x^2 +
f_y^2, u <- u_ave - f_x P / D, v <- v_ave - f_y P / D, a Jacobi (synchronous) update.

The reference below is written from the equations and from the documented stencils, not
from netsim's functions: derivatives by ``scipy.ndimage.correlate`` with kernels written
out here, the 1/6 (edge), 1/12 (diagonal) neighbour average by correlating ``u`` and a
ones-array with ``mode='constant'`` (the network's border rule, documented in
``netsim/builder/links/stencil.py``: a ``mean`` site averages over the links that exist, so
at the image edge the weights renormalise over the neighbours present).

Pipeline (checked in :func:`test_pipeline_offset_is_one_step`): in step 1 the derivative
units compute f_x, f_y, f_t from the frames while the flow units still read the previous
(all-zero) derivatives, so their update leaves u = v = 0.  Step 2 is the first real
iteration.  Hence the network after ``1 + n`` steps equals the reference after ``n``
iterations.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.ndimage as ndi
from conftest import ROOT

import netsim

# ------------------------------------------------------------------ the reference

#: Horn & Schunck's neighbour average: 1/6 on the four edge neighbours, 1/12 on the
#: diagonals, nothing at the centre (Horn & Schunck 1981, Fig. 7).
AVERAGE = np.array([[1.0, 2.0, 1.0], [2.0, 0.0, 2.0], [1.0, 2.0, 1.0]]) / 12.0


def ref_derivatives_original(e0: np.ndarray, e1: np.ndarray):
    """Horn & Schunck's eq. (9): averages of four first differences over the 2x2x2 cube
    {r, r+1} x {c, c+1} x {t, t+1}; the last row/column repeat the edge pixel.

    A 2x2 correlation kernel with ``origin=-1`` covers rows r, r+1 and columns c, c+1.
    """
    dx = np.array([[-1.0, 1.0], [-1.0, 1.0]]) / 4.0  # columns c -> c+1, both rows
    dy = dx.T  # rows r -> r+1, both columns
    box = np.full((2, 2), 0.25)

    def corr(img, k):
        return ndi.correlate(img, k, mode="nearest", origin=-1)

    fx = corr(e0, dx) + corr(e1, dx)
    fy = corr(e0, dy) + corr(e1, dy)
    ft = corr(e1 - e0, box)
    return fx, fy, ft


def _central4(img: np.ndarray, axis: int) -> np.ndarray:
    """f'(x) ~ (f(x-2) - 8 f(x-1) + 8 f(x+1) - f(x+2)) / 12 as a correlation."""
    k = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / 12.0
    shape = [1] * img.ndim
    shape[axis] = 5
    return ndi.correlate(img, k.reshape(shape), mode="nearest")


def ref_derivatives_modified(frames: np.ndarray, sigma: float, sigma_t: float):
    """Barron et al.'s modified variant: Gaussian presmoothing, then the 4-point central
    difference.  Two frames: spatial smoothing of each, f_t = g1 - g0 and the spatial
    derivatives of their mean (estimate at t + 1/2).  Five or more: smooth in space and
    time and differentiate all three ways at the centre frame."""
    n = frames.shape[0]
    c = (n - 1) // 2
    if n >= 5:
        g = ndi.gaussian_filter(frames, (sigma_t, sigma, sigma), mode="nearest")
        mid = g[c]
        ft = _central4(g, 0)[c]
    else:
        g0 = ndi.gaussian_filter(frames[c], sigma, mode="nearest")
        g1 = ndi.gaussian_filter(frames[c + 1], sigma, mode="nearest")
        mid = 0.5 * (g0 + g1)
        ft = g1 - g0
    return _central4(mid, 1), _central4(mid, 0), ft


def ref_horn_schunck(fx, fy, ft, lam: float, iterations: int, renormalise: bool = True):
    """Jacobi iteration of (2.16)-(2.17) from u = v = 0.

    ``renormalise=False`` is the plain zero-padded average (a *wrong* border rule, used
    to show that the comparison can tell the difference)."""
    u = np.zeros_like(fx)
    v = np.zeros_like(fx)
    norm = ndi.correlate(np.ones_like(fx), AVERAGE, mode="constant", cval=0.0)
    if not renormalise:
        norm = np.ones_like(fx)
    d = lam**2 + fx**2 + fy**2
    for _ in range(iterations):
        ua = ndi.correlate(u, AVERAGE, mode="constant", cval=0.0) / norm
        va = ndi.correlate(v, AVERAGE, mode="constant", cval=0.0) / norm
        p = fx * ua + fy * va + ft
        u = ua - fx * p / d
        v = va - fy * p / d
    return u, v


def _reference_derivatives(sim):
    params = dict(sim.model.populations["gradient"].params)
    lam = sim.model.populations["flow"].params["lambda"]
    fields = sim.inputs.fields
    frames = sim.stimulus.frames[sim.frame:sim.frame + len(fields)].astype(np.float64)
    if params["variant"] == "original":
        c = (len(fields) - 1) // 2
        d = ref_derivatives_original(frames[c], frames[c + 1])
    else:
        d = ref_derivatives_modified(frames, params["sigma"], params["sigma_t"])
    return d, lam


def _flow(sim):
    return sim["flow"].field("u"), sim["flow"].field("v")


# ------------------------------------------------------------------ agreement

CAMERA = str(ROOT / "configs/hs_camera_translate.yaml")
SINUSOID = str(ROOT / "configs/hs_sinusoid1.yaml")
FIVE_FRAMES = [
    "stimulus.n_frames=5",
    "input.fields=[f0, f1, f2, f3, f4]",
    "populations.image.fields=[f0, f1, f2, f3, f4]",
    "links.frames_in.fields=[f0, f1, f2, f3, f4]",
]

CASES = {
    "sinusoid1-original": (SINUSOID, ["populations.gradient.unit.variant=original"], 100),
    "sinusoid1-modified": (SINUSOID, ["populations.gradient.unit.variant=modified"], 100),
    "sinusoid1-original-lambda10": (
        SINUSOID, ["populations.gradient.unit.variant=original",
                   "populations.flow.unit.lambda=10"], 60),
    "camera-original": (CAMERA, ["populations.gradient.unit.variant=original",
                                 "stimulus.size=128"], 100),
    "camera-modified": (CAMERA, ["populations.gradient.unit.variant=modified",
                                 "stimulus.size=128"], 100),
    "camera-modified-5-frames": (
        CAMERA, ["populations.gradient.unit.variant=modified", "stimulus.size=96",
                 "populations.gradient.unit.sigma_t=1.0", *FIVE_FRAMES], 50),
}


@pytest.mark.parametrize("case", list(CASES))
def test_network_equals_reference(case):
    config, overrides, n = CASES[case]
    sim = netsim.load(config, overrides)
    assert sim.model.spec.dtype == "float64"
    sim.step(1 + n)
    d, lam = _reference_derivatives(sim)
    u_ref, v_ref = ref_horn_schunck(*d, lam, n)
    u, v = _flow(sim)
    assert u.dtype == np.float64
    err = max(np.abs(u - u_ref).max(), np.abs(v - v_ref).max())
    assert err <= 1e-5, f"{case}: max abs difference {err:.3g}"
    # The comparison has teeth: the flow is far from zero, the iterations matter, and a
    # zero-padded (not renormalised) border would be told apart.
    assert np.abs(u_ref).max() > 0.1
    u_one, _ = ref_horn_schunck(*d, lam, 1)
    assert np.abs(u_one - u_ref).max() > 1e-2
    u_pad, _ = ref_horn_schunck(*d, lam, n, renormalise=False)
    assert np.abs(u_pad - u).max() > 1e-3


def _derivs(sim):
    g = sim["gradient"]
    return g.field("fx"), g.field("fy"), g.field("ft")


@pytest.mark.parametrize("variant", ["original", "modified"])
def test_derivative_units_equal_reference(variant):
    sim = netsim.load(CAMERA, [f"populations.gradient.unit.variant={variant}",
                               "stimulus.size=64"])
    sim.step(1)
    frames = sim.stimulus.frames
    if variant == "original":
        ref = ref_derivatives_original(frames[0], frames[1])
    else:
        p = sim.model.populations["gradient"].params
        ref = ref_derivatives_modified(frames[:2], p["sigma"], p["sigma_t"])
    for got, want in zip(_derivs(sim), ref):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


def test_pipeline_offset_is_one_step():
    """After 1 step the flow is still zero; after 1 + n it is the n-th iterate, not the
    (n+1)-th nor the (n-1)-th."""
    sim = netsim.load(SINUSOID)
    sim.step(1)
    u, v = _flow(sim)
    assert not u.any() and not v.any()
    n = 5
    sim.step(n)
    d = _derivs(sim)
    lam = sim.model.populations["flow"].params["lambda"]
    u, _ = _flow(sim)
    errs = {k: np.abs(u - ref_horn_schunck(*d, lam, k)[0]).max() for k in (n - 1, n, n + 1)}
    assert errs[n] <= 1e-12
    assert errs[n - 1] > 1e-3 and errs[n + 1] > 1e-3


def test_border_rule_renormalises_at_the_edge():
    """One iteration from a uniform flow field must keep it uniform everywhere, corners
    included: only a renormalised average (the mean over existing neighbours) does."""
    sim = netsim.load(SINUSOID, ["stimulus.shape=[12, 9]"])
    sim.step(1)
    flow = sim.model.populations["flow"]
    flow.state[flow.index["u"]] = 2.0
    flow.state[flow.index["v"]] = -1.0
    flow.cache.clear()
    avg = flow.sites["avg"].evaluate()
    np.testing.assert_allclose(avg[0], 2.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(avg[1], -1.0, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ signs and axes


def _interior(a, border=8):
    return a[border:-border, border:-border]


@pytest.mark.parametrize("variant", ["original", "modified"])
def test_subpixel_translation_sign_and_axes(variant):
    """Camera texture translating by (u, v) = (0.4, -0.3) px/frame: the recovered flow has
    the right sign on each axis and u, v are not swapped (a convolve-for-correlate flip or
    a row/column mix-up fails here)."""
    sim = netsim.load(CAMERA, [f"populations.gradient.unit.variant={variant}",
                               "stimulus.size=128", "stimulus.shift=[0.4, -0.3]"])
    sim.step(101)
    u, v = (_interior(a) for a in _flow(sim))
    mu, mv = float(np.median(u)), float(np.median(v))
    assert 0.2 < mu < 0.6, mu
    assert -0.45 < mv < -0.15, mv
    # Most pixels agree in sign with the truth.
    assert (u > 0).mean() > 0.8 and (v < 0).mean() > 0.8


def test_flipped_derivatives_would_be_caught():
    """The sign check above has teeth: derivatives from ``ndi.convolve`` (a flipped
    kernel) instead of ``correlate`` give a flow of the wrong sign."""
    sim = netsim.load(CAMERA, ["populations.gradient.unit.variant=original",
                               "stimulus.size=128", "stimulus.shift=[0.4, -0.3]"])
    f = sim.stimulus.frames
    dx = np.array([[-1.0, 1.0], [-1.0, 1.0]]) / 4.0

    def conv(img, k):
        return ndi.convolve(img, k, mode="nearest", origin=-1)

    fx = conv(f[0], dx) + conv(f[1], dx)
    fy = conv(f[0], dx.T) + conv(f[1], dx.T)
    ft = ndi.correlate(f[1] - f[0], np.full((2, 2), 0.25), mode="nearest", origin=-1)
    u, v = (_interior(a) for a in ref_horn_schunck(fx, fy, ft, 0.5, 100))
    assert np.median(u) < 0 and np.median(v) > 0
