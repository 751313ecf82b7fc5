"""A T2 in a permeable free cluster (the Simulation's gas exchange) conserves the gas: the vanishing edge
bubble's gas goes in equal shares to its neighbouring bubbles, none to the outside (which takes gas only
through its films), in the mesh and in the exchange's ledger alike, so the bubbles' total plus what the films
gave the air stays what the cluster started with, to 1e-12 relative, at the T2 and at the end of the run."""

import numpy as np

import foammesh as fm
from solvers import Params, RampHold, Simulation, relax
from solvers.dynamics.conserve import restore_areas


def _squeezed_edge_bubble():
    m = fm.voronoi_foam(30, seed=0, boundary="free", lloyd=1)
    relax(m)
    nb = m.n_bubble_slots
    for b in m.bubble_ids():
        he = list(m.bubble(int(b)).halfedges())
        if len(he) == 3 and sum(m.he_bubble[h ^ 1] >= nb for h in he) == 1:
            break
    else:
        raise AssertionError("no three-sided bubble with a film on the outside")
    b = int(b)
    verts = [int(m.he_origin[h]) for h in he]
    nbrs = [int(m.he_bubble[h ^ 1]) for h in he]
    inner = [k for k in nbrs if k < nb]
    a_start = m.bubble_areas()
    c = m.xy[verts].mean(0)
    m.xy[verts] = c + 0.05e-3 / np.abs(m.xy[verts] - c).max() * (m.xy[verts] - c)  # films ~0.1 mm
    m.height[[int(h) >> 1 for h in he]] = 0.0
    # The neighbours get their areas back and the small bubble its pressure, so the run starts near rest.
    assert restore_areas(m, inner, a_start[inner], within=[b, *nbrs]) < 1e-12
    m.gas[b] *= m.bubble_areas()[b] / a_start[b]
    return m, b, nbrs


def test_a_t2_on_a_free_edge_keeps_the_gas_in_the_bubbles():
    m, b, nbrs = _squeezed_edge_bubble()
    nb = m.n_bubble_slots
    inner = [k for k in nbrs if k < nb]
    assert len(inner) == 2  # the third neighbour is the outside
    params = Params(permeability=1e-2)
    gas0 = m.gas[:nb].sum()
    sim = Simulation(m, params, RampHold(period=0.4), fraction=0.0, record_every=0.1, vtk=False, progress=False)
    assert b not in sim.drive.bubbles and not set(inner) & set(sim.drive.bubbles)
    ex = sim.exchange
    seen = []
    on_t2 = sim._on_t2

    def watch(ev, t):
        before = m.gas.copy()  # the evolver has handed the gas over in the mesh
        on_t2(ev, t)
        ledger = np.zeros(m.gas.size)
        ex.gas_at(t, ledger)
        seen.append((ev, t, before, ledger, ex.outside + (t - ex.t_ref) * ex.rate_out))

    sim.evolver.on_t2 = watch
    sim.run(1)
    assert [s[0].bubble for s in seen] == [b]
    _, t, mesh_gas, ledger, outside = seen[0]
    live = np.flatnonzero(m.b_halfedge[:nb] >= 0)
    assert mesh_gas[b] == 0.0 and ledger[b] == 0.0
    np.testing.assert_allclose(ledger[live], mesh_gas[live], rtol=1e-12, atol=0)
    assert abs(mesh_gas[live].sum() + outside - gas0) <= 1e-12 * gas0
    end = m.gas[:nb][live].sum() + ex.outside + (sim.t - ex.t_ref) * ex.rate_out
    assert ex.outside > 0  # the edge films gave the air some gas meanwhile
    assert abs(end - gas0) <= 1e-12 * gas0
    m.check(geometry=True, near=sim.params.t1_length)
