"""Markers of a reduced working image are repeated onto the full frame as f x f blocks (the Kronecker product
with a block of ones), int32 labels and bool masks alike, the ragged edge left empty; markers that do not fit
the frame are refused."""

import numpy as np
import pytest

from analysis.reconstruction.levels import _upsample_markers

RNG = np.random.default_rng(3)


@pytest.mark.parametrize("f", [2, 3, 4, 7])
@pytest.mark.parametrize("extra", [(0, 0), (1, 2), (3, 0)])
def test_blocks_are_the_kronecker_product(f, extra):
    labels = RNG.integers(0, 40, size=(9, 13)).astype(np.int32)
    mask = RNG.random((9, 13)) < 0.4
    shape = (9 * f + extra[0], 13 * f + extra[1])
    for a in (labels, mask):
        got = _upsample_markers(a, f, shape)
        want = np.zeros(shape, dtype=np.int64)
        want[: 9 * f, : 13 * f] = np.kron(a.astype(np.int64), np.ones((f, f), dtype=np.int64))
        assert got.dtype == (bool if a.dtype == bool else np.int32)
        assert np.array_equal(got.astype(np.int64), want)


def test_markers_larger_than_the_frame_are_refused():
    with pytest.raises(ValueError, match="do not fit"):
        _upsample_markers(np.ones((5, 5), np.int32), 4, (19, 20))
