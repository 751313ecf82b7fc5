"""The segmentation's hand-written filters give scipy.ndimage's values: square maximum/minimum filters
(integer and float images, odd and even sizes, edges repeated), the Gaussian (mirrored edges, to float32
rounding), the Euclidean distance transform, and block means."""

import numpy as np
import pytest
from scipy import ndimage

from analysis.reconstruction.imfilters import black_tophat, distance_transform, gaussian, square_max, square_min
from analysis.reconstruction.scale import block_mean

RNG = np.random.default_rng(11)
SHAPES = [(37, 53), (1, 9), (9, 1), (2, 3), (64, 64)]


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.int32, np.float32])
@pytest.mark.parametrize("size", [2, 3, 4, 7, 15, 21])
def test_square_filters_are_scipy_maximum_and_minimum(shape, dtype, size):
    a = (RNG.random(shape) * 250).astype(dtype)
    assert np.array_equal(square_max(a, size), ndimage.maximum_filter(a, size=size, mode="nearest"))
    assert np.array_equal(square_min(a, size), ndimage.minimum_filter(a, size=size, mode="nearest"))


def test_black_tophat_is_closing_minus_image():
    a = (RNG.random((80, 90)) * 60000).astype(np.uint16)
    ref = ndimage.grey_closing(a, size=(9, 9), mode="nearest") - a
    assert np.array_equal(black_tophat(a, 9), ref)


@pytest.mark.parametrize("shape", [(40, 57), (3, 30), (30, 2)])
@pytest.mark.parametrize("sigma", [0.8, 1.0, 2.5])
def test_gaussian_is_scipy_gaussian_filter(shape, sigma):
    a = RNG.random(shape).astype(np.float32)
    ref = ndimage.gaussian_filter(a.astype(np.float64), sigma, mode="reflect", truncate=4.0)
    assert np.allclose(gaussian(a, sigma), ref, rtol=0, atol=2e-6)


@pytest.mark.parametrize("p", [0.3, 0.9, 0.995])
@pytest.mark.parametrize("shape", [(61, 47), (1, 40), (40, 1), (5, 5)])
def test_distance_transform_is_scipy_edt(p, shape):
    mask = RNG.random(shape) < p
    mask.flat[RNG.integers(mask.size)] = False  # at least one background pixel
    ref = ndimage.distance_transform_edt(mask)
    assert np.array_equal(distance_transform(mask), ref.astype(np.float32))


def test_distance_transform_without_background_is_infinite():
    assert np.isinf(distance_transform(np.ones((4, 6), dtype=bool))).all()


@pytest.mark.parametrize("f", [2, 3, 5])
def test_block_mean_is_the_mean_of_each_whole_block(f):
    a = RNG.random((23, 31)).astype(np.float32)
    r, c = a.shape[0] // f, a.shape[1] // f
    ref = a[: r * f, : c * f].astype(np.float64).reshape(r, f, c, f).mean(axis=(1, 3))
    assert np.allclose(block_mean(a, f), ref, rtol=1e-6, atol=0)
