"""The step the solver carries across a T1 starts from the T1 transient's own scale, in every segment of the drive.

A T1 drops the accepted step 10^2-10^3 fold (the new film's vertices start far from their 120 degrees and the
foam around relaxes from there: the steps then grow as ~0.1-0.3 of the time since the T1). Kept at the step
before the T1, Newton's iteration fails again and again, halving it each time at the cost of a Jacobian and
several factorisations. The carry starts from twice the first step the last T1's transient allowed; that scale
is the T1's (1-5e-4 s from 10^2 to 10^4 bubbles), not the segment's, so it is kept across the drive's corners:
before, the first T1 after each corner paid 6-9 failed attempts (this foam: 8 and 9 at t = 11.5 s and 13.3 s).
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, Simulation, relax
from solvers.dynamics.bdf import FoamBDF
from solvers.dynamics.drive import RampHold
from solvers.dynamics.evolve import Evolver


@pytest.fixture(scope="module")
def start():
    m = fm.voronoi_foam(100, seed=0, shape="disk", boundary="free", lloyd=2)
    relax(m, method="continuation")
    return m


def test_no_newton_collapse_after_a_t1_in_any_segment(start, monkeypatch):
    carries: list[list[float]] = []  # per carry: time, step before it, attempts rejected until the next accepted step
    solver_of: dict[str, FoamBDF] = {}
    carry, step = Evolver._carry, FoamBDF._step_impl

    def on_carry(self, solver):
        carries.append([solver.t, solver.h_abs, solver.rejected, -1.0])
        solver_of["live"] = solver
        return carry(self, solver)

    def on_step(self):
        out = step(self)
        if out[0] and carries and carries[-1][3] < 0 and solver_of.get("live") is self:
            carries[-1][2] = self.rejected - carries[-1][2]
            carries[-1][3] = self.h_abs
        return out

    monkeypatch.setattr(Evolver, "_carry", on_carry)
    monkeypatch.setattr(FoamBDF, "_step_impl", on_step)
    m = start.copy()
    gas0 = m.gas.copy()
    sim = Simulation(m, Params(), RampHold(period=16.0, ramp_fraction=0.25), radius_change=2.5, record_every=4.0,
                     vtk=False, progress=False)  # fmt: skip
    sim.run(1)
    done = [c for c in carries if c[3] > 0]
    segments = {int(t // 4.0) for t, *_ in done}
    assert len(sim.t1_log) >= 20 and len(segments) >= 3  # T1s after at least two of the drive's corners
    rejected = np.array([c[2] for c in done])
    # The run's first T1 starts from the estimate; every later one, in whatever segment, from the last transient.
    assert rejected[1:].max() <= 3, [(round(c[0], 3), int(c[2])) for c in done if c[2] > 3]
    assert rejected[0] <= 5
    # The same physics: the passive gas to round-off, no films crossed.
    act = np.zeros(gas0.size, dtype=bool)
    act[sim.active] = True
    keep = ~act & (gas0 > 0)
    assert np.abs(m.gas[keep] / gas0[keep] - 1).max() < 1e-12
    m.check(geometry=True, near=sim.params.t1_length)
