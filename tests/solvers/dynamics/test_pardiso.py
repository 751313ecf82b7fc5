"""MKL's PARDISO through solvers.dynamics.pardiso: it solves what it factors, keeps one live factor, and refuses bad input."""

import numpy as np
import pytest
import scipy.sparse as sp

from solvers.dynamics import pardiso

pytestmark = pytest.mark.skipif(not pardiso.available(), reason="MKL's PARDISO is not installed")


def _grid_laplacian_plus_drift(n: int, drift: float) -> sp.csr_matrix:
    """A nonsymmetric, structurally symmetric, diagonally dominant matrix on an n x n grid (2D, like a foam)."""
    one = sp.identity(n)
    d = sp.diags([-1.0 - drift, 2.0, -1.0 + drift], [-1, 0, 1], shape=(n, n))
    a = sp.kron(d, one) + sp.kron(one, d) + 0.1 * sp.identity(n * n)
    a = sp.csr_matrix(a)
    a.sort_indices()
    return a


def test_factor_solves_a_nonsymmetric_system_to_roundoff():
    a = _grid_laplacian_plus_drift(30, 0.3)
    x = np.random.default_rng(0).normal(size=a.shape[0])
    b = a @ x
    solver = pardiso.Pardiso(a.indptr, a.indices)
    got = solver.factor(a.data).solve(b)
    assert np.abs(got - x).max() < 1e-10 * np.abs(x).max()
    assert solver.nnz_factors() >= a.nnz  # the factors hold at least the matrix


@pytest.mark.parametrize("threads", [1, 2])
def test_one_or_two_threads_give_the_same_solution(threads):
    a = _grid_laplacian_plus_drift(60, 0.4)
    b = np.random.default_rng(1).normal(size=a.shape[0])
    x = pardiso.Pardiso(a.indptr, a.indices, threads=threads).factor(a.data).solve(b)
    assert np.abs(a @ x - b).max() < 1e-10 * np.abs(b).max()


def test_several_right_hand_sides_in_one_call_each_solve_their_system():
    a = _grid_laplacian_plus_drift(30, 0.3)
    x = np.random.default_rng(2).normal(size=(5, a.shape[0]))
    got = pardiso.Pardiso(a.indptr, a.indices).factor(a.data).solve(x @ a.T.toarray())  # row k: A x_k
    assert got.shape == x.shape
    assert np.abs(got - x).max() < 1e-10 * np.abs(x).max()


def test_refactoring_new_values_reuses_the_pattern_and_retires_the_old_factor():
    a = _grid_laplacian_plus_drift(12, 0.2)
    solver = pardiso.Pardiso(a.indptr, a.indices)
    old = solver.factor(a.data)
    b = np.ones(a.shape[0])
    a2 = a.copy()
    a2.data = a.data * 1.5  # same pattern, new values
    new = solver.factor(a2.data)
    assert np.allclose(a2 @ new.solve(b), b, atol=1e-12)
    with pytest.raises(RuntimeError, match="replaced"):
        old.solve(b)


def test_a_pattern_without_its_transpose_is_refused():
    a = sp.csr_matrix(np.array([[2.0, 1.0], [0.0, 3.0]]))
    with pytest.raises(ValueError, match="structurally symmetric"):
        pardiso.Pardiso(a.indptr, a.indices)


def test_wrong_number_of_values_is_refused():
    a = _grid_laplacian_plus_drift(4, 0.0)
    solver = pardiso.Pardiso(a.indptr, a.indices)
    with pytest.raises(ValueError, match="values for a pattern"):
        solver.factor(a.data[:-1])
