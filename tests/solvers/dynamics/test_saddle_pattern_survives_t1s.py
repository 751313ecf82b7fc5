"""A layout that keeps the previous topology's pattern assembles the same matrix as one built afresh.

After T1s on films the previous pattern reserved room for (its ``spare`` films), the
kept pattern (and PARDISO analysis) must hold exactly the new topology's augmented
matrix: every entry of a layout built from scratch for the new topology, and zeros
elsewhere; a T1 the pattern did not reserve must give a new pattern.
"""

import numpy as np
import scipy.sparse as sp

import foammesh as fm
from solvers import Params
from solvers.dynamics.newton_blocks import ScaledFoam


def matrix(foam):
    lay = foam.lay
    _, data, *_ = foam.assemble(np.zeros(lay.nb))
    k = sp.csr_matrix((data, lay.indices, lay.indptr), shape=(lay.size, lay.size))
    k.eliminate_zeros()
    return k


def test_kept_pattern_assembles_the_fresh_matrix():
    m = fm.voronoi_foam(60, seed=2, boundary="free")
    m.height[m.film_ids()] = 2e-4 * np.sin(np.arange(m.film_ids().size))  # curved films
    p = Params()
    nxt, org = m.he_next, m.he_origin
    spare: list[int] = []
    used: set[int] = set()
    for f in (int(f) for f in m.film_ids() if m.can_t1(int(f))):
        g1, g3 = nxt[2 * f + 1], nxt[2 * f]  # a neighbour film at each end, and the next ones around
        near = {int(org[2 * f]), int(org[2 * f + 1])} | {int(org[g ^ 1]) for g in (g1, nxt[g1 ^ 1], g3, nxt[g3 ^ 1])}
        if not near & used:  # T1 neighbourhoods apart: one T1 does not move another's neighbour films
            spare.append(f)
            used |= near
    assert len(spare) >= 4
    spare, other = spare[:3], spare[3]
    old = ScaledFoam(m, p, np.zeros(2), 1.0, None)
    old.lay = type(old.lay)(m, spare=np.array(spare))
    for f in spare:
        m.t1(f)
    new = ScaledFoam(m, p, np.zeros(2), 1.0, None, previous=old)
    assert new.lay.reused
    fresh = ScaledFoam(m, p, np.zeros(2), 1.0, None)
    fresh.lay = type(fresh.lay)(m)
    assert not fresh.lay.reused
    assert abs(matrix(new) - matrix(fresh)).max() == 0.0
    assert matrix(new).nnz == matrix(fresh).nnz > 0
    if m.can_t1(other):
        m.t1(other)
        again = ScaledFoam(m, p, np.zeros(2), 1.0, None, previous=new)
        assert not again.lay.reused  # no room was reserved for this T1
        fresh = ScaledFoam(m, p, np.zeros(2), 1.0, None)
        assert abs(matrix(again) - matrix(fresh)).max() == 0.0
