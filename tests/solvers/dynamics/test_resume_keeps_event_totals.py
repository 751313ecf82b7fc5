"""A run resumed twice counts every T1 and T2 since its start: the totals are the sum over its pieces.

A 20-bubble free cluster whose central bubble grows by two bubble diameters in a 4 s cycle has
T1s in its first cycle (the first checkpoint) and more in the next ones. Each piece's own events
are its ``t1_log``; the run's total after each resume must be the previous total plus them.
"""

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.drive import RampHold
from solvers.dynamics.simulation import Simulation


def test_t1_and_t2_totals_survive_two_resumes(tmp_path):
    m = fm.voronoi_foam(20, seed=2, shape="disk", boundary="free")
    m.set_gas_from_pressure()
    relax(m, method="continuation")
    sim = Simulation(m, Params(), RampHold(period=4.0), radius_change=2.0, record_every=4.0, out=tmp_path,
                     progress=False, vtk=False)  # fmt: skip
    sim.run(1)
    first = len(sim.t1_log)
    sim.close()
    assert first >= 1 and sim.evolver.t1_count == first
    total, t2 = first, len(sim.t2_log)
    for _ in range(2):
        again = Simulation.resume(tmp_path, progress=False, vtk=False)
        assert again.evolver.t1_count == total and again.evolver.t2_count == t2
        again.run(1)
        total += len(again.t1_log)
        t2 = len(again.t2_log)  # the T2 log is carried whole through the checkpoint
        again.close()
        assert again.evolver.t1_count == total and again.evolver.t2_count == t2
    final = Simulation.resume(tmp_path, progress=False, vtk=False)
    assert final.evolver.t1_count == total > first
    assert final.trajectory().t1["film"].size == total  # the file's T1 table agrees
    final.close()
