"""check() names the first broken invariant."""

import numpy as np
import pytest

import foammesh as fm


@pytest.fixture
def mesh():
    return fm.voronoi_foam(60, seed=3)


def test_valid_mesh_passes(mesh):
    mesh.check(geometry=True)


def test_broken_prev(mesh):
    mesh.he_prev[5] = mesh.he_prev[7]
    with pytest.raises(fm.TopologyError, match="prev"):
        mesh.check()


def test_broken_next_changes_face(mesh):
    h = int(np.flatnonzero(mesh.he_bubble == 0)[0])
    other = int(np.flatnonzero(mesh.he_bubble == 1)[0])
    mesh.he_next[h], mesh.he_next[other] = mesh.he_next[other], mesh.he_next[h]
    with pytest.raises(fm.TopologyError):
        mesh.check()


def test_non_finite_position_is_named(mesh):
    mesh.xy[7] = np.nan
    with pytest.raises(fm.TopologyError, match="vertex 7"):
        mesh.check()


def test_degree_four_interior_vertex_is_refused():
    squares = [[(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)] for x in range(3) for y in range(3)]
    with pytest.raises(fm.TopologyError, match="degree 4"):
        fm.from_polygons(squares, boundary="pinned").check()


def test_crossing_films_are_found():
    m = fm.voronoi_foam(40, seed=1)
    v = int(np.flatnonzero(~m.pinned)[0])
    m.xy[v] += 5 * 5e-3  # far across its neighbours
    with pytest.raises(fm.TopologyError, match="cross|area"):
        m.check(geometry=True)
