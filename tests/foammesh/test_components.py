"""Several separate foams in one mesh: counts by construction, Euler's formula per component, sums."""

import meshio
import numpy as np
import pytest
from foamtesting import side_by_side

import foammesh as fm
from foammesh.errors import TopologyError

S = 1e-3  # hexagon side (m)


def hex_patch(x0: float, nx: int = 3, ny: int = 3) -> list[np.ndarray]:
    """``nx`` by ``ny`` pointy-topped regular hexagons of side ``S``, the first centred at ``(x0, 0)``."""
    ang = np.pi / 6 + np.arange(6) * np.pi / 3
    corner = np.column_stack([np.cos(ang), np.sin(ang)]) * S
    w = np.sqrt(3.0) * S
    return [np.array([x0 + (i + 0.5 * (j % 2)) * w, j * 1.5 * S]) + corner for j in range(ny) for i in range(nx)]


def square(x0: float, y0: float, w: float, h: float) -> list[tuple[float, float]]:
    return [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]


def components(m: fm.FoamMesh) -> list[tuple[int, int, int, int]]:
    """``(V, E, bubbles, exterior faces)`` of each connected component, read from the half-edges."""
    import networkx as nx

    g = m.vertex_graph()
    out = []
    for vs in nx.connected_components(g):
        vs = np.array(sorted(vs))
        films = [f for f in m.film_ids() if m.he_origin[2 * f] in vs]
        faces = np.unique(m.he_bubble.reshape(-1, 2)[films])
        ext = int(m.exterior[faces].sum())
        out.append((vs.size, len(films), faces.size - ext, ext))
    return sorted(out)


@pytest.mark.parametrize("boundary", ["pinned", "free"])
def test_two_separate_honeycombs(boundary):
    one = fm.from_polygons(hex_patch(0.0), boundary=boundary)
    two = fm.from_polygons(hex_patch(0.0) + hex_patch(20 * S), boundary=boundary)  # 10 cells apart
    two.check(geometry=True)
    assert (two.n_vertices, two.n_films, two.n_bubbles) == (2 * one.n_vertices, 2 * one.n_films, 18)
    assert two.exterior_ids().size == 2
    # Euler per component (each one sphere: its bubbles and its outside), 2 per component in all
    v, e, b, x = components(one)[0]
    assert v - e + b + x == 2
    assert components(two) == [(v, e, b, x)] * 2
    assert two.n_vertices - two.n_films + two.n_bubbles + two.exterior_ids().size == 4
    # regular hexagons: area (3 sqrt 3 / 2) S^2 each; lengths and energies add up
    assert two.bubble_areas() == pytest.approx(np.full(18, 1.5 * np.sqrt(3) * S**2), rel=1e-12)
    assert two.total_film_length() == pytest.approx(2 * one.total_film_length(), rel=1e-12)
    assert fm.energy.energy(two, 0.07) == pytest.approx(2 * fm.energy.energy(one, 0.07), rel=1e-12)
    if boundary == "pinned":  # straight films: S each
        assert two.total_film_length() == pytest.approx(two.n_films * S, rel=1e-12)
        assert two.pinned.sum() == 2 * one.pinned.sum()


def test_two_separate_double_bubbles():
    polys = [square(0, 0, 1, 1), square(1, 0, 1, 1), square(5, 0, 1, 1), square(6, 0, 2, 1)]
    m = fm.from_polygons(polys, boundary="free")
    m.check(geometry=True)
    # a double bubble is 2 vertices, 3 films, 2 bubbles and its outside; two of them
    assert (m.n_vertices, m.n_films, m.n_bubbles, m.exterior_ids().size) == (4, 6, 4, 2)
    assert components(m) == [(2, 3, 2, 1)] * 2
    # from_polygons keeps each bubble's area with its arcs
    assert m.bubble_areas() == pytest.approx([1, 1, 1, 2], rel=1e-12)
    # the outside of each is minus its area
    ext = m.face_areas()[m.exterior_ids()]
    assert sorted(ext) == pytest.approx([-3, -2], rel=1e-12)


def test_a_foam_inside_a_bubble_of_another_is_refused():
    # one square bubble, and a double bubble drawn inside it: each face is one cycle and Euler holds,
    # but the outer bubble's cycle holds the inner foam too
    xy = np.array([(0, 0), (10, 0), (10, 10), (0, 10), (4, 4), (5, 4), (5, 5), (4, 5), (6, 4), (6, 5)], float)
    cycles = [[0, 1, 2, 3], [4, 5, 6, 7], [5, 8, 9, 6]]
    m = fm.FoamMesh.from_cycles(xy, cycles)
    m.check()
    with pytest.raises(TopologyError, match="component lies inside bubble 0"):
        m.check(geometry=True)
    # the same double bubble beside the square is fine
    m = fm.FoamMesh.from_cycles(xy + np.where(np.arange(10) >= 4, 20.0, 0.0)[:, None] * [1, 0], cycles)
    m.check(geometry=True)


def test_a_foam_in_the_hole_of_a_ring_of_bubbles():
    # six hexagons round an empty one (one component, two exterior faces), and a hexagon of half the
    # side in the hole: a separate foam outside every bubble
    ang = np.pi / 6 + np.arange(6) * np.pi / 3
    corner = np.column_stack([np.cos(ang), np.sin(ang)]) * S
    centres = np.sqrt(3.0) * S * np.column_stack([np.cos(ang - np.pi / 6), np.sin(ang - np.pi / 6)])
    a_hex = 1.5 * np.sqrt(3) * S**2
    m = fm.from_polygons([*(c + corner for c in centres), corner / 2], boundary="pinned")
    m.check(geometry=True)
    assert m.exterior_ids().size == 3  # the ring's outside, its hole, the island's outside
    assert sorted(m.face_areas()[m.exterior_ids()]) == pytest.approx([-7 * a_hex, -a_hex / 4, a_hex], rel=1e-12)
    # the seven-hexagon flower's 24 vertices and 30 films, its middle cell a hole; the island 6 and 6
    assert components(m) == [(6, 6, 1, 1), (24, 30, 6, 2)]


def test_topology_operations_on_one_foam_leave_the_other():
    a = fm.voronoi_foam(40, seed=3, boundary="free")
    b = fm.voronoi_foam(30, seed=5, boundary="free")
    m = side_by_side(a, b, (0.05, 0.0))
    m.check(geometry=True)
    assert m.exterior_ids().size == 2
    assert m.bubble_areas() == pytest.approx(np.r_[a.bubble_areas(), b.bubble_areas()], rel=1e-12)
    nv, nh = a.xy.shape[0], a.he_origin.size
    for f in range(a.height.size):  # the first film whose T1 keeps foam a sound alone
        alone = a.copy()
        if alone.can_t1(f):
            alone.t1(f, length=1e-4)
            try:
                alone.check(geometry=True)
                break
            except TopologyError:
                continue
    m.t1(f, length=1e-4)
    a = alone
    m.check(geometry=True)
    assert np.array_equal(m.he_origin[:nh], a.he_origin) and np.array_equal(m.he_origin[nh:] - nv, b.he_origin)
    assert np.array_equal(m.xy[nv:], b.xy + [0.05, 0.0])
    assert m.total_film_length() == pytest.approx(a.total_film_length() + b.total_film_length(), rel=1e-12)


def test_separate_foams_save_and_export(tmp_path):
    m = fm.from_polygons(hex_patch(0.0) + hex_patch(20 * S, 2, 2), boundary="free")
    fm.save(m, tmp_path / "m.npz")
    back = fm.load(tmp_path / "m.npz")
    back.check(geometry=True)
    assert back.exterior_ids().size == 2 and back.n_bubbles == 13
    out = meshio.read(fm.write_vtk(m, tmp_path / "m.vtu"))
    count = {k: sum(len(c.data) for c in out.cells if c.type == k) for k in ("polygon", "line")}
    assert count == {"polygon": 13, "line": m.n_films * 15}  # 16 samples per film
