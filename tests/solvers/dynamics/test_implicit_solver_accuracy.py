"""The evolver's implicit solver (FoamBDF, structured Jacobian, sparse LU) integrates the same ODE as an independent
high-accuracy integrator (scipy's Radau with a finite-difference Jacobian) to within the tolerance it was asked for,
with the direct LU, with GMRES on the last LU (reuse) and with the iterative (GMRES + incomplete LU) linear solve."""

import functools

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.system import FoamSystem

T1 = 3.0  # s of driven motion compared


def _driven(mesh: fm.FoamMesh):
    g0 = mesh.gas.copy()

    def gas_at(t: float, gas: np.ndarray) -> None:
        gas[:] = g0
        gas[0] = g0[0] * (1.0 + 0.3 * np.sin(np.pi * t / 4.0))  # one bubble inflated smoothly by 30%

    return gas_at


@functools.cache
def _reference(model: str) -> tuple[fm.FoamMesh, fm.FoamMesh, np.ndarray]:
    """The relaxed start, the Radau solution at T1 (as a mesh) and the start's vertex positions."""
    mesh = fm.voronoi_foam(16, seed=3, boundary="free", lloyd=1)
    params = Params(model=model)
    relax(mesh, params)
    ref_mesh = mesh.copy()
    system = FoamSystem(ref_mesh, params)
    gas_at = _driven(ref_mesh)

    def rate(t: float, y: np.ndarray) -> np.ndarray:
        gas_at(t, ref_mesh.gas)
        return system.rate(t, y)

    sol = solve_ivp(rate, (0.0, T1), system.state(), method="Radau", rtol=1e-9, atol=1e-13)
    assert sol.success
    system.load(sol.y[:, -1])
    return mesh, ref_mesh, _start_xy(ref_mesh, sol)


@pytest.mark.parametrize(
    ("model", "linear_solver"),
    [
        ("paper", "direct"),
        ("variational", "direct"),
        ("paper", "reuse"),
        ("variational", "reuse"),
        ("paper", "iterative"),
    ],
)
def test_driven_foam_matches_an_independent_tight_integrator(model, linear_solver):
    start, ref_mesh, xy0 = _reference(model)
    mesh = start.copy()
    ev = Evolver(mesh, Params(model=model, linear_solver=linear_solver), _driven(mesh), t1=False)
    ev.advance(0.0, T1)

    alive = mesh.v_halfedge >= 0
    moved = np.abs(ref_mesh.xy[alive] - xy0).max()
    assert moved > 1e-5  # the drive moved the foam by far more than the tolerance below
    err_xy = np.abs(mesh.xy[alive] - ref_mesh.xy[alive]).max()
    err_h = np.abs(mesh.height - ref_mesh.height).max()
    # Asked: rtol 1e-6 of coordinates ~1e-2 m, atol 1e-9 m per step; allow a global error of 20 steps' worth.
    assert err_xy < 2e-7, err_xy
    assert err_h < 2e-7, err_h


def _start_xy(mesh: fm.FoamMesh, sol) -> np.ndarray:
    """The vertex positions at the start of the reference run."""
    nv = mesh.xy.shape[0]
    return sol.y[: 2 * nv, 0].reshape(nv, 2)[mesh.v_halfedge >= 0]
