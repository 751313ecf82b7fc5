"""Renumbering a foam along a Hilbert curve: the same foam, its neighbours near in id.

Independent truths: the Hilbert curve's defining property (consecutive cells of a
full grid share a side), the invariants of a foam under a permutation of its ids
(areas, film lengths, heights, gas, pinning, each bubble's cycle of vertices and
the film graph, ``check``), and the plane's geometry (consecutive bubbles of the
curve are neighbours, where the seeds' random order puts them a foam apart).
"""

import numpy as np
import pytest

import foammesh as fm
from foammesh import order


def random_maps(mesh, seed):
    """old -> new maps that scatter the live elements (bubbles before the exterior faces)."""
    rng = np.random.default_rng(seed)
    nb = mesh.n_bubble_slots
    return {
        "vertex": rng.permutation(mesh.v_halfedge.size),
        "film": rng.permutation(mesh.he_origin.size // 2),
        "bubble": np.r_[rng.permutation(nb), np.arange(nb, mesh.b_halfedge.size)],
    }


def cycles(mesh):
    """Every bubble's cycle of vertex ids, rotated to start at its smallest."""
    out = []
    for b in range(mesh.n_bubble_slots):
        h0 = h = mesh.b_halfedge[b]
        c = []
        while True:
            c.append(int(mesh.he_origin[h]))
            h = mesh.he_next[h]
            if h == h0:
                break
        i = int(np.argmin(c))
        out.append(c[i:] + c[:i])
    return out


@pytest.mark.parametrize("bits", [1, 2, 5])
def test_hilbert_curve_steps_to_a_side_neighbour(bits):
    side = 1 << bits
    i, j = np.meshgrid(np.arange(side), np.arange(side), indexing="ij")
    pts = np.column_stack([i.ravel(), j.ravel()]) + 0.5
    d = order.hilbert_index(pts, bits=bits)
    assert np.array_equal(np.sort(d), np.arange(side * side))  # a bijection onto the cells
    walk = pts[np.argsort(d)]
    assert np.all(np.abs(np.diff(walk, axis=0)).sum(axis=1) == 1.0)  # every step to a cell sharing a side


@pytest.mark.parametrize("boundary", ["free", "pinned"])
def test_renumbered_foam_is_the_same_foam(boundary):
    m = fm.voronoi_foam(300, seed=5, boundary=boundary, lloyd=1)
    chord = m.film_lengths()[m.film_ids()]
    m.height[m.film_ids()] += 0.02 * chord * np.sin(np.arange(m.n_films))  # curved films: heights carry a sign
    m.check(geometry=True)
    old = m.copy()
    maps = order.renumber(m, random_maps(m, 1))
    m.check(geometry=True)
    v, f, b = maps["vertex"], maps["film"], maps["bubble"]
    nb = old.n_bubble_slots
    assert m.n_bubble_slots == nb and m.n_vertices == old.n_vertices and m.n_films == old.n_films
    np.testing.assert_array_equal(m.xy[v], old.xy)
    np.testing.assert_array_equal(m.pinned[v], old.pinned)
    np.testing.assert_array_equal(m.height[f], old.height)
    np.testing.assert_array_equal(m.gas[b], old.gas)
    np.testing.assert_allclose(m.bubble_areas()[b[:nb]], old.bubble_areas(), rtol=1e-13)
    np.testing.assert_allclose(m.film_lengths()[f], old.film_lengths(), rtol=1e-13)
    np.testing.assert_array_equal(m.film_ends()[f], v[old.film_ends()])  # films keep their direction
    new_cycles = cycles(m)
    for ob, c in enumerate(cycles(old)):
        mapped = [int(v[x]) for x in c]
        i = int(np.argmin(mapped))
        assert new_cycles[b[ob]] == mapped[i:] + mapped[:i]
    assert fm.energy.energy(m, 0.03) == pytest.approx(fm.energy.energy(old, 0.03), rel=1e-13)
    np.testing.assert_allclose(m.bubble_pressures()[b[:nb]], old.bubble_pressures(), rtol=1e-13)


def test_voronoi_foam_numbers_neighbours_near():
    m = fm.voronoi_foam(2000, seed=0, shape="disk", boundary="free")
    c = m.bubble_centroids()
    d = np.sqrt(np.nanmean(m.bubble_areas()))
    step = np.hypot(*np.diff(c, axis=0).T) / d
    # The Hilbert curve steps between neighbouring cells: consecutive bubbles a diameter or so apart
    # (the seeds' random order puts them about half the foam's width, ~20 diameters, apart).
    assert np.median(step) < 1.5
    assert np.mean(step) < 2.0
    # Films and vertices are numbered as the bubbles are met: the first bubble of each is non-decreasing in its id.
    film_first = np.minimum(m.he_bubble[0::2], m.he_bubble[1::2])
    assert np.all(np.diff(film_first) >= 0)
    vertex_first = np.full(m.n_vertices, m.b_halfedge.size)
    np.minimum.at(vertex_first, m.he_origin, m.he_bubble)
    assert np.all(np.diff(vertex_first) >= 0)
    m.check(geometry=True)


def test_renumber_refuses_bad_maps_and_changes_nothing():
    m = fm.voronoi_foam(50, seed=2)
    old = m.copy()
    good = random_maps(m, 3)
    bad = dict(good, vertex=good["vertex"][:-1])
    with pytest.raises(ValueError, match="vertex map must be"):
        order.renumber(m, bad)
    twice = good["film"].copy()
    twice[0] = twice[1]
    with pytest.raises(ValueError, match="film map is not a permutation"):
        order.renumber(m, dict(good, film=twice))
    swapped = good["bubble"].copy()
    swapped[[0, m.n_bubble_slots]] = swapped[[m.n_bubble_slots, 0]]
    with pytest.raises(ValueError, match="exterior face before a bubble"):
        order.renumber(m, dict(good, bubble=swapped))
    with pytest.raises(ValueError, match="needs a 'film' map"):
        order.renumber(m, {"vertex": good["vertex"], "bubble": good["bubble"]})
    for name in fm.FoamMesh.ARRAYS:
        np.testing.assert_array_equal(getattr(m, name), getattr(old, name))


def test_renumber_drops_dead_slots():
    m = fm.voronoi_foam(200, seed=4, boundary="free")
    m.t2(int(np.argmin(np.where(m.bubble_sides() == 3, m.bubble_areas(), np.inf))))
    areas = np.sort(m.bubble_areas()[m.bubble_ids()])
    order.renumber(m)
    m.check(geometry=True)
    assert (m.v_halfedge >= 0).all() and (m.he_origin >= 0).all() and (m.b_halfedge >= 0).all()
    np.testing.assert_allclose(np.sort(m.bubble_areas()), areas, rtol=1e-13)
