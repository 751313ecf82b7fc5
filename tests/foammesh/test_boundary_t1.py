"""Boundary T1s in free clusters: the outside is one of the four faces, and a second T1 undoes the first.

The allowed films are checked against an independent statement of the rules
(faces read off the vertex fans through the handles), and random sequences of
T1s, boundary ones included, keep every invariant, the element counts and ids,
and are undone exactly by the same T1s in reverse order.
"""

import numpy as np
import pytest
from foamtesting import assert_unchanged, snapshot
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import Voronoi

import foammesh as fm

CONNECTIVITY = ("he_origin", "he_next", "he_prev", "he_bubble")


def hex_cluster(rows, seed, spacing=5e-3):
    """Free cluster of the Voronoi cells of a hexagonal lattice, seeds moved by up to a quarter spacing."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(-2, rows + 2), np.arange(-2, rows + 2), indexing="ij")
    pts = np.column_stack([(i + 0.5 * (j % 2)).ravel(), (j * np.sqrt(3) / 2).ravel()]) * spacing
    r = 0.25 * spacing * np.sqrt(rng.random(len(pts)))
    phi = 2 * np.pi * rng.random(len(pts))
    pts += np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    vor = Voronoi(pts)
    inner = np.flatnonzero(((i >= 0) & (i < rows) & (j >= 0) & (j < rows)).ravel())
    polys = [vor.vertices[vor.regions[vor.point_region[k]]] for k in inner]
    return fm.from_polygons(polys, boundary="free")


def faces_at(m, v):
    return {int(m.he_bubble[h]) for h in m.vertex(v).halfedges()}


def expected_allowed(m, f):
    """The T1 rules stated once more, from the handles: a film and the four faces around it."""
    fl = m.film(f)
    a, b = (v.id for v in fl.vertices())
    if m.pinned[a] or m.pinned[b] or m.vertex(a).degree != 3 or m.vertex(b).degree != 3:
        return False
    L, R = fl.faces()
    ends = [faces_at(m, v) - {L, R} for v in (a, b)]
    if any(len(e) != 1 for e in ends):
        return False
    C, D = ends[0].pop(), ends[1].pop()
    four = (L, R, C, D)
    if len(set(four)) != 4 or sum(bool(m.exterior[x]) for x in four) > 1:
        return False
    sides = m.bubble_sides()
    if any(not m.exterior[x] and sides[x] < 4 for x in (L, R)):
        return False
    shared = {frozenset(p) for p in m.he_bubble.reshape(-1, 2)[m.film_ids()].tolist()}
    return frozenset((C, D)) not in shared


def boundary_kind(m, f):
    """'leave' for a film on the outside, 'join' for one with an end on it, None otherwise."""
    if m.film(f).on_boundary:
        return "leave"
    if any(v.on_boundary for v in m.film(f).vertices()):
        return "join"
    return None


def euler(m):
    return m.n_vertices - m.n_films + m.n_bubbles + m.exterior_ids().size


@pytest.mark.parametrize("make", [lambda: fm.voronoi_foam(60, seed=4, boundary="free"), lambda: hex_cluster(6, 2)])
def test_allowed_films_are_exactly_those_the_rules_allow(make):
    m = make()
    got = {f: m.can_t1(int(f)) for f in m.film_ids()}
    assert got == {f: expected_allowed(m, int(f)) for f in m.film_ids()}
    kinds = {boundary_kind(m, int(f)) for f, ok in got.items() if ok}
    assert kinds == {None, "leave", "join"}


def test_a_bubble_leaves_the_boundary_and_its_neighbours_along_it_meet():
    m = fm.voronoi_foam(60, seed=4, boundary="free")
    (out,) = m.exterior_ids()
    f = next(int(f) for f in m.film_ids() if boundary_kind(m, int(f)) == "leave" and m.can_t1(int(f)))
    before = m.copy()
    ev = m.t1(f, length=0.2 * before.film(f).length)
    m.check()
    L = next(x for x in ev.lost if x != out)
    C, D = ev.gained
    assert out in ev.lost and out not in ev.gained and not m.exterior[C] and not m.exterior[D]
    assert before.bubble(L).on_boundary and not m.bubble(L).on_boundary
    assert set(m.film(f).faces()) == {C, D}
    ds = m.bubble_sides() - before.bubble_sides()
    assert (ds[L], ds[C], ds[D]) == (-1, 1, 1) and m.bubble_sides()[L] >= 3
    assert (m.he_bubble == out).sum() == (before.he_bubble == out).sum() - 1
    # One end stays on the boundary between C and D; the other is interior, where L, C, D meet.
    fans = sorted((faces_at(m, v.id) for v in m.film(f).vertices()), key=lambda s: out in s)
    assert fans == [{L, C, D}, {C, D, out}]
    assert euler(m) == euler(before) == 2


def test_a_bubble_joins_the_boundary_and_the_second_t1_restores_the_first():
    m = fm.voronoi_foam(60, seed=4, boundary="free")
    (out,) = m.exterior_ids()
    joins = [int(f) for f in m.film_ids() if boundary_kind(m, int(f)) == "join" and m.can_t1(int(f))]
    assert len(joins) >= 5
    for f in joins:
        c = m.copy()
        ev = c.t1(f)
        c.check()
        (X,) = set(ev.gained) - {out}
        assert out in ev.gained and not m.bubble(X).on_boundary and c.bubble(X).on_boundary
        assert all(not c.exterior[x] for x in ev.lost)
        assert boundary_kind(c, f) == "leave" and c.can_t1(f)
        back = c.t1(f)
        assert set(back.lost) == set(ev.gained) and set(back.gained) == set(ev.lost)
        for name in CONNECTIVITY:
            assert np.array_equal(getattr(c, name), getattr(m, name)), (f, name)
        assert c.xy == pytest.approx(m.xy, abs=1e-17)


def test_a_film_with_both_ends_on_the_outside_is_refused_and_nothing_changes():
    # Three squares in a row: each inner film joins two bubbles and has the outside at both ends.
    sq = [[(k, 0), (k + 1, 0), (k + 1, 1), (k, 1)] for k in range(3)]
    m = fm.from_polygons(np.array(sq, dtype=float) * 1e-3, boundary="free")
    inner = [f.id for f in m.films() if not f.on_boundary]
    assert len(inner) == 2
    snap = snapshot(m)
    for f in inner:
        with pytest.raises(fm.T1Error, match=f"film {f} are the outside .*cut the cluster"):
            m.t1(f)
    assert not any(fm.t1_many(m, np.array(inner))[0])
    assert_unchanged(m, snap)


def test_batched_boundary_t1s_match_single_calls():
    m = hex_cluster(6, 5)
    c = m.copy()
    films = np.random.default_rng(1).integers(0, m.height.size, 200)
    done, quads = fm.t1_many(m, films)
    n_ext = 0
    for f, d, q in zip(films, done, quads, strict=True):
        assert c.can_t1(int(f)) == d
        if d:
            ev = c.t1(int(f))
            assert tuple(q) == ev.lost + ev.gained
            n_ext += int(c.exterior[list(q)].any())
    assert n_ext > 0
    for name in fm.FoamMesh.ARRAYS:
        assert np.array_equal(getattr(m, name), getattr(c, name)), name
    m.check()


@settings(max_examples=20, deadline=None)
@given(
    hexagonal=st.booleans(),
    seed=st.integers(0, 7),
    picks=st.lists(st.tuples(st.booleans(), st.integers(0, 10**6)), min_size=1, max_size=40),
)
def test_random_t1_sequences_on_free_clusters_keep_invariants_and_undo_exactly(hexagonal, seed, picks):
    m = hex_cluster(5, seed) if hexagonal else fm.voronoi_foam(40, seed=seed, boundary="free")
    start = m.copy()
    counts = (m.n_vertices, m.n_films, m.n_bubbles, euler(m))
    ids = (m.vertex_ids().copy(), m.film_ids().copy(), m.bubble_ids().copy(), m.exterior_ids().copy())
    done = []
    for on_boundary, p in picks:
        ok = [
            int(f) for f in m.film_ids() if m.can_t1(int(f)) and (boundary_kind(m, int(f)) is not None) == on_boundary
        ]
        refused = [int(f) for f in m.film_ids() if not m.can_t1(int(f))]
        if refused:
            snap = snapshot(m)
            with pytest.raises(fm.T1Error, match=f"film {refused[p % len(refused)]}"):
                m.t1(refused[p % len(refused)])
            assert_unchanged(m, snap)
        if not ok:
            continue
        f = ok[p % len(ok)]
        m.t1(f)
        m.check()
        done.append(f)
    assert (m.n_vertices, m.n_films, m.n_bubbles, euler(m)) == counts == counts[:3] + (2,)
    for before, after in zip(ids, (m.vertex_ids(), m.film_ids(), m.bubble_ids(), m.exterior_ids()), strict=True):
        assert np.array_equal(before, after)
    for f in reversed(done):
        m.t1(f)
    for name in CONNECTIVITY:
        assert np.array_equal(getattr(m, name), getattr(start, name)), name
    assert m.xy == pytest.approx(start.xy, abs=1e-15)
