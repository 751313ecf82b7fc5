"""Bilinear sampling at sub-pixel points gives scipy.ndimage.map_coordinates' linear interpolation: with the
border's value beyond the image when clamped (``mode="nearest"``), 0 beyond the pixels' centres otherwise."""

import numpy as np
import pytest
from scipy import ndimage

from analysis.reconstruction.sampling import bilinear

RNG = np.random.default_rng(11)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.uint8])
@pytest.mark.parametrize("shape", [(7, 9), (2, 2), (30, 5)])
def test_bilinear_is_map_coordinates_linear(shape, dtype):
    g = (RNG.random(shape) * 200).astype(dtype)
    rows, cols = shape
    # points inside, on the last row and column exactly, and beyond every side
    x = np.concatenate([RNG.uniform(0.0, cols - 1.0, 150), RNG.uniform(-3.0, cols + 2.0, 300), [cols - 1.0, 0.0, 0.5]])
    y = np.concatenate([RNG.uniform(0.0, rows - 1.0, 150), RNG.uniform(-3.0, rows + 2.0, 300), [rows - 1.0, 0.0, -0.5]])
    ref = ndimage.map_coordinates(g.astype(np.float64), [y, x], order=1, mode="nearest")
    inside = (x >= 0) & (y >= 0) & (x <= cols - 1) & (y <= rows - 1)
    assert (~inside).sum() > 50 and inside.sum() > 50
    clamped = np.array([bilinear(g, a, b, True) for a, b in zip(x, y, strict=True)])
    zero = np.array([bilinear(g, a, b, False) for a, b in zip(x, y, strict=True)])
    np.testing.assert_allclose(clamped, ref, rtol=0, atol=1e-9 * 200)
    np.testing.assert_allclose(zero[inside], ref[inside], rtol=0, atol=1e-9 * 200)
    assert (zero[~inside] == 0.0).all()
