"""A T2 in the drive-only dynamics (films impermeable) loses no gas: the vanishing bubble's gas goes in equal
shares to its neighbouring bubbles, the bubbles' total gas is conserved to round-off, each neighbour's area
after the T2 is its area before plus an equal share of the vanished one's, no other bubble's area moves, and
the mesh passes ``check(geometry=True)``."""

import numpy as np
from foamtesting import three_sided

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.conserve import restore_areas
from solvers.dynamics.evolve import Evolver


def test_a_t2_hands_the_gas_and_area_to_the_neighbours():
    m = fm.voronoi_foam(30, seed=3, boundary="free", lloyd=1, numbering="seeds")
    relax(m, method="continuation")
    b = 26
    assert m.bubble(b).n_sides == 4 and not m.bubble(b).on_boundary
    m = three_sided(m, b)
    assert m.bubble(b).n_sides == 3
    verts = [int(m.he_origin[h]) for h in m.bubble(b).halfedges()]
    nbrs = [int(m.he_bubble[h ^ 1]) for h in m.bubble(b).halfedges()]
    a_start = m.bubble_areas()
    c = m.xy[verts].mean(0)
    m.xy[verts] = c + 0.05e-3 / np.abs(m.xy[verts] - c).max() * (m.xy[verts] - c)  # films ~0.1 mm
    m.height[[int(h) >> 1 for h in m.bubble(b).halfedges()]] = 0.0
    # The neighbours get their areas back and the small bubble its pressure, so the run starts near rest.
    assert restore_areas(m, nbrs, a_start[nbrs], within=[b, *nbrs]) < 1e-12
    m.gas[b] *= m.bubble_areas()[b] / a_start[b]
    chords = [np.hypot(*(m.xy[int(m.he_origin[h ^ 1])] - m.xy[int(m.he_origin[h])])) for h in m.bubble(b).halfedges()]
    assert min(chords) < Params().t1_length  # the T2 happens at the start of the run
    nb = m.n_bubble_slots
    live = m.b_halfedge[:nb] >= 0
    gas0 = m.gas[:nb][live].sum()
    g0, a0 = m.gas.copy(), m.bubble_areas()
    assert all(k < nb for k in nbrs)
    seen = []

    def on_t2(ev, t):
        seen.append((ev, m.gas.copy(), m.bubble_areas()))
        m.check(geometry=True)

    ev = Evolver(m, Params(), on_t2=on_t2)
    ev.advance(0.0, 0.05)
    assert len(seen) == 1 and seen[0][0].bubble == b
    _, g1, a1 = seen[0]
    assert g1[b] == 0.0
    share_g, share_a = g0[b] / 3, a0[b] / 3
    assert share_g > 0
    for k in nbrs:
        assert abs(g1[k] - (g0[k] + share_g)) <= 1e-15 * g0[k]
        assert abs(a1[k] / (a0[k] + share_a) - 1) < 1e-12
    others = np.setdiff1d(np.flatnonzero(live), [b, *nbrs])
    assert np.abs(a1[others] / a0[others] - 1).max() < 1e-12
    live1 = m.b_halfedge[:nb] >= 0
    assert abs(m.gas[:nb][live1].sum() / gas0 - 1) < 1e-12
    m.check(geometry=True)
