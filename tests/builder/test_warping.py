"""Horn-Schunck linearised about a following copy of its flow (netsim/builder/units/warping.py,
networks/combined_warped.yaml): the warp is exact where it should be, and it lowers the
endpoint error of motions above a pixel, sub-pixel and non-uniform (not an integer shift,
which the 2x2x2 stencils solve exactly and so proves nothing), and does not raise it below
a pixel (the frames are presmoothed before the sampling; sampling the raw frame
bilinearly made it worse there)."""

from __future__ import annotations

import numpy as np
import pytest

from netsim.builder.builder import build
from netsim.builder.units.warping import warped_derivatives_of
from netsim.simulate.simulator import Simulator
from netsim.spec.network import network_from_data
from netsim.stimuli.texture import camera_rotate, camera_translate

STENCIL = {"kind": "stencil", "from": "flow", "fields": ["u", "v"], "to": "flow.avg",
           "offsets": [[-1, 0], [1, 0], [0, -1], [0, 1], [-1, -1], [-1, 1], [1, -1], [1, 1]],
           "weights": [1 / 6] * 4 + [1 / 12] * 4}


def _network(shape, warp: bool, lam: float = 3.0, rate: float = 0.01):
    grad = ({"function": "warped_derivatives", "sigma": 1.0} if warp else
            {"function": "brightness_derivatives", "variant": "modified", "sigma": 1.0})
    pops = {
        "image": {"kind": "retinotopic", "fields": ["f0", "f1"]},
        "gradient": {"kind": "retinotopic",
                     "fields": ["fx", "fy", "ft"] + (["residual"] if warp else []),
                     "unit": grad, "sites": {"frames": {}, **({"at": {}} if warp else {})}},
        "flow": {"kind": "retinotopic", "fields": ["u", "v"],
                 "unit": {"function": "horn_schunck", "lambda": lam},
                 "sites": {"avg": {"function": "mean"}, "grad": {}}},
    }
    links = {"frames": {"kind": "one_to_one", "from": "image", "fields": ["f0", "f1"],
                        "to": "gradient.frames"},
             "grad": {"kind": "one_to_one", "from": "gradient", "fields": ["fx", "fy", "ft"],
                      "to": "flow.grad"},
             "avg": STENCIL}
    if warp:
        pops["w"] = {"kind": "retinotopic", "fields": ["u", "v"],
                     "unit": {"function": "leaky_follow", "rate": rate}, "sites": {"input": {}}}
        links["w_in"] = {"kind": "one_to_one", "from": "flow", "fields": ["u", "v"],
                         "to": "w.input"}
        links["warp"] = {"kind": "one_to_one", "from": "w", "fields": ["u", "v"],
                         "to": "gradient.at"}
    return build(network_from_data({"name": "hsw", "retina": list(shape),
                                    "populations": pops, "links": links}))


def _epe(seq, warp: bool, steps: int = 300, border: int = 8) -> float:
    model = _network(seq.frames.shape[1:], warp)
    model.populations["image"].state[:] = seq.frames[:2]
    sim = Simulator(model)
    sim.step(steps)
    u, v = sim["flow"].field("u"), sim["flow"].field("v")
    e = np.hypot(u - seq.flow[0, ..., 0], v - seq.flow[0, ..., 1])
    return float(e[border:-border, border:-border].mean())


def test_warping_by_the_true_displacement_leaves_no_brightness_change():
    seq = camera_translate((1.7, -0.6), size=48)
    wu, wv = seq.flow[0, ..., 0], seq.flow[0, ..., 1]
    fx, fy, ft, ftw = warped_derivatives_of(seq.frames[0], seq.frames[1], wu, wv)
    inner = (slice(8, -8), slice(8, -8))
    grad = np.hypot(fx, fy)[inner]
    # about 0 the brightness change is large; about the true flow it is what the bilinear
    # warp of a texture leaves (a few % of |grad f| px)
    _, _, ft0, _ = warped_derivatives_of(seq.frames[0], seq.frames[1], 0 * wu, 0 * wv)
    assert np.median(np.abs(ftw[inner])) < 0.1 * np.median(np.abs(ft0[inner]))
    # the linearised constraint holds for the true flow: f_x u + f_y v + f_t = f_t^w
    np.testing.assert_allclose((fx * wu + fy * wv + ft)[inner], ftw[inner], atol=1e-9)
    assert np.median(np.abs(ftw[inner]) / np.maximum(grad, 1e-9)) < 0.1


# measured (300 steps, lambda 3, rate 0.01, 48 x 48, 8 px border left out): plain / warped
# endpoint error 0.496 / 0.028 px (translation 1.8, -1.3 px), 0.218 / 0.026 (rotation 6 deg
# about the centre, up to 2.3 px), 0.026 / 0.013 (sub-pixel translation 0.4, 0.3 px)
@pytest.mark.slow
@pytest.mark.parametrize("make, factor", [
    (lambda: camera_translate((1.8, -1.3), size=48), 0.15),
    (lambda: camera_rotate(6.0, size=48), 0.3),
    (lambda: camera_translate((0.4, 0.3), size=48), 0.8)],
    ids=["translate 1.8,-1.3 px", "rotate 6 deg", "translate 0.4,0.3 px"])
def test_warping_lowers_the_endpoint_error(make, factor):
    seq = make()
    plain, warped = _epe(seq, False), _epe(seq, True)
    assert warped <= factor * plain, (plain, warped)
