"""The swirl seen from the cluster's centroid: a rigid translation adds no area; the centroid is area-weighted."""

import numpy as np
import pytest

from solvers.models.four_bubble import cluster_centroid, framed_loop_area

T = np.linspace(0.0, 2.0 * np.pi, 401)
DRIFT = np.column_stack([1e-3 * np.sin(T), 2e-4 * (1.0 - np.cos(T))])  # a drift loop of area pi * 1e-3 * 2e-4


def test_rigidly_translated_path_has_no_centroid_frame_area():
    p0, c0 = np.array([4e-3, 2.5e-3]), np.array([5e-3, 2.4e-3])
    assert abs(framed_loop_area(p0 + DRIFT)) == pytest.approx(np.pi * 2e-7, rel=1e-3)  # the lab sees the drift
    assert framed_loop_area(p0 + DRIFT, c0 + DRIFT) == pytest.approx(0.0, abs=1e-22)


def test_loop_riding_on_a_drift_keeps_its_own_area():
    r = 3e-5
    loop = np.column_stack([r * np.cos(3 * T), -r * np.sin(3 * T)])  # clockwise, three turns
    centre = np.array([5e-3, 2.4e-3]) + DRIFT
    area = framed_loop_area(centre + np.array([1e-4, 0.0]) + loop, centre)
    assert area == pytest.approx(-3 * np.pi * r**2, rel=1e-3)


def test_cluster_centroid_is_the_area_weighted_mean_of_live_bubbles():
    xy = np.array([[[0.0, 0.0], [2.0, 0.0], [np.nan, np.nan]], [[1.0, 1.0], [1.0, 4.0], [np.nan, np.nan]]])
    area = np.array([[1.0, 3.0, np.nan], [2.0, 2.0, np.nan]])
    assert cluster_centroid(xy, area) == pytest.approx(np.array([[1.5, 0.0], [1.0, 2.5]]))
