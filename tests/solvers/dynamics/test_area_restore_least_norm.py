"""Restoring areas after a batch of T1s: the least-norm height change, block by block, is the whole system's.

The independent truth is the dense SVD least-norm least-squares solution of the whole
system (``numpy.linalg.lstsq``); the law is that the areas of the bubbles around a batch
of T1s come back to their values before it while no other bubble's area moves.
"""

import numpy as np
import pytest

import foammesh as fm
from solvers.dynamics import conserve


def _system(rng, blocks):
    """Films (columns) between bubbles (rows): each block a chain of ``k`` bubbles, ``closed`` if no film
    leaves it (its rows then sum to zero)."""
    r0, r1, start = [], [], 0
    for k, closed in blocks:
        for _ in range(3 * k):
            a, b = rng.integers(start, start + k, 2)
            if a == b:
                b = start + (a - start + 1) % k
            r0.append(a)
            r1.append(b)
        for a in range(start, start + k - 1):  # connected
            r0.append(a)
            r1.append(a + 1)
        if not closed:
            r0.append(start)
            r1.append(-1)
        start += k
    r0, r1 = np.array(r0), np.array(r1)
    perm = rng.permutation(r0.size)
    return start, r0[perm], r1[perm], rng.uniform(0.1, 2.0, r0.size)


@pytest.mark.parametrize("dense_rows", [400, 5])
def test_blockwise_least_norm_equals_whole_system_lstsq(monkeypatch, dense_rows):
    monkeypatch.setattr(conserve, "DENSE_ROWS", dense_rows)  # 5: every block but the small ones goes sparse
    rng = np.random.default_rng(3)
    m, r0, r1, v = _system(rng, [(12, False), (30, True), (3, False), (20, True)])
    rhs = rng.normal(size=m)
    a = np.zeros((m, r0.size))
    a[r0[r0 >= 0], np.flatnonzero(r0 >= 0)] = v[r0 >= 0]
    a[r1[r1 >= 0], np.flatnonzero(r1 >= 0)] -= v[r1 >= 0]
    truth = np.linalg.lstsq(a, rhs, rcond=None)[0]
    x = conserve._min_norm(conserve._blocks(m, r0, r1), r0, r1, v, rhs)
    assert len(conserve._blocks(m, r0, r1)) == 4
    np.testing.assert_allclose(x, truth, rtol=0, atol=1e-12 * np.abs(truth).max())


def test_batch_of_t1s_restores_every_area_and_moves_no_other():
    m = fm.voronoi_foam(600, seed=2, boundary="free", lloyd=1)
    before = m.bubble_areas()
    rng = np.random.default_rng(1)
    touched, quads, done = set(), set(), 0
    for f in rng.permutation(m.film_ids()):
        if done == 20:
            break
        if m.he_origin[2 * f] >= 0 and m.can_t1(int(f)):
            ev = m.t1(int(f), length=0.3e-3)
            touched.update(int(b) for b in ev.bubbles if 0 <= b < m.n_bubble_slots)
            quads.update(int(b) for b in ev.bubbles)
            done += 1
    faces = sorted(touched)
    moved = m.bubble_areas()
    assert np.max(np.abs(moved[faces] - before[faces]) / before[faces]) > 1e-3  # the T1s did move area
    h0 = m.height.copy()
    err = conserve.restore_areas(m, faces, before[faces], within=sorted(quads))
    after = m.bubble_areas()
    assert err <= 1e-12
    np.testing.assert_allclose(after[faces], before[faces], rtol=1e-12, atol=0)
    # Only films with both sides among the bubbles of the batch, their neighbours and the T1s' faces bend:
    # every other bubble keeps its area to round-off.
    bent = np.flatnonzero(m.height != h0)
    near = np.unique(m.he_bubble.reshape(-1, 2)[bent])
    others = np.setdiff1d(m.bubble_ids(), near)
    assert others.size > 200
    np.testing.assert_allclose(after[others], moved[others], rtol=1e-14, atol=0)
    m.check()
