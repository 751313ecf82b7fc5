"""A doomed bubble's removal: sides - 3 T1s and a T2, or refused with the mesh left as it was, bit for bit."""

import numpy as np
import pytest

import foammesh as fm
from foammesh import T1Error
from solvers import Params
from solvers.dynamics.vanish import vanish

P = Params()


def _counting_t1s(m):
    """Count the T1s done on ``m`` (the refusals below must come after some, so their undo is tested)."""
    calls = []
    t1 = m.t1

    def counted(f, length=None):
        ev = t1(f, length=length)
        calls.append(ev)
        return ev

    m.t1 = counted
    return calls


@pytest.mark.parametrize("seed", [1, 2])
def test_a_refused_removal_leaves_every_array_as_it_was(seed):
    m = fm.voronoi_foam(40, seed=seed, boundary="pinned")
    wall = [int(b) for b in m.bubble_ids() if m.pinned[m.he_origin[list(m.bubble(int(b)).halfedges())]].any()]
    after_t1s = 0
    for b in wall:
        mesh = m.copy()
        calls = _counting_t1s(mesh)
        before = {n: getattr(mesh, n).copy() for n in fm.FoamMesh.ARRAYS}
        with pytest.raises(T1Error):  # a wall bubble's pinned vertices cannot merge (T2) nor flip (T1)
            vanish(mesh, b, P.t1_length, P.t1_new_length)
        for n, a in before.items():
            assert np.array_equal(getattr(mesh, n), a, equal_nan=True), (b, n)
        after_t1s += bool(calls)
    assert after_t1s >= 5  # most were refused after T1s of their free films: those were undone too


def test_an_interior_bubble_leaves_by_sides_minus_three_t1s_and_a_t2():
    m = fm.voronoi_foam(60, seed=4, boundary="free")
    nb = m.n_bubble_slots
    done = 0
    for b in m.bubble_ids():
        b = int(b)
        he = np.fromiter(m.bubble(b).halfedges(), dtype=np.int64)
        if (m.he_bubble[he ^ 1] >= nb).any() or he.size < 5:  # interior, and a T1 or more to go
            continue
        mesh = m.copy()
        neighbours = set(mesh.he_bubble[he ^ 1].tolist())
        gas = float(mesh.gas[b])
        t1s, left, t2 = vanish(mesh, b, P.t1_length, P.t1_new_length)
        assert len(t1s) == he.size - 3
        assert left == gas  # the squeeze and the T1s move no gas
        assert mesh.b_halfedge[b] < 0 and mesh.n_bubbles == m.n_bubbles - 1
        assert set(t2.neighbors) <= neighbours  # a T1 of one of its films takes a neighbour off it, adds none
        mesh.check()
        done += 1
        if done == 5:
            break
    assert done == 5
