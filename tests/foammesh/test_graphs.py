"""Bubble and vertex graphs obey Euler's formula and the honeycomb's and double bubble's counts."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

import foammesh as fm

SQUARES = [[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]]


def _foams() -> list[fm.FoamMesh]:
    v = fm.voronoi_foam(80, seed=5)
    done = 0
    for f in v.film_ids():
        if done < 6 and v.can_t1(int(f)):
            v.t1(int(f), length=0.2 * float(v.film_lengths()[f]))
            done += 1
    return [
        fm.honeycomb(5, 4),
        fm.honeycomb(3, 3, boundary="free"),
        fm.from_polygons(SQUARES),
        v,
        fm.voronoi_foam(50, seed=2, shape="disk", boundary="free"),
    ]


@pytest.mark.parametrize("k", range(5))
def test_euler_formula_from_vertex_graph(k: int) -> None:
    m = _foams()[k]
    g = m.vertex_graph()
    assert isinstance(g, nx.MultiGraph)
    V, E = g.number_of_nodes(), g.number_of_edges()
    F = m.n_bubbles
    C = nx.number_connected_components(g)
    # Euler for a planar graph: V - E + (F + 1 outer face) = 1 + C.
    assert V - E + F == C
    assert sorted(g.nodes) == m.vertex_ids().tolist()
    assert sorted(k for _, _, k in g.edges(keys=True)) == m.film_ids().tolist()
    assert sum(d["length"] for _, _, d in g.edges(data=True)) == pytest.approx(m.total_film_length(), rel=1e-12)
    # Degrees: 3 inside, 2 or 3 on the outside (Plateau's trivalent vertices).
    assert set(dict(g.degree()).values()) <= {2, 3}


@pytest.mark.parametrize("k", range(5))
def test_bubble_graph_is_the_dual(k: int) -> None:
    m = _foams()[k]
    g = m.bubble_graph()
    assert sorted(g.nodes) == m.bubble_ids().tolist()
    vg = m.vertex_graph()
    # A bubble graph edge per interior film: films not facing the outside.
    nb = m.n_bubble_slots
    interior_films = [f for f in m.film_ids() if max(m.he_bubble[2 * f], m.he_bubble[2 * f + 1]) < nb]
    assert sum(len(d["films"]) for *_, d in g.edges(data=True)) == len(interior_films)
    # Dual Euler: every interior (trivalent, off the outside) vertex is a triangle of the
    # bubble graph, plus one outer face: N - E + (V_int + 1) = 2.
    on_out = {v for v in vg.nodes if m.vertex(v).on_boundary}
    v_int = vg.number_of_nodes() - len(on_out)
    if all(len(d["films"]) == 1 for *_, d in g.edges(data=True)):
        assert g.number_of_nodes() - g.number_of_edges() + v_int + 1 == 2
    # Neighbours agree with the bubble handles' circulators.
    for b in list(g.nodes)[:20]:
        nbrs = {n.id for n in m.bubble(b).neighbors()} - set(m.exterior_ids().tolist())
        assert set(g[b]) == nbrs
        assert g.nodes[b]["on_boundary"] == m.bubble(b).on_boundary


def test_honeycomb_interior_bubbles_have_six_neighbours() -> None:
    m = fm.honeycomb(6, 5)
    g = m.bubble_graph()
    s = np.sqrt(2 * (np.pi * 5e-3**2 / 4) / (3 * np.sqrt(3)))  # hexagon side for the default diameter
    interior = [b for b, d in g.nodes(data=True) if not d["on_boundary"]]
    assert len(interior) == (6 - 2) * (5 - 2)
    for b in interior:
        assert g.degree(b) == 6 and g.nodes[b]["n_sides"] == 6
        assert g.nodes[b]["area"] == pytest.approx(np.pi * 5e-3**2 / 4, rel=1e-12)
    for *_, d in g.edges(data=True):
        assert d["length"] == pytest.approx(s, rel=1e-9)
    # The bubble graph of a honeycomb is a piece of the triangular lattice: centroids one width apart.
    for a, b in g.edges:
        assert np.hypot(*(g.nodes[a]["centroid"] - g.nodes[b]["centroid"])) == pytest.approx(np.sqrt(3) * s, rel=1e-9)


def test_double_bubble() -> None:
    m = fm.from_polygons(SQUARES)
    g = m.bubble_graph()
    assert g.number_of_nodes() == 2 and g.number_of_edges() == 1
    (a, b, d) = next(iter(g.edges(data=True)))
    assert len(d["films"]) == 1 and d["length"] == pytest.approx(1.0, rel=1e-12)  # the straight middle film
    assert all(g.nodes[n]["on_boundary"] and g.nodes[n]["n_sides"] == 2 for n in g)
    assert sum(g.nodes[n]["area"] for n in g) == pytest.approx(2.0, rel=1e-12)
    vg = m.vertex_graph()
    assert vg.number_of_nodes() == 2 and vg.number_of_edges() == 3  # three films between the same two vertices
    middle = d["films"][0]
    heights = {k: e["height"] for _, _, k, e in vg.edges(keys=True, data=True)}
    assert heights[middle] == 0.0
    assert sorted(abs(h) for k, h in heights.items() if k != middle)[0] > 0


def test_t1_moves_one_contact() -> None:
    m = fm.voronoi_foam(60, seed=11)
    before = m.bubble_graph()
    f = next(int(f) for f in m.film_ids() if m.can_t1(int(f)))
    ev = m.t1(f, length=0.1 * float(m.film_lengths()[f]))
    after = m.bubble_graph()
    assert set(before.nodes) == set(after.nodes)
    lost, gained = tuple(sorted(ev.lost)), tuple(sorted(ev.gained))
    assert before.has_edge(*lost) and not after.has_edge(*lost)
    assert not before.has_edge(*gained) and after.has_edge(*gained)
    assert after.edges[gained]["films"] == [f]
    eb = {tuple(sorted(e)) for e in before.edges}
    ea = {tuple(sorted(e)) for e in after.edges}
    assert eb - ea == {lost} and ea - eb == {gained}
