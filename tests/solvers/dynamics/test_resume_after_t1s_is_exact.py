"""A run resumed from a checkpoint written after dozens of T1s (the solver carried across them, with
inherited fill-reducing orders) ends bit for bit where the uninterrupted run does, T1s after the checkpoint
included: every mesh array equal, the same T1 count."""

import shutil

import numpy as np

import foammesh as fm
from solvers import Params, Simulation, relax
from solvers.dynamics.drive import RampHold


def test_resume_after_t1s_repeats_the_run_bit_for_bit(tmp_path):
    m = fm.voronoi_foam(60, seed=0, shape="disk", boundary="free", lloyd=2)
    relax(m, method="continuation")
    out = tmp_path / "run"
    sim = Simulation(m, Params(), RampHold(period=16.0, ramp_fraction=0.25), radius_change=3.0, out=out,
                     record_every=4.0, vtk=False, progress=False)  # fmt: skip

    def at_cycle(s):
        if s.cycles_done == 1:
            shutil.copytree(out, tmp_path / "mid")
            at_cycle.t1 = s.evolver.t1_count

    sim.run(2, on_cycle=at_cycle)
    sim.close()
    assert at_cycle.t1 >= 10 and sim.evolver.t1_count > at_cycle.t1  # T1s before and after the checkpoint
    assert sim.evolver.stats.carries > 0
    again = Simulation.resume(tmp_path / "mid", progress=False, vtk=False)
    again.run(1)
    again.close()
    assert again.evolver.t1_count == sim.evolver.t1_count
    for k in fm.FoamMesh.ARRAYS:
        assert np.array_equal(getattr(m, k), getattr(again.mesh, k), equal_nan=True), k
