"""Through the ramp-hold drive's corners (kinks of the injected gas in time) the evolver's implicit solver
(FoamBDF with its Newton tolerance and refresh rule) follows an independent tight integrator (scipy's Radau,
finite-difference Jacobian, restarted at the same corners) to within the tolerance it was asked for."""

import numpy as np
from scipy.integrate import solve_ivp

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.drive import Drive, RampHold
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.system import FoamSystem

PERIOD = 2.0  # s: ramp 0.5 s, hold 0.5 s, ramp down 0.5 s, hold 0.5 s


def test_ramp_hold_corners_match_a_tight_radau_solution():
    mesh = fm.voronoi_foam(16, seed=3, boundary="free", lloyd=1)
    params = Params()
    relax(mesh, params)
    ref = mesh.copy()
    protocol = RampHold(period=PERIOD)
    cuts = [0.0, *protocol.corners(0.0, PERIOD), PERIOD]
    assert len(cuts) == 5  # three corners inside the cycle

    drive = Drive(mesh, protocol, [0], fraction=0.5)
    ev = Evolver(mesh, params, drive.gas_at, t1=False, prescribed=[0])
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        ev.advance(a, b)

    ref_drive = Drive(ref, protocol, [0], fraction=0.5)
    system = FoamSystem(ref, params)

    def rate(t: float, y: np.ndarray) -> np.ndarray:
        ref_drive.gas_at(t, ref.gas)
        return system.rate(t, y)

    y = system.state()
    y0 = y.copy()
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        sol = solve_ivp(rate, (a, b), y, method="Radau", rtol=1e-9, atol=1e-13)
        assert sol.success
        y = sol.y[:, -1]
    system.load(y)

    alive = mesh.v_halfedge >= 0
    nv = ref.xy.shape[0]
    moved = np.abs(ref.xy[alive] - y0[: 2 * nv].reshape(nv, 2)[alive]).max()
    assert moved > 1e-5  # the drive moved the foam by far more than the tolerance below
    err_xy = np.abs(mesh.xy[alive] - ref.xy[alive]).max()
    err_h = np.abs(mesh.height - ref.height).max()
    # Asked: rtol 1e-6 of coordinates ~1e-2 m, atol 1e-9 m per step; allow a global error of 20 steps' worth.
    assert err_xy < 2e-7, err_xy
    assert err_h < 2e-7, err_h
