"""The one-winner readout's peak (readout.best_peak) is skimage's peak_local_max(...,
num_peaks=1) on every kind of space: ties, plateaus, constant spaces, thresholds, one bin,
non-finite values, 1 to 3 axes."""

from __future__ import annotations

import warnings

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from skimage.feature import peak_local_max

from netsim.builder.links.readout import best_peak


def _reference(x, min_distance, threshold):
    with warnings.catch_warnings():  # min_distance 0 warns that it is a plain threshold
        warnings.simplefilter("ignore", RuntimeWarning)
        return peak_local_max(x, min_distance=min_distance, threshold_abs=threshold,
                              num_peaks=1, exclude_border=False)


@settings(max_examples=400, deadline=None)
@given(shape=st.lists(st.integers(1, 7), min_size=1, max_size=3),
       levels=st.integers(1, 4), seed=st.integers(0, 2 ** 32 - 1),
       min_distance=st.integers(0, 3), threshold=st.sampled_from([-1.0, 0.0, 0.5, 1.0, 2.0]),
       special=st.sampled_from([None, "nan", "inf", "constant"]))
def test_best_peak_is_peak_local_max_with_one_peak(shape, levels, seed, min_distance,
                                                  threshold, special):
    rng = np.random.default_rng(seed)
    x = rng.integers(0, levels, shape).astype(float)  # few levels: many ties and plateaus
    if special == "constant":
        x[:] = levels - 1
    elif special is not None:
        x.flat[rng.integers(x.size)] = np.nan if special == "nan" else np.inf
    with warnings.catch_warnings():  # the non-finite spaces go to peak_local_max itself
        warnings.simplefilter("ignore", RuntimeWarning)
        got = best_peak(x, min_distance, threshold)
    want = _reference(x, min_distance, threshold)
    assert got.shape == want.shape and got.tolist() == want.tolist(), (x, got, want)


def test_best_peak_on_an_accumulator_with_two_equal_maxima():
    h = np.zeros((129, 129))
    h[40, 90] = h[100, 3] = 7.0  # equal votes: the first in C order wins, as in skimage
    h[41, 90] = 6.0
    assert best_peak(h, 1, 0.0).tolist() == [[40, 90]] == _reference(h, 1, 0.0).tolist()
