"""Flow error measures against hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from netsim.analysis import (
    angular_error,
    endpoint_error,
    flow_metrics,
    gradient_mask,
    interior_mask,
)
from netsim.errors import NetsimError


@pytest.mark.parametrize(
    ("a", "b", "degrees"),
    [
        ((1.0, 0.0), (0.0, 1.0), 60.0),  # cos = 1 / (sqrt2 sqrt2)
        ((0.0, 0.0), (1.0, 0.0), 45.0),  # cos = 1 / sqrt2
        ((1.0, 0.0), (-1.0, 0.0), 90.0),  # cos = 0
        ((0.0, 0.0), (0.0, 0.0), 0.0),
        ((2.0, -1.0), (2.0, -1.0), 0.0),
        ((100.0, 0.0), (0.0, 100.0), math.degrees(math.acos(1 / 10001))),
        ((1.0, 1.0), (0.0, 0.0), math.degrees(math.acos(1 / math.sqrt(3)))),
    ],
)
def test_angular_error_hand_cases(a, b, degrees):
    got = angular_error(np.array(a), np.array(b))
    assert float(got) == pytest.approx(degrees, abs=1e-6)


def test_identical_flows_give_zero_without_nan():
    rng = np.random.default_rng(1)
    flow = rng.normal(scale=50.0, size=(64, 64, 2))
    err = angular_error(flow, flow.copy())
    assert np.isfinite(err).all() and err.max() < 1e-5  # clamp keeps arccos defined
    assert endpoint_error(flow, flow).max() == 0.0


finite_flows = arrays(
    np.float64, (4, 5, 2), elements=st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
)


@settings(max_examples=50, deadline=None)
@given(finite_flows, finite_flows)
def test_angular_error_symmetric_and_bounded(a, b):
    forward = angular_error(a, b)
    np.testing.assert_allclose(forward, angular_error(b, a), atol=1e-12)
    assert forward.shape == (4, 5)
    assert np.all((forward >= 0) & (forward < 180))


def test_inputs_not_modified_and_shape_mismatch():
    a = np.ones((3, 3, 2))
    b = np.zeros((3, 3, 2))
    angular_error(a, b)
    assert (a == 1).all() and (b == 0).all()
    with pytest.raises(NetsimError):
        angular_error(np.ones((3, 3, 2)), np.ones((3, 4, 2)))
    with pytest.raises(NetsimError):
        endpoint_error(np.ones((3, 3, 3)), np.ones((3, 3, 3)))


def test_endpoint_error():
    got = endpoint_error(np.array([[3.0, 0.0], [1.0, 1.0]]), np.array([[0.0, 4.0], [1.0, 1.0]]))
    np.testing.assert_allclose(got, [5.0, 0.0])


def test_interior_mask():
    mask = interior_mask((10, 12), 2)
    assert mask.sum() == 6 * 8
    assert mask[2:8, 2:10].all() and not mask[1].any() and not mask[:, 10].any()
    assert interior_mask((3, 3), 0).all()
    for bad in (-1, 5, 1.5):
        with pytest.raises(NetsimError) as info:
            interior_mask((10, 10), bad)
        assert info.value.key == "border"


def test_flow_metrics_hand_computed():
    true = np.zeros((5, 5, 2))
    flow = np.zeros((5, 5, 2))
    flow[0, :, :] = 50.0  # border row: must be ignored
    flow[1, 1:4, 0] = 1.0  # 3 of the 9 interior pixels at 45 deg, endpoint error 1
    m = flow_metrics(flow, true, border=1)
    # angles: three 45s and six 0s -> mean 15, population std sqrt((3*30^2 + 6*15^2)/9)
    assert m["aae_deg"] == pytest.approx(15.0)
    assert m["aae_std_deg"] == pytest.approx(math.sqrt(450.0))
    assert m["epe"] == pytest.approx(3 / 9)
    assert m["density"] == 1.0 and m["n_pixels"] == 9

    mask = np.zeros((5, 5), dtype=bool)
    mask[1, :] = True  # interior part: the three 45-degree pixels
    mask[0, :] = True  # border: excluded regardless of the mask
    m = flow_metrics(flow, true, border=1, mask=mask)
    assert m["aae_deg"] == pytest.approx(45.0) and m["aae_std_deg"] == pytest.approx(0.0)
    assert m["n_pixels"] == 3 and m["density"] == pytest.approx(3 / 9)

    flow[2, 2] = np.nan  # no estimate: not counted, lowers density
    m = flow_metrics(flow, true, border=1)
    assert m["n_pixels"] == 8 and m["density"] == pytest.approx(8 / 9)
    assert m["aae_deg"] == pytest.approx(3 * 45.0 / 8)


def test_flow_metrics_empty_and_bad_mask():
    flow = np.zeros((6, 6, 2))
    m = flow_metrics(flow, flow, border=1, mask=np.zeros((6, 6), dtype=bool))
    assert m["n_pixels"] == 0 and m["density"] == 0.0 and math.isnan(m["aae_deg"])
    with pytest.raises(NetsimError) as info:
        flow_metrics(flow, flow, border=1, mask=np.ones((5, 6), dtype=bool))
    assert info.value.key == "mask"


def test_gradient_mask_threshold_on_ramp():
    y, x = np.mgrid[0:8, 0:9].astype(float)
    ramp = 4.0 * x + 3.0 * y  # |grad I| = 5 exactly
    assert gradient_mask(ramp, 5.0).all()
    assert not gradient_mask(ramp, 5.01).any()
    five = gradient_mask(ramp, 5.0, stencil="five_point")
    assert five[2:-2, 2:-2].all()  # exact on linear images away from the edges
    assert not gradient_mask(ramp, 5.01, stencil="five_point")[2:-2, 2:-2].any()


def test_gradient_mask_step_and_errors():
    step = np.zeros((5, 10))
    step[:, 5:] = 100.0
    mask = gradient_mask(step, 5.0)
    # np.gradient: (I[x+1] - I[x-1]) / 2 = 50 at columns 4 and 5 only.
    assert mask.all(axis=0).tolist() == [c in (4, 5) for c in range(10)]
    with pytest.raises(NetsimError):
        gradient_mask(step, stencil="sobel")
    with pytest.raises(NetsimError):
        gradient_mask(np.zeros((2, 3, 3)))
