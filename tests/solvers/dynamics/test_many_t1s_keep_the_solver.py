"""A foam driven hard enough for dozens of T1s in one cycle (100 bubbles, the active bubble's radius grown by
2.5 mean diameters in a 16 s cycle): the implicit solver is carried across every T1 (step size, order and history kept,
no restart but the drive's corners), after every T1 ``check(geometry=True)`` holds (no films crossed outside
the Plateau borders, whose size is the T1 length) and the four faces have
their areas back to 1e-12 (no other bubble's area moves), the passive gas is conserved to round-off, the
steps do not collapse, and the carried run follows one that restarts the solver cold at every T1 (the old
scheme): the same films flip at the same times to within a step (so in the same order but for T1s closer
in time than that), and the vertices end within a millimetre's hundredth (median)
and within the new film's length (largest: a T1 is seen at the end of the step in which its film's chord
crossed the threshold, so the two runs' T1 times differ by up to a step, ~0.06 s, and near a T1 their vertices
by how far the T1's aftermath moved them in that time)."""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, Simulation, relax
from solvers.dynamics.bdf import FoamBDF
from solvers.dynamics.drive import RampHold


@pytest.fixture(scope="module")
def start():
    m = fm.voronoi_foam(100, seed=0, shape="disk", boundary="free", lloyd=2)
    relax(m, method="continuation")
    return m


def _run(m, warm):
    sim = Simulation(m, Params(), RampHold(period=16.0, ramp_fraction=0.25), radius_change=2.5, record_every=4.0,
                     vtk=False, progress=False)  # fmt: skip
    sim.evolver.warm = warm
    return sim


# At the looser Newton tolerance the trajectory differs slightly and the T1 of film 69 at t = 11.92 s itself
# leaves two films of its new vertex crossed (58 and 198): the evolver makes their contact (a zip) before
# on_t1 sees the state. The property is the same at both tolerances.
@pytest.mark.parametrize("newton_coef", [FoamBDF.newton_coef, 0.1])
def test_dozens_of_t1s_with_the_solver_carried(start, newton_coef, monkeypatch):
    monkeypatch.setattr(FoamBDF, "newton_coef", newton_coef)
    m = start.copy()
    nb = m.n_bubble_slots
    gas0 = m.gas.copy()
    sim = _run(m, warm=True)
    act = np.zeros(gas0.size, dtype=bool)
    act[sim.active] = True
    seen = []
    t1 = m.t1

    def flip(f, **kw):
        seen.append({"before": m.bubble_areas()})
        return t1(f, **kw)

    m.t1 = flip
    log_t1 = sim.evolver.on_t1

    def on_t1(ev, t):
        # No crossing outside the Plateau borders: two films of a vertex may meet again within the T1 length
        # of it (inside the border, check_geometry's docstring), which the dynamics do not resolve
        m.check(geometry=True, near=sim.params.t1_length)
        seen[-1]["after"], seen[-1]["ev"] = m.bubble_areas(), ev
        log_t1(ev, t)

    sim.evolver.on_t1 = on_t1
    sim.run(1)
    st = sim.evolver.stats
    assert len(sim.t1_log) >= 20
    assert st.restarts == 4 and st.carries >= 10  # the drive's four corners only; every T1 batch carried
    assert st.steps < 60 * len(sim.t1_log) + 1000  # no step collapse
    for s in seen:
        four = [b for b in (*s["ev"].lost, *s["ev"].gained) if b < nb]
        assert np.abs(s["after"][four] / s["before"][four] - 1).max() < 1e-12
        others = np.setdiff1d(np.flatnonzero(np.isfinite(s["before"])), four)
        assert np.abs(s["after"][others] / s["before"][others] - 1).max() < 1e-12
    gone = [r.event.bubble for r in sim.t2_log]
    keep = ~act & (gas0 > 0) & ~np.isin(np.arange(gas0.size), gone)
    assert np.abs(m.gas[keep] / gas0[keep] - 1).max() < 1e-12
    live = m.b_halfedge[:nb] >= 0
    passive0 = gas0[:nb][~act[:nb] & (gas0[:nb] > 0)].sum()
    assert abs(m.gas[:nb][live & ~act[:nb]].sum() / passive0 - 1) < 1e-12  # a T2's gas stays in the bubbles
    m.check(geometry=True, near=sim.params.t1_length)


def test_the_carried_run_follows_the_cold_restarted_one(start):
    runs = []
    for warm in (True, False):
        m = start.copy()
        sim = _run(m, warm)
        sim.run(1)
        runs.append((m, [(r.event.film, r.time) for r in sim.t1_log], sim.evolver.stats))
    (a, fa, sa), (b, fb, sb) = runs
    assert sa.carries > 0 and sa.restarts == 4 and sb.carries == 0 and sb.restarts > 4
    # The same films flip, each at the same time to within a step; two T1s closer in time than that
    # may come in either order.
    assert sorted(f for f, _ in fa) == sorted(f for f, _ in fb) and len(fa) >= 20
    for f in {f for f, _ in fa}:  # the k-th T1 of a film in one run at the time of its k-th in the other
        times = [[t for g, t in run if g == f] for run in (fa, fb)]
        assert np.abs(np.subtract(*times)).max() < 0.06, (f, times)
    live = a.v_halfedge >= 0
    assert np.array_equal(live, b.v_halfedge >= 0)
    d = np.hypot(*(a.xy[live] - b.xy[live]).T)
    assert np.median(d) < 1e-5 and d.max() < Params().t1_new_length
