"""Films on a container wall, or ending on it, never T1: a T1 does not move a pinned vertex.

The rules read the pinned flags, not ``mesh.boundary``: once the wall vertices
are released, the same films T1 as a free cluster's boundary films do.
"""

import numpy as np
import pytest
from foamtesting import assert_unchanged, snapshot

import foammesh as fm


def test_films_on_or_at_the_wall_are_refused_naming_the_wall_and_nothing_changes():
    m = fm.voronoi_foam(80, seed=3)
    assert m.boundary == "pinned"
    snap = snapshot(m)
    at_wall = [f.id for f in m.films() if any(v.pinned for v in f.vertices())]
    on_wall = [f for f in at_wall if m.film(f).on_boundary]
    to_wall = [f for f in at_wall if not m.film(f).on_boundary and all(v.degree == 3 for v in m.film(f).vertices())]
    assert on_wall and to_wall
    for f in on_wall + to_wall:
        with pytest.raises(fm.T1Error, match=f"film {f} is (pinned|not trivalent)"):
            m.t1(f)
    for f in to_wall:
        with pytest.raises(fm.T1Error, match=f"film {f} is pinned .*container wall"):
            m.t1(f)
    assert not fm.t1_many(m, np.array(at_wall))[0].any()
    assert_unchanged(m, snap)
    # Films away from the wall still T1.
    assert any(m.can_t1(f.id) for f in m.films() if not any(v.pinned for v in f.vertices()))


def test_released_wall_vertices_t1_as_a_free_cluster():
    m = fm.voronoi_foam(80, seed=3)
    m.pinned[:] = False
    (out,) = m.exterior_ids()
    wall = [f.id for f in m.films() if f.on_boundary and m.can_t1(f.id)]
    assert wall
    ev = m.t1(wall[0])
    m.check()
    assert out in ev.lost
