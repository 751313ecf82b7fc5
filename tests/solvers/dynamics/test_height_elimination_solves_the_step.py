"""Eliminating the film heights before factoring the implicit step's matrix solves the same system.

Independent truth: SuperLU's solve of the whole augmented matrix ``K``, and ``K``'s residual.
"""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

import foammesh as fm
from solvers.dynamics import pardiso
from solvers.dynamics.height_schur import HeightSchur, ReducedLU
from solvers.dynamics.params import Params
from solvers.dynamics.stiff import StructuredFoam, _Identity, _lu, _solve, _step_data
from solvers.dynamics.system import FoamSystem

pytestmark = pytest.mark.skipif(not pardiso.available(), reason="MKL's PARDISO is not installed")


@pytest.fixture(scope="module")
def step():
    mesh = fm.voronoi_foam(150, seed=3, shape="disk", boundary="free", lloyd=2)
    system = FoamSystem(mesh, Params())
    foam = StructuredFoam(system)
    y = system.state()
    return foam, foam.jacobian(0.0, y), system.rate(0.0, y)


@pytest.mark.parametrize("c", [1e-3, 1e-2, 1e-1])
def test_reduced_solve_equals_the_full_one(step, c):
    foam, jac, b = step
    a = _Identity(b.size) - c * jac
    lu = _lu(a)
    assert isinstance(lu[0], ReducedLU)
    lay = foam.layout
    k = lay.matrix(_step_data(a)).tocsc()
    rhs = np.concatenate([b, np.zeros(lay.nb)])
    full = spsolve(k, rhs)
    x = _solve(lu, b)
    assert np.abs(x - full[: lay.n]).max() <= 1e-11 * np.abs(full[: lay.n]).max()
    whole = lu[0].solve(rhs)  # the pressure rows too, back-substituted heights included
    assert np.abs(k @ whole - rhs)[: lay.n].max() <= 1e-12 * np.abs(rhs).max()
    two = lu[0].solve(np.vstack([rhs, -2.0 * rhs]))  # several right-hand sides, one per row
    assert np.allclose(two[0], whole, rtol=0, atol=1e-14 * np.abs(whole).max())
    assert np.allclose(two[1], -2.0 * whole, rtol=0, atol=1e-14 * np.abs(whole).max())


def test_the_reduced_matrix_drops_the_heights(step):
    foam, _, _ = step
    lay = foam.layout
    lo, hi = lay.heights
    s = HeightSchur(lay.indptr, lay.indices, lo, hi)
    assert s.indptr.size - 1 == lay.n + lay.nb - (hi - lo)


def test_a_coupled_height_block_is_refused(step):
    foam, _, _ = step
    lay = foam.layout
    lo, hi = lay.heights
    m = lay.matrix(np.ones(lay.indices.size)).tolil()
    m[lo, lo + 1] = m[lo + 1, lo] = 1.0  # two films' heights coupled: not a film-local block
    m = sp.csr_matrix(m)
    m.sort_indices()
    with pytest.raises(ValueError, match=f"height row {lo} holds height column {lo + 1}"):
        HeightSchur(m.indptr, m.indices, lo, hi)
