"""Builders against known statistics and exact constructions."""

import numpy as np
import pytest
import shapely

import foammesh as fm


def interior_sides(m):
    return np.array([b.n_sides for b in m.bubbles() if not b.on_boundary])


def test_poisson_voronoi_side_statistics_hinde_miles():
    # Hinde & Miles (1980): Poisson-Voronoi cells have <n> = 6 and var(n) = 1.781.
    m = fm.voronoi_foam(20_000, seed=2024)
    m.check()
    n = interior_sides(m)
    assert n.mean() == pytest.approx(6.0, abs=0.02)
    assert n.var() == pytest.approx(1.78, abs=0.05)


def test_voronoi_box_tiles_its_square_exactly():
    m = fm.voronoi_foam(500, seed=1, bubble_diameter=4e-3)
    assert m.n_bubbles == 500
    side = np.sqrt(500 * np.pi * 4e-3**2 / 4)
    assert m.bubble_areas().sum() == pytest.approx(side**2, rel=1e-12)
    assert m.xy.min() == pytest.approx(0, abs=1e-12) and m.xy.max() == pytest.approx(side, rel=1e-12)
    assert (m.bubble_areas() > 0).all()


def test_lloyd_and_lattice_lower_polydispersity():
    def cv(m):
        a = m.bubble_areas()
        return a.std() / a.mean()

    poisson = cv(fm.voronoi_foam(800, seed=3))
    lloyd = cv(fm.voronoi_foam(800, seed=3, lloyd=5))
    einstein = cv(fm.voronoi_foam(800, seed=3, seeds="einstein", disorder=0.1))
    assert lloyd < 0.5 * poisson and einstein < 0.5 * poisson
    # Perfect lattice: the honeycomb's equal areas.
    exact = fm.voronoi_foam(800, seed=3, seeds="einstein", disorder=0.0)
    interior = [b.id for b in exact.bubbles() if not b.on_boundary]
    assert np.ptp(exact.bubble_areas()[interior]) / exact.bubble_areas()[interior].mean() < 1e-6


def test_free_disk_cluster_keeps_areas_when_corners_merge():
    pinned = fm.voronoi_foam(300, seed=8, shape="disk", boundary="pinned")
    free = fm.voronoi_foam(300, seed=8, shape="disk", boundary="free")
    free.check(geometry=True)
    assert free.n_vertices < pinned.n_vertices
    assert free.bubble_areas() == pytest.approx(pinned.bubble_areas(), rel=1e-10)
    assert not free.pinned.any() and pinned.pinned.sum() > 0


def test_from_polygons_accepts_shapely_and_splits_t_junctions():
    # A 2x1 rectangle on top of two unit squares: the middle corner splits its side.
    polys = [shapely.box(0, 0, 1, 1), shapely.box(1, 0, 2, 1), [(0, 1), (2, 1), (2, 2), (0, 2)]]
    m = fm.from_polygons(polys, boundary="pinned")
    m.check(geometry=True)
    assert m.bubble_areas() == pytest.approx([1, 1, 2])
    assert {n.id for n in m.bubble(2).neighbors()} == {0, 1}


@pytest.mark.parametrize(
    "bad,match",
    [
        ([[(0, 0), (1, 0)]], "at least three"),
        ([[(0, 0), (1, 0), (np.nan, 1)]], "non-finite"),
        ([[(0, 0), (1, 1), (1, 0), (0, 1)]], "not simple"),
        ([[(0, 0), (1, 0), (2, 0)]], "zero area"),
        ([[(0, 0), (1, 0), (1, 1), (0, 1)], [(0.5, 0), (1.5, 0), (1.5, 1), (0.5, 1)]], "overlap|claimed|more than"),
        (["not a polygon"], "polygon 0"),
    ],
)
def test_malformed_polygons_are_refused(bad, match):
    with pytest.raises(fm.TopologyError, match=match):
        fm.from_polygons(bad)


def test_builder_arguments_are_checked():
    with pytest.raises(ValueError, match="shape"):
        fm.voronoi_foam(10, shape="hexagon")
    with pytest.raises(ValueError, match="seeds"):
        fm.voronoi_foam(10, seeds="grid")
    with pytest.raises(ValueError, match="boundary"):
        fm.voronoi_foam(10, boundary="open")
