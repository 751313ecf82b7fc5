"""The local noise level uses the exact 25th percentile of |Immerkaer's Laplacian| per block (numpy's percentile).

The kernel selects order statistics by a radix select on the floats' bytes; the truth is
:func:`numpy.percentile` of each block of the Laplacian (taps 1 or 2 px apart; border pixels take the
value of the nearest pixel with all its taps, ragged blocks repeat the last row/column), on smooth, noisy, tied and constant images.
"""

import numpy as np
import pytest

from analysis.reconstruction.thresholds import _lap_quartile


def _truth(a, b, lag=1):
    k = np.array([[1, -2, 1], [-2, 4, -2], [1, -2, 1]], dtype=np.float64)
    rows, cols = a.shape
    n = 2 * lag
    inner = np.zeros((rows - n, cols - n))
    for i in range(3):
        for j in range(3):
            inner += k[i, j] * a[i * lag : rows - n + i * lag, j * lag : cols - n + j * lag]
    lap = np.abs(np.pad(inner, lag, mode="edge"))
    nr, nc = -(-rows // b), -(-cols // b)
    lap = np.pad(lap, ((0, nr * b - rows), (0, nc * b - cols)), mode="edge")
    blocks = lap.reshape(nr, b, nc, b).transpose(0, 2, 1, 3).reshape(nr, nc, -1)
    return np.percentile(blocks, 25, axis=2)


@pytest.mark.parametrize("lag", [1, 2])
@pytest.mark.parametrize("b", [4, 7, 26])
def test_block_quartiles_are_numpys_percentiles(b, lag):
    rng = np.random.default_rng(b)
    y, x = np.mgrid[:97, :131]
    smooth = (0.5 + 0.3 * np.sin(x / 9.0) * np.cos(y / 13.0)).astype(np.float32)
    for img in (
        smooth + rng.normal(0, 0.02, smooth.shape).astype(np.float32),  # noisy
        np.round(smooth * 8) / 8,  # many ties
        np.full((40, 33), 0.5, np.float32),  # constant: all zero
        rng.random((b + 3, 2 * b + 1)).astype(np.float32),  # ragged blocks
    ):
        img = np.ascontiguousarray(img, dtype=np.float32)
        got = _lap_quartile(img, b, lag)
        np.testing.assert_allclose(got, _truth(img.astype(np.float64), b, lag), rtol=2e-6, atol=1e-6)
