"""Drive protocols follow their closed forms; passive bubbles barely change volume; resume is exact."""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.drive import Drive, RampHold, Sine
from solvers.dynamics.simulation import Simulation, passive_volume_change


def test_ramp_hold_profile_and_phases():
    p = RampHold(period=32.0, ramp_fraction=0.25)
    t = np.array([0, 4, 8, 12, 16, 20, 24, 28, 32 + 4])
    assert [p.profile(x) for x in t] == [0, 0.5, 1, 1, 1, 0.5, 0, 0, 0.5]
    assert [p.phase(x) for x in t] == [0, 0, 1, 1, 2, 2, 3, 3, 0]
    assert p.corners(0, 64) == [8, 16, 24, 32, 40, 48, 56]
    with pytest.raises(ValueError, match="ramp_fraction"):
        RampHold(ramp_fraction=0.7)


def test_drive_gas_is_injected_volume_at_initial_pressure():
    m = fm.voronoi_foam(10, seed=0, boundary="free")
    v0 = m.gap * m.face_areas()[3]
    p0 = m.gas[3] / v0
    d = Drive(m, Sine(period=10.0), [3], volume=2e-9)
    gas = m.gas.copy()
    d.gas_at(2.5, gas)  # sin = 1
    assert gas[3] == pytest.approx(p0 * (v0 + 2e-9), rel=1e-14)
    with pytest.raises(ValueError, match="active bubble 99"):
        Drive(m, Sine(), [99], fraction=0.1)


@pytest.fixture(scope="module")
def relaxed():
    m = fm.voronoi_foam(20, seed=7, boundary="free", lloyd=2)
    relax(m)
    return m


def test_active_bubble_follows_drive_and_passive_bubbles_barely_change(relaxed):
    m = relaxed.copy()
    sim = Simulation(m, Params(), RampHold(period=8.0), fraction=0.3, record_every=0.5, progress=False)
    b = sim.active[0]
    a0 = m.bubble_areas()[b]
    traj = sim.run(1)
    k = int(np.argmin(abs(traj.time - 4.0)))  # end of the hold after inflation
    # At the pressure of the hold the active bubble holds the injected air: area ~ a0 * 1.3.
    assert traj.bubble_area[k, b] == pytest.approx(1.3 * a0, rel=2e-3)
    # Passive bubbles are nearly incompressible at 1 atm: relative change of order (lambda / R) / P0.
    dv = passive_volume_change(traj, sim.active)
    assert dv < 1e-3


def test_resume_gives_the_same_run_as_uninterrupted(relaxed, tmp_path):
    proto = RampHold(period=4.0)
    a = Simulation(relaxed.copy(), Params(), proto, fraction=0.3, out=tmp_path / "a", progress=False, vtk=False)
    ta = a.run(2)
    a.close()
    b = Simulation(relaxed.copy(), Params(), proto, fraction=0.3, out=tmp_path / "b", progress=False, vtk=False)
    b.run(1)
    b.close()
    c = Simulation.resume(tmp_path / "b", progress=False, vtk=False)
    tc = c.run(1)
    c.close()
    assert np.array_equal(ta.time, tc.time)
    assert np.array_equal(ta.vertex_xy, tc.vertex_xy)
    assert np.array_equal(ta.t1["film"], tc.t1["film"])


def test_runaway_step_raises_naming_the_element_with_last_good_state(relaxed):
    from solvers import SimulationError

    m = relaxed.copy()
    sim = Simulation(m, Params(max_speed=1e-7), RampHold(period=4.0), fraction=0.5, progress=False)
    with pytest.raises(SimulationError, match=r"(vertex|film) \d+") as ei:
        sim.run(1)
    assert isinstance(ei.value.last_good, fm.FoamMesh)
    assert np.all(np.isfinite(ei.value.last_good.xy[ei.value.last_good.v_halfedge >= 0]))


def test_several_active_bubbles_get_their_own_amplitudes():
    m = fm.voronoi_foam(10, seed=0, boundary="free")
    v0 = m.gap * m.face_areas()[[2, 5]]
    d = Drive(m, RampHold(period=8.0), [2, 5], volume=[1e-9, 3e-9])
    gas = m.gas.copy()
    d.gas_at(3.0, gas)  # plateau of the ramp-hold: full amplitude
    assert np.allclose(gas[[2, 5]], m.gas[[2, 5]] / v0 * (v0 + [1e-9, 3e-9]), rtol=1e-14)
