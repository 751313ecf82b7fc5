"""Kept factors corrected for a few films' drag slopes (:class:`solvers.dynamics.resloped.ReslopedLU`).

The implicit step's Jacobian at a new state differs from the factored one on the film rows by
the drag slopes (:meth:`~solvers.dynamics.stiff.StructuredFoam.reslope`); with the slopes of a
few films moved, Woodbury's identity on the kept factors must give the solution a fresh
factorisation of that matrix gives, on a real foam's structured Jacobian (film heights
eliminated first, bubble pressures in the augmented rows).
"""

from __future__ import annotations

import numpy as np
import pytest

import foammesh as fm
from solvers.dynamics.params import Params
from solvers.dynamics.resloped import ReslopedLU
from solvers.dynamics.stiff import StructuredFoam, StructuredJacobian, _Identity, _lu, _solve
from solvers.dynamics.system import FoamSystem


@pytest.mark.parametrize("seed", [0, 3])
def test_corrected_factors_solve_the_resloped_matrix(seed: int) -> None:
    mesh = fm.voronoi_foam(60, seed=seed, shape="disk", boundary="free", lloyd=1)
    system = FoamSystem(mesh, Params())
    foam = StructuredFoam(system)
    y = system.state()
    jac = foam.jacobian(0.0, y)
    n, m = y.size, 2 * system.nv
    rng = np.random.default_rng(seed)
    # A few films' slopes moved 0.3-5 fold (the range logged at the iteration's slow steps).
    rows = m + rng.choice(n - m, size=5, replace=False)
    ratio = rng.uniform(0.3, 5.0, size=rows.size)
    full = np.ones(n)
    full[rows] = ratio
    moved = StructuredJacobian(jac.layout, jac.d0, jac.layout.scale_rows(jac.d1, full), jac.cg, jac.slope * full,
                               jac._g_entries)  # fmt: skip
    sub_full = full.copy()
    sub_full[rows[3:]] = 1.0
    sub = StructuredJacobian(jac.layout, jac.d0, jac.layout.scale_rows(jac.d1, sub_full), jac.cg,
                             jac.slope * sub_full, jac._g_entries)  # fmt: skip
    c = 0.02  # s: c |J| reaches 1e2-1e4 on the pressure modes
    eye = _Identity(n)
    b = rng.standard_normal(n) * 1e-6
    # One PARDISO handle per pattern: each factorisation replaces the last, so the fresh ones come first.
    want = _solve(_lu(eye - c * moved), b)
    want_sub = _solve(_lu(eye - c * sub), b)
    kept = _lu(eye - c * jac)
    fixed = ReslopedLU(kept, _solve, rows, ratio, n)
    got = fixed.solve(b)
    assert np.max(np.abs(got - want)) < 1e-8 * np.max(np.abs(want))
    # The kept factors alone are wrong there: the correction is what makes the solution.
    assert np.max(np.abs(_solve(kept, b) - want)) > 1e-3 * np.max(np.abs(want))
    # A correction of a subset reuses the solved columns (no new solve) and matches its own matrix.
    calls = []
    part = ReslopedLU(kept, lambda lu, v: calls.append(1) or _solve(lu, v), rows[:3], ratio[:3], n, fixed.columns)
    assert not calls
    assert np.max(np.abs(part.solve(b) - want_sub)) < 1e-8 * np.max(np.abs(want_sub))


def test_corrected_factors_refuse_unmoved_slopes() -> None:
    with pytest.raises(ValueError, match="ratios"):
        ReslopedLU(np.eye(3), lambda lu, b: b, np.array([1]), np.array([1.0]), 3)
    with pytest.raises(ValueError, match="ratios"):
        ReslopedLU(np.eye(3), lambda lu, b: b, np.array([1]), np.array([-2.0]), 3)
