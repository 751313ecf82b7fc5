"""GMRES on an older factorisation of the step matrix (solvers.dynamics.reuse) solves the current (I - cJ) as the
direct solve does, and factors anew only when the old factors no longer precondition it."""

import numpy as np

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics import reuse
from solvers.dynamics.stiff import StructuredFoam, _factor, _Identity, _step_data
from solvers.dynamics.system import FoamSystem


def _foam():
    m = fm.voronoi_foam(30, seed=2, boundary="free", lloyd=1)
    relax(m)
    m.height[:] *= 1.2  # off equilibrium: the drag slopes differ from 1
    s = FoamSystem(m, Params())
    foam = StructuredFoam(s)
    y = s.state()
    j = foam.jacobian(0.0, y)
    dense = j.jloc.toarray() + j.u.toarray() @ np.diag(j.cg) @ j.g.toarray()
    return foam, j, dense, y.size


def _stale(factors, foam, j, c):
    data = _step_data(_Identity(foam.n) - c * j)
    return factors.matrix(data, foam.layout.matrix(data), foam.layout.n)


def _error(x, exact):
    return np.linalg.norm(x - exact) / np.linalg.norm(exact)


def test_solve_on_the_factors_of_another_step_size_is_the_exact_solution():
    foam, j, dense, n = _foam()
    factors = reuse.Factors(lambda data: _factor(foam.layout, data))
    b = np.random.default_rng(0).normal(size=n)
    first = _stale(factors, foam, j, 0.02)
    first.solve(b)  # factors I - 0.02 J
    assert factors.factorisations == 1
    for c in (0.03, 0.012):  # the step grown by 1.5 and shrunk by 0.6
        x = _stale(factors, foam, j, c).solve(b)
        exact = np.linalg.solve(np.eye(n) - c * dense, b)
        # GMRES stops at RTOL of the preconditioned residual; the preconditioned matrix's
        # eigenvalues lie between 0.6 and 1.5, so the error is within a few RTOL.
        assert _error(x, exact) < 3 * reuse.RTOL
        assert _error(x, exact) < 0.2 * _error(np.linalg.solve(np.eye(n) - 0.02 * dense, b), exact)
    assert factors.factorisations == 1  # both on the first factors
    assert 0 < factors.iterations <= 2 * reuse.MAX_ITER


def test_factors_far_from_the_matrix_are_replaced_and_the_solve_is_still_exact():
    foam, j, dense, n = _foam()
    factors = reuse.Factors(lambda data: _factor(foam.layout, data))
    b = np.random.default_rng(1).normal(size=n)
    _stale(factors, foam, j, 1e-6).solve(b)  # factors of nearly the identity
    c = 50.0  # a step where the gas modes are ~10^5 times stiffer than the identity
    x = _stale(factors, foam, j, c).solve(b)
    exact = np.linalg.solve(np.eye(n) - c * dense, b)
    assert factors.factorisations == 2
    assert _error(x, exact) < 1e-9


def test_once_the_iterations_cost_a_factorisation_the_next_matrix_is_factored():
    foam, j, dense, n = _foam()
    factors = reuse.Factors(lambda data: _factor(foam.layout, data))
    b = np.random.default_rng(2).normal(size=n)
    _stale(factors, foam, j, 0.02).solve(b)
    spent = 0
    for _ in range(10 * int(reuse.BUDGET)):  # each solve needs at least two iterations here
        m = _stale(factors, foam, j, 0.03)
        if factors.factorisations > 1:
            break
        m.solve(b)
        spent += m.last_iterations - 1
    assert reuse.BUDGET <= spent < reuse.BUDGET + reuse.MAX_ITER
    assert factors.owner is m  # the new matrix's own factors: its solves are direct
    x = m.solve(b)
    assert m.last_iterations == 0
    assert _error(x, np.linalg.solve(np.eye(n) - 0.03 * dense, b)) < 1e-9


def test_gmres_reaches_its_tolerance_on_a_nonsymmetric_system():
    rng = np.random.default_rng(3)
    a = np.eye(40) + 0.3 * rng.normal(size=(40, 40)) / np.sqrt(40)
    b = rng.normal(size=40)
    x, k = reuse.gmres(lambda v: a @ v, lambda r: r, b, 1e-10, 40)
    assert x is not None and k <= 40
    assert np.linalg.norm(a @ x - b) <= 1e-9 * np.linalg.norm(b)
    none, k2 = reuse.gmres(lambda v: a @ v, lambda r: r, b, 1e-10, 3)
    assert none is None and k2 == 3
