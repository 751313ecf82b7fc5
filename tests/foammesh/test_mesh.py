"""The half-edge foam: double bubble, honeycomb (Plateau, Hales), Euler, handles."""

import numpy as np
import pytest

import foammesh as fm

SQUARES = [[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]]


def test_two_squares_give_a_double_bubble():
    m = fm.from_polygons(SQUARES)
    m.check(geometry=True)
    assert (m.n_bubbles, m.n_vertices, m.n_films) == (2, 2, 3)
    # Merged outer corners keep each square's area exactly.
    assert m.bubble_areas() == pytest.approx([1.0, 1.0], rel=1e-12)
    assert [b.n_sides for b in m.bubbles()] == [2, 2]
    assert sorted(b.id for b in m.bubble(0).neighbors()) == [1]
    assert all(v.degree == 3 and v.on_boundary for v in m.vertices())


def test_honeycomb_is_plateau_and_hales():
    m = fm.honeycomb(6, 5)
    m.check(geometry=True)
    area = np.pi * 5e-3**2 / 4
    assert m.bubble_areas() == pytest.approx(np.full(30, area), rel=1e-12)
    angles = m.vertex_angles()
    inner = ~np.isnan(angles).any(axis=1) & ~m.pinned
    assert np.degrees(angles[inner]) == pytest.approx(np.full((inner.sum(), 3), 120.0), abs=1e-9)
    # Hales: a regular hexagon's perimeter is 2 sqrt(2) 3**(1/4) sqrt(A).
    interior = [b.id for b in m.bubbles() if not b.on_boundary]
    assert m.bubble_perimeters()[interior] == pytest.approx(2 * np.sqrt(2) * 3**0.25 * np.sqrt(area), rel=1e-12)
    assert all(m.bubble(b).n_sides == 6 and len(m.bubble(b).neighbors()) == 6 for b in interior)


@pytest.mark.parametrize("shape,boundary", [("box", "pinned"), ("disk", "free"), ("disk", "pinned"), ("box", "free")])
def test_euler_formula(shape, boundary):
    m = fm.voronoi_foam(300, seed=2, shape=shape, boundary=boundary)
    m.check(geometry=True)
    # One connected foam: V - E + F = 2 with the outside as a face.
    assert m.n_vertices - m.n_films + m.n_bubbles + len(m.exterior_ids()) == 2
    assert len(m.exterior_ids()) == 1


def test_gas_from_pressure_and_ideal_gas():
    m = fm.voronoi_foam(50, seed=1, pressure=2e5, gap=2e-3)
    assert m.bubble_pressures() == pytest.approx(np.full(50, 2e5), rel=1e-12)
    assert m.gas[:50] == pytest.approx(2e5 * 2e-3 * m.bubble_areas(), rel=1e-12)


def test_handles_circulate_consistently():
    m = fm.voronoi_foam(80, seed=4)
    for b in m.bubbles():
        films = b.films()
        verts = b.vertices()
        assert len(films) == len(verts) == b.n_sides
        assert all(b.id in [x.id for x in f.bubbles()] for f in films)
        assert b.area == pytest.approx(m.bubble_areas()[b.id])
    for v in m.vertices():
        assert v.degree in (2, 3)
        for f in v.films():
            assert v.id in [w.id for w in f.vertices()]
        # Around a vertex the angles between films sum to a full turn.
    a = m.vertex_angles()
    ok = ~np.isnan(a).any(axis=1)
    assert a[ok].sum(axis=1) == pytest.approx(np.full(ok.sum(), 2 * np.pi))


def test_bubble_ids_do_not_include_the_outside():
    m = fm.honeycomb(3, 3)
    assert list(m.bubble_ids()) == list(range(9))
    with pytest.raises(IndexError, match="bubble 9 does not exist"):
        m.bubble(9)


def test_film_midpoint_lies_on_the_arc_at_the_sagitta():
    xy = np.array([[0.0, 0.0], [2.0, 0.0]])
    m = fm.FoamMesh.from_cycles(xy, [[0, 1]], heights=[[0.5, 0.5]])
    f = m.film(0)
    a, b = f.vertices()
    chord_mid = 0.5 * (a.xy + b.xy)
    assert np.hypot(*(f.midpoint - chord_mid)) == pytest.approx(0.5)
    assert {v.id for v in a.vertices()} == {b.id}
    assert {g.id for g in f.neighbors()} == {1}
