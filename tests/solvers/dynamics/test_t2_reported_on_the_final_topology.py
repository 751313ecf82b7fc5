"""``on_t2`` is called once the step's topology is final: after the T1s of the same step and its contact pass.

A state with a three-sided bubble whose films are below the T1 length (it vanishes by a T2) and, elsewhere,
a film below the T1 length that can flip (a T1): both happen in the first topology pass of the run. The
callback must see what the solver goes on from: no flippable film below the T1 length (every one flipped),
``check(geometry=True, near=t1_length)``, and the same topology as the mesh at the first step's ``on_step``.
Called in the old place (before the same step's T1s), it saw the short film still unflipped.
"""

import numpy as np
from foamtesting import three_sided

import foammesh as fm
from foammesh.topology import t1_code
from solvers import Params, relax
from solvers.dynamics.conserve import restore_areas
from solvers.dynamics.evolve import Evolver


def _short_flippable(m, p):
    """Films that can T1 and whose chord is below the T1 length."""
    out = []
    for f in m.film_ids():
        a, c = m.he_origin[2 * f], m.he_origin[2 * f + 1]
        code = t1_code(m.he_origin, m.he_next, m.he_prev, m.he_bubble, m.exterior, m.pinned, int(f))
        if code == 0 and np.hypot(*(m.xy[c] - m.xy[a])) < p.t1_length:
            out.append(int(f))
    return out


def test_on_t2_sees_the_steps_t1s_done():
    p = Params()
    m = fm.voronoi_foam(30, seed=3, boundary="free", lloyd=1, numbering="seeds")
    relax(m, method="continuation")
    b = 26
    m = three_sided(m, b)
    verts = [int(m.he_origin[h]) for h in m.bubble(b).halfedges()]
    nbrs = [int(m.he_bubble[h ^ 1]) for h in m.bubble(b).halfedges()]
    a0 = m.bubble_areas()
    c = m.xy[verts].mean(0)
    m.xy[verts] = c + 0.05e-3 / np.abs(m.xy[verts] - c).max() * (m.xy[verts] - c)  # films ~0.1 mm: a T2
    m.height[[int(h) >> 1 for h in m.bubble(b).halfedges()]] = 0.0
    restore_areas(m, nbrs, a0[nbrs], within=[b, *nbrs])
    m.gas[b] *= m.bubble_areas()[b] / a0[b]
    # A film far from the T2, of two interior bubbles, shrunk about its midpoint below the T1 length: a T1.
    near = {b, *nbrs}
    nb = m.n_bubble_slots
    far = [int(f) for f in m.film_ids() if m.can_t1(int(f))
           and not {int(m.he_bubble[2 * f]), int(m.he_bubble[2 * f + 1])} & near
           and max(m.he_bubble[2 * f], m.he_bubble[2 * f + 1]) < nb
           and not set(m.he_origin[[2 * f, 2 * f + 1]].tolist()) & set(verts)]  # fmt: skip
    ends = m.film_ends()[far]
    chord = np.hypot(*(m.xy[ends[:, 0]] - m.xy[ends[:, 1]]).T)
    f = far[int(np.argmin(chord))]
    v, w = m.he_origin[2 * f], m.he_origin[2 * f + 1]
    mid = (m.xy[v] + m.xy[w]) / 2
    around = sorted({int(m.he_bubble[h]) for u in (v, w) for h in m.vertex(int(u)).halfedges()})
    a1 = m.bubble_areas()
    for u in (v, w):
        m.xy[u] = mid + 0.03e-3 * (m.xy[u] - mid) / np.hypot(*(m.xy[u] - mid))
    m.height[f] = 0.0
    restore_areas(m, around, a1[around], within=around)  # the films re-bent: the bubbles keep their areas
    m.check(geometry=True)
    assert f in _short_flippable(m, p)  # the T1 waits for the same pass as the T2

    seen, steps = [], []

    def on_t2(ev2, t):
        seen.append((ev2.bubble, _short_flippable(m, p), m.he_origin.copy(), m.he_bubble.copy()))
        m.check(geometry=True, near=p.t1_length)

    def on_step(t):
        if not steps:
            steps.append((m.he_origin.copy(), m.he_bubble.copy()))

    ev = Evolver(m, p, on_t2=on_t2, on_step=on_step)
    ev.advance(0.0, 1e-3)
    assert [s[0] for s in seen] == [b] and ev.t1_count >= 1
    _, short, origin, face = seen[0]
    assert short == []  # every flippable short film had flipped when on_t2 was called
    np.testing.assert_array_equal(origin, steps[0][0])  # the topology the first step went on from
    np.testing.assert_array_equal(face, steps[0][1])
