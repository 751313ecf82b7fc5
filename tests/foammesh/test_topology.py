"""T1 and T2: preconditions, exact restoration, conservation, refusals that change nothing."""

import numpy as np
import pytest
from foamtesting import assert_unchanged, snapshot
from hypothesis import given, settings
from hypothesis import strategies as st

import foammesh as fm

CONNECTIVITY = ("he_origin", "he_next", "he_prev", "he_bubble")


def allowed_films(m):
    return [int(f) for f in m.film_ids() if m.can_t1(f)]


def test_t1_swaps_neighbours_and_keeps_ids():
    m = fm.voronoi_foam(100, seed=7)
    f = allowed_films(m)[0]
    before = m.copy()
    ev = m.t1(f)
    m.check(geometry=True)
    L, R = ev.lost
    C, D = ev.gained
    nbrs = {b.id: {n.id for n in b.neighbors()} for b in m.bubbles()}
    old = {b.id: {n.id for n in b.neighbors()} for b in before.bubbles()}
    assert R in old[L] and R not in nbrs[L]
    assert D in nbrs[C] and D not in old[C]
    assert set(m.film(f).faces()) == {C, D}
    assert ev.vertices == tuple(int(v) for v in before.he_origin[2 * f : 2 * f + 2])
    assert m.n_bubbles == before.n_bubbles and m.n_films == before.n_films and m.n_vertices == before.n_vertices
    # Sides: L and R lose one, C and D gain one.
    ds = m.bubble_sides() - before.bubble_sides()
    for b, d in ((L, -1), (R, -1), (C, 1), (D, 1)):
        if b < m.n_bubble_slots:
            assert ds[b] == d
    # The new film is perpendicular to the old one, about the same midpoint.
    a, b = m.he_origin[2 * f], m.he_origin[2 * f + 1]
    old_d = before.xy[b] - before.xy[a]
    new_d = m.xy[b] - m.xy[a]
    assert np.dot(old_d, new_d) == pytest.approx(0, abs=1e-18)
    assert 0.5 * (m.xy[a] + m.xy[b]) == pytest.approx(ev.position)


def test_t1_twice_restores_the_foam():
    m = fm.voronoi_foam(150, seed=5)
    for f in allowed_films(m)[:40]:
        c = m.copy()
        c.t1(f)
        c.t1(f)
        for name in CONNECTIVITY:
            assert np.array_equal(getattr(c, name), getattr(m, name)), (f, name)
        assert c.xy == pytest.approx(m.xy, abs=1e-17)


def test_t1_length_sets_the_new_film():
    m = fm.voronoi_foam(100, seed=1)
    f = allowed_films(m)[3]
    m.t1(f, length=1e-4)
    assert m.film(f).length == pytest.approx(1e-4)
    assert m.film(f).height == 0.0


def test_refused_t1s_name_the_reason_and_change_nothing():
    m = fm.voronoi_foam(120, seed=9)
    snap = snapshot(m)
    wall = next(f.id for f in m.films() if f.on_boundary and all(v.degree == 3 for v in f.vertices()))
    with pytest.raises(fm.T1Error, match=f"film {wall} is pinned .*container wall"):
        m.t1(wall)
    pinned_end = next(f.id for f in m.films() if not f.on_boundary and any(v.pinned for v in f.vertices()))
    with pytest.raises(fm.T1Error, match="pinned"):
        m.t1(pinned_end)
    with pytest.raises(fm.T1Error, match="does not exist"):
        m.t1(10**6)
    with pytest.raises(fm.T1Error, match="length"):
        m.t1(allowed_films(m)[0], length=-1.0)
    assert_unchanged(m, snap)


def three_sided_foam():
    # A triangle in the middle of a ring of six bubbles: its films belong to a 3-sided bubble.
    m = fm.voronoi_foam(400, seed=11)
    sides = m.bubble_sides()
    for b in np.flatnonzero(sides == 3):
        if not m.bubble(b).on_boundary and all(v.degree == 3 and not v.pinned for v in m.bubble(b).vertices()):
            return m, int(b)
    pytest.skip("no interior three-sided bubble in this foam")


def test_t1_on_a_film_of_a_three_sided_bubble_is_refused():
    m, b = three_sided_foam()
    snap = snapshot(m)
    f = m.bubble(b).films()[0].id
    with pytest.raises(fm.T1Error, match="three or fewer sides"):
        m.t1(f)
    assert_unchanged(m, snap)


def test_t2_removes_a_three_sided_bubble_into_a_vertex():
    m, b = three_sided_foam()
    nbrs = {n.id for n in m.bubble(b).neighbors()}
    sides = m.bubble_sides()
    total = np.nansum(m.bubble_areas())
    area_b = m.bubble_areas()[b]
    ev = m.t2(b)
    m.check(geometry=True)
    assert ev.bubble == b and set(ev.neighbors) == nbrs
    assert np.isnan(m.bubble_areas()[b])
    assert m.vertex(ev.vertex).degree == 3
    for n in nbrs:
        assert m.bubble_sides()[n] == sides[n] - 1
    # The container is unchanged, so the neighbours take up the vanished bubble's area exactly.
    assert area_b > 0
    assert np.nansum(m.bubble_areas()) == pytest.approx(total, rel=1e-12)
    maps = m.compact()
    m.check(geometry=True)
    assert maps["bubble"][b] == -1 and m.n_bubbles == 399


def test_t2_refused_on_a_bubble_that_is_not_three_sided():
    m = fm.voronoi_foam(100, seed=2)
    snap = snapshot(m)
    b = int(np.flatnonzero(m.bubble_sides() > 3)[0])
    with pytest.raises(fm.T1Error, match="not 3"):
        m.t2(b)
    assert_unchanged(m, snap)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), picks=st.lists(st.integers(0, 10**6), min_size=1, max_size=60))
def test_random_t1_sequences_keep_invariants_area_and_ids(seed, picks):
    m = fm.voronoi_foam(120, seed=seed % 17)
    total = m.bubble_areas().sum()
    ids = (m.vertex_ids().copy(), m.bubble_ids().copy(), m.film_ids().copy())
    for p in picks:
        films = allowed_films(m)
        if not films:
            break
        m.t1(films[p % len(films)])
        m.check()
    assert abs(m.bubble_areas().sum() / total - 1) < 1e-12
    for before, after in zip(ids, (m.vertex_ids(), m.bubble_ids(), m.film_ids()), strict=True):
        assert np.array_equal(before, after)


def test_batched_t1_matches_single_calls():
    m = fm.voronoi_foam(200, seed=3)
    c = m.copy()
    films = np.random.default_rng(0).integers(0, m.height.size, 300)
    done, quads = fm.t1_many(m, films)
    for f, d, q in zip(films, done, quads, strict=True):
        assert c.can_t1(int(f)) == d
        if d:
            ev = c.t1(int(f))
            assert tuple(q) == ev.lost + ev.gained
    for name in fm.FoamMesh.ARRAYS:
        assert np.array_equal(getattr(m, name), getattr(c, name)), name
    m.check()
