"""Four-bubble model: swirl vanishes with up-down symmetry and reverses under the mirror image, in every variant."""

import pytest

from solvers.models.four_bubble import four_bubble

BOUNDARIES = ["free", "pinned"]


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_up_down_symmetric_cluster_has_no_swirl(boundary):
    r = four_bubble(1.0, 4.0, bottom_gas=1.0, samples=100, boundary=boundary)
    for key in ("area_a_lab", "area_b_lab", "area_a_centroid", "area_b_centroid"):
        assert abs(r[key]) < 1e-13, key  # loops of these runs enclose 1e-10 .. 1e-8 m^2


@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_mirror_image_reverses_both_swirls(boundary):
    a = four_bubble(0.85, 4.0, bottom_gas=0.6, samples=100, boundary=boundary)
    b = four_bubble(0.6, 4.0, bottom_gas=0.85, samples=100, boundary=boundary)  # top and bottom swapped: y -> -y
    assert a["swirl_a"] == -b["swirl_a"] != 0 and a["swirl_b"] == -b["swirl_b"] != 0
    for key in ("area_a_lab", "area_b_lab", "area_a_centroid", "area_b_centroid"):
        assert abs(a[key]) > 1e-12, key
        assert a[key] == pytest.approx(-b[key], rel=1e-3), key
    assert a["cooperate"] == b["cooperate"]
