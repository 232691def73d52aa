"""boundary_marks: the records within reach px of a change of label (the two sides of every
cut link), against a direct per-pixel construction."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage

from netsim.builder.units.marks import label_boundary


def _direct(lab: np.ndarray, reach: int) -> np.ndarray:
    """Pixel by pixel: a 4-neighbour of another label, then within reach - 1 chessboard
    steps of such a pixel (a distance transform, not a dilation)."""
    h, w = lab.shape
    at = np.zeros((h, w), bool)
    for y in range(h):
        for x in range(w):
            for dy, dx in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                yy, xx = y + dy, x + dx
                if 0 <= yy < h and 0 <= xx < w and lab[yy, xx] != lab[y, x]:
                    at[y, x] = True
    if reach <= 0 or not at.any():
        return np.zeros((h, w), bool)
    d = ndimage.distance_transform_cdt(~at, metric="chessboard")
    return d <= reach - 1


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 12), st.integers(2, 12), st.integers(0, 4), st.integers(1, 4),
       st.integers(0, 2 ** 31 - 1))
def test_the_same_pixels_as_the_direct_construction(h, w, reach, n_labels, seed):
    lab = np.random.default_rng(seed).integers(0, n_labels, (h, w)).astype(float)
    np.testing.assert_array_equal(label_boundary(lab, reach), _direct(lab, reach))


def test_one_label_everywhere_marks_nothing_and_the_input_is_not_modified():
    lab = np.full((6, 9), 3.0)
    assert not label_boundary(lab, 3).any()
    lab[2:4, 2:5] = 1.0
    keep = lab.copy()
    out = label_boundary(lab, 1)
    np.testing.assert_array_equal(lab, keep)
    # a 2 x 3 block: itself and its 4-neighbours, 6 + 10 pixels
    assert int(out.sum()) == 16 and out[2:4, 2:5].all() and not out[0].any()
