"""The structured Jacobian J_loc + U diag(dP/dA) G is the derivative of the rates, and its augmented LU solves (I - cJ)."""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics import pardiso
from solvers.dynamics.stiff import StructuredFoam, _Identity, _lu, _solve
from solvers.dynamics.system import FoamSystem

BACKENDS = ["superlu", pytest.param("pardiso", marks=pytest.mark.skipif(not pardiso.available(), reason="no MKL"))]


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("model", ["paper", "variational"])
def test_structured_jacobian_matches_central_differences_and_solves(model, backend):
    m = fm.voronoi_foam(12, seed=1, boundary="free", lloyd=1)
    relax(m)
    m.height[:] *= 1.3  # off equilibrium
    s = FoamSystem(m, Params(model=model))
    y = s.state()
    j = StructuredFoam(s).jacobian(0.0, y)
    dense = j.jloc.toarray() + j.u.toarray() @ np.diag(j.cg) @ j.g.toarray()
    eps = 1e-10
    fd = np.array([(s.rate(0, y + e * eps) - s.rate(0, y - e * eps)) / (2 * eps) for e in np.eye(y.size)]).T
    assert np.abs(dense - fd).max() < 1e-4 * np.abs(fd).max()
    c = 0.01
    r = np.random.default_rng(0).normal(size=y.size)
    x = _solve(_lu(_Identity(y.size) - c * j, backend), r)
    assert np.allclose((np.eye(y.size) - c * dense) @ x, r, atol=1e-8 * np.abs(r).max())
