"""Voronoi foams of any size, box or disk, pinned or free, tile their domain.

Every foam passes ``check(geometry=True)``. A pinned box is tiled exactly: the areas sum to
``n`` mean bubble areas (the box's area). A disk's cells are clipped by tangents to its circle,
so its container holds the circle (area ``pi R^2 = n`` mean areas) and lies within ``1.2 R``
(the construction's bound; the circumscribed 12-gon, ``12 tan(15 deg) R^2``, where the outer seeds
leave a gap of 67 degrees or more). A single bubble is the domain itself (in a disk, a hexagon of the disk's area about its centre).
"""

import numpy as np
import pytest

import foammesh as fm

D = 5e-3
MEAN = np.pi * D**2 / 4


@pytest.mark.parametrize("shape", ["box", "disk"])
@pytest.mark.parametrize("boundary", ["pinned", "free"])
@pytest.mark.parametrize("n", [1, 2, 3, 5, 20])
def test_small_foams_are_valid_and_tile_the_domain(shape, boundary, n):
    for seed in range(5):
        m = fm.voronoi_foam(n, seed=seed, shape=shape, boundary=boundary)
        m.check(geometry=True)
        assert m.n_bubbles == n
        total = m.bubble_areas().sum()
        if shape == "box" or n == 1:
            assert total == pytest.approx(n * MEAN, rel=1e-9)
        else:
            r2 = n * MEAN / np.pi
            assert np.pi * r2 * (1 - 1e-9) <= total <= 1.44 * np.pi * r2
            assert np.hypot(*m.xy[m.vertex_ids()].T).max() < 1.2 * np.sqrt(r2)


def test_the_disk_seeds_that_failed_to_enclose_build():
    for seed in (0, 1):
        m = fm.voronoi_foam(20, seed=seed, boundary="free", shape="disk")
        m.check(geometry=True)


def test_one_free_bubble_in_a_disk_has_the_mean_area_about_the_centre():
    m = fm.voronoi_foam(1, shape="disk", boundary="free")
    m.check(geometry=True)
    assert m.n_bubbles == 1 and m.boundary == "free"
    assert m.bubble_areas().sum() == pytest.approx(MEAN, rel=1e-9)
    assert np.abs(m.bubble_centroids()[m.bubble_ids()]).max() < 1e-9 * D
