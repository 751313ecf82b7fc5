"""Four-bubble model: swirl vanishes with up-down symmetry and reverses under the mirror image."""

import pytest

from solvers.models.four_bubble import four_bubble


def test_up_down_symmetric_cluster_has_no_swirl():
    r = four_bubble(1.0, 4.0, bottom_gas=1.0, samples=100)
    assert abs(r["area_a"]) < 1e-6 * 1e-7 and abs(r["area_b"]) < 1e-13


def test_mirror_image_reverses_both_swirls():
    a = four_bubble(0.85, 4.0, bottom_gas=0.6, samples=100)
    b = four_bubble(0.6, 4.0, bottom_gas=0.85, samples=100)  # top and bottom swapped: y -> -y
    assert a["swirl_a"] == -b["swirl_a"] != 0 and a["swirl_b"] == -b["swirl_b"] != 0
    assert a["area_a"] == pytest.approx(-b["area_a"], rel=1e-3)
    assert a["cooperate"] == b["cooperate"]
