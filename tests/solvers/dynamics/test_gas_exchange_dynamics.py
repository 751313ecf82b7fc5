"""Gas diffusion in the dynamic path: von Neumann's law in a Simulation, and the gas conserved through a driven run.

A relaxed pinned foam simulated with a non-zero permeability and no drive amplitude:
every interior bubble's area changes at kappa (n - 6) once the films have caught up
(the overdamped foam lags the slowly moving equilibrium by ~1 s). A driven free cluster
through T1s: the gas in the passive bubbles, plus what diffused into the active one
(its content minus the drive's), plus what went to the air, is what the foam started with.
The explicit integrators carry the gas in the state (PermeableSystem): an inertial free
bubble loses gas at 2 pi k g lambda, its Laplace outflow.
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, RampHold, Simulation, relax, von_neumann_rate
from solvers.dynamics.gas_exchange import PermeableSystem
from solvers.dynamics.integrate import rk4
from solvers.dynamics.permeation import interior_bubbles
from solvers.dynamics.system import FoamSystem


def test_von_neumann_in_the_dynamic_simulation():
    mesh = fm.voronoi_foam(40, seed=4, boundary="pinned", lloyd=1)
    params = Params(permeability=1e-2)
    relax(mesh, params)
    sim = Simulation(mesh, params, RampHold(period=24.0), fraction=0.0, record_every=6.0, progress=False)
    traj = sim.run(1)
    kappa = von_neumann_rate(params)
    rate = (traj.bubble_area[-1] - traj.bubble_area[1]) / (traj.time[-1] - traj.time[1])
    sides = mesh.bubble_sides()
    inner = interior_bubbles(mesh)
    assert sim.evolver.t1_count == 0 and inner.sum() >= 8 and len(set(sides[inner])) >= 3
    np.testing.assert_allclose(rate[inner] / kappa, sides[inner] - 6, atol=0.02)


def test_driven_free_cluster_conserves_gas_through_t1s():
    mesh = fm.voronoi_foam(40, seed=8, boundary="free", lloyd=2)  # inflated five-fold, its neighbours flip
    params = Params(permeability=1e-2)
    relax(mesh, params)
    nb = mesh.n_bubble_slots
    sim = Simulation(mesh, params, RampHold(period=8.0), fraction=4.0, record_every=2.0, progress=False)
    act = sim.drive.bubbles
    passive = np.ones(nb, dtype=bool)
    passive[act] = False
    gas0 = mesh.gas[:nb][passive].sum()
    sim.run(1)
    assert sim.evolver.t1_count >= 1
    drive_gas = np.zeros(mesh.gas.size)
    sim.drive.gas_at(sim.t, drive_gas)
    diffused = (mesh.gas[act] - drive_gas[act]).sum()
    now = mesh.gas[:nb][passive].sum() + diffused + sim.exchange.outside
    assert sim.exchange.outside > 0
    assert abs(now - gas0) <= 1e-12 * gas0


def test_inertial_free_bubble_loses_gas_at_its_laplace_outflow():
    ang = np.arange(6) * np.pi / 3
    mesh = fm.from_polygons([np.c_[2.5e-3 * np.cos(ang), 2.5e-3 * np.sin(ang)]], boundary="free")
    params = Params(permeability=1e-3)
    relax(mesh, params)
    ps = PermeableSystem(FoamSystem(mesh, params, inertial=True))
    y0 = ps.state()
    _, ys = rk4(ps.rate, 0.0, y0, 2e-4, 5e-7)  # converged in the step: 2.5e-7 gives the same to 1e-9
    lost = y0[-1] - ys[-1][-1]
    # the inertial films ring about the equilibrium they start in (~1e-4 of the Laplace excess)
    assert lost == pytest.approx(2 * np.pi * params.permeability * params.gap * params.tension * 2e-4, rel=1e-3)
