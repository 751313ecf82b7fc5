"""Topology changes during a run: T1s move films, not gas; a bubble deflated to nothing leaves by T1s and a T2."""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, Simulation, relax
from solvers.dynamics.conserve import restore_areas
from solvers.dynamics.drive import RampHold
from solvers.dynamics.evolve import Evolver


@pytest.fixture(scope="module")
def relaxed():
    m = fm.voronoi_foam(30, seed=3, boundary="free", lloyd=1, numbering="seeds")
    relax(m, method="continuation")
    return m


def _interior_films(m):
    nb = m.n_bubble_slots
    return [int(f) for f in m.film_ids() if m.he_bubble[2 * f] < nb and m.he_bubble[2 * f + 1] < nb and m.can_t1(f)]


def test_restore_areas_undoes_the_area_a_t1_moves(relaxed):
    m = relaxed.copy()
    f = _interior_films(m)[0]
    before = m.bubble_areas()
    ev = m.t1(f, length=3e-4)
    xy = m.xy.copy()
    faces = [b for b in (*ev.lost, *ev.gained) if b < m.n_bubble_slots]
    moved = np.abs(m.bubble_areas()[faces] / before[faces] - 1).max()
    assert moved > 1e-5  # the T1 itself does move area (else this test checks nothing)
    err = restore_areas(m, faces, before[faces])
    assert err < 1e-12
    assert np.abs(m.bubble_areas()[faces] / before[faces] - 1).max() < 1e-12
    assert np.array_equal(m.xy, xy, equal_nan=True)  # only heights change
    m.check(geometry=True)


def test_a_deflated_bubble_loses_sides_by_t1_then_vanishes_by_t2(relaxed):
    m = relaxed.copy()
    b = 26
    assert m.bubble(b).n_sides == 4 and not m.bubble(b).on_boundary
    n_bubbles, g0 = m.n_bubbles, m.gas[b]
    others = [k for k in range(m.n_bubble_slots) if k != b and m.b_halfedge[k] >= 0]
    a0 = m.bubble_areas()[others]

    def gas_at(t, gas):
        gas[b] = g0 * max(1e-3, 1 - t / 4)

    t1s, t2s = [], []
    ev = Evolver(m, Params(), gas_at, on_t1=lambda e, t: t1s.append(e), on_t2=lambda e, t: t2s.append((t, e)),
                 prescribed=[b])  # fmt: skip
    ev.advance(0.0, 5.0)
    assert len(t1s) >= 1  # four sides -> three
    assert len(t2s) == 1 and t2s[0][1].bubble == b
    assert m.b_halfedge[b] < 0 and m.n_bubbles == n_bubbles - 1
    m.check(geometry=True)  # includes Euler's formula for the new topology
    # The other bubbles kept their gas, so their areas barely moved (pressures change by ~Laplace, 1e-4 atm).
    assert np.abs(m.bubble_areas()[others] / a0 - 1).max() < 1e-3


def test_a_t2_is_logged_and_survives_a_checkpoint(relaxed, tmp_path):
    m = relaxed.copy()
    sim = Simulation(m, Params(), RampHold(period=8.0, ramp_fraction=0.5), active=[26], fraction=-0.999,
                     out=tmp_path, progress=False, record_every=0.5)  # fmt: skip
    traj = sim.run(1)
    sim.close()
    assert [r.event.bubble for r in sim.t2_log] == [26]
    rec = sim.t2_log[0]
    assert 0 < rec.time < 4.0 and rec.cycle == 0 and rec.phase == sim.drive.phase(rec.time)
    assert np.isnan(traj.bubble_area[-1, 26])
    again = Simulation.resume(tmp_path, progress=False)
    assert [(r.time, r.event.bubble, r.event.neighbors) for r in again.t2_log] == [
        (rec.time, rec.event.bubble, rec.event.neighbors)
    ]
    again.close()
