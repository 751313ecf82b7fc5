"""Stroboscopic forward averages of known frame sequences; energy series in J and map orientation."""

import numpy as np
import pytest

from analysis.measure.energy_series import energy_series, map_arrays
from analysis.measure.strobe import forward_average, rasterize_points


def test_forward_mean_of_a_ramp():
    frames = np.arange(6, dtype=float)[:, None, None] * np.ones((1, 2, 3))
    out = forward_average(frames, 3)
    assert out.shape == (4, 2, 3)
    np.testing.assert_allclose(out[:, 0, 0], [1, 2, 3, 4])  # mean of k, k+1, k+2


def test_forward_max_traces_a_moving_dot():
    frames = np.zeros((4, 5, 5))
    for k in range(4):
        frames[k, 2, k] = 1.0
    out = forward_average(frames, 4, mode="max")
    np.testing.assert_array_equal(out[0, 2], [1, 1, 1, 1, 0])
    with pytest.raises(ValueError, match="window"):
        forward_average(frames, 5)


def test_rasterized_point_lands_in_the_right_pixel_with_y_up():
    img = rasterize_points(np.array([[0.1, 0.9]]), (0.0, 1.0, 0.0, 1.0), (10, 10))
    assert img.sum() == 1 and img[0, 1] == 1  # top row (y near 1), second column


def test_energy_is_tension_times_gap_times_length():
    np.testing.assert_allclose(energy_series(np.array([2.0, 3.0]), 0.05, 1e-3), [1e-4, 1.5e-4])
    np.testing.assert_allclose(energy_series(np.array([2.0, 3.0])), [2.0, 3.0])


def test_energy_map_orientation_in_image_coordinates():
    class M:
        x = np.array([0.0, 1.0])
        y = np.array([0.0, 1.0, 2.0])  # image rows, y down
        values = np.array([[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]])

    x, y, v = map_arrays(M(), "down")
    assert np.all(np.diff(y) > 0)
    # the point at image y = 2 (bottom of the image) is at y_up = -2, the lowest row
    assert y[0] == -2.0 and v[0, 0] == 1.0
