"""On the Jacobian at a step's own predicted state, an iteration far from its solution makes no refresh.

On a linear law ``y' = -lam (y - b)`` with factors of ``(I - c J) / (1 - rho)`` in place of ``I - c J``, the
simplified Newton iteration of :class:`solvers.dynamics.bdf.FoamBDF` is the fixed-point iteration
``e <- rho e``: every increment is ``rho`` times the last. At ``rho`` = 0.9, above the refresh threshold, the
iteration refreshes its factors (here to the exact ones, after which it converges) when they are of an older
Jacobian; when they are of the Jacobian at the step's own predicted state (``fresh``) and the increment is still
``FoamBDF.hopeless`` times the tolerance, the iteration ends there without the factorisation: the step is too
long for any Jacobian (``solvers.dynamics.bdf``, (x)). Nearer its solution, the same iteration does refresh.
"""

from __future__ import annotations

import numpy as np
import pytest

from solvers.dynamics.bdf import NEWTON_MAXITER, FoamBDF

LAM = np.array([1.0, 1e3, 1e5])  # 1/s, the law's rates
C = 1e-3  # s, the step coefficient h / alpha
TOL = 0.03
RHO = 0.9


def _iteration(first: float, fresh: bool, monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    """One implicit solve contracting at exactly RHO from a first increment ``first`` times the tolerance (every
    component); returns (converged, iterations, largest error, factorisations made)."""
    monkeypatch.setattr(FoamBDF, "anderson", 0)  # the plain iteration: its contraction is RHO exactly
    target = np.array([1.0, -2.0, 0.5])

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return -LAM * (y - target)

    s = FoamBDF(fun, 0.0, target.copy(), 1.0, jac=lambda t, y: np.diag(-LAM), rtol=1e-6, atol=1e-9)
    a = 1.0 + C * LAM  # I - c J, diagonal
    s.solve_lu = lambda lu, b: b / lu
    s._lu_c = C
    made: list[str] = []
    monkeypatch.setattr(FoamBDF, "_factorise", lambda self, c, why, jac=None: made.append(why) or a)
    # The step's equation y = y_p + c f(y) (psi = 0) has the solution y* = (y_p + c lam b) / (1 + c lam); the
    # first increment is (1 - rho) of y* - y_p. A y_p whose solution lies ``off`` below it in every component:
    off = first * TOL / (1.0 - RHO)
    solution = target + off / (C * LAM)
    conv, n, y, _, _ = s._newton(0.0, solution + off, C, np.zeros(3), a / (1.0 - RHO), np.ones(3), TOL, fresh)
    return conv, n, float(np.max(np.abs(y - solution))), made


@pytest.mark.parametrize("fresh", [True, False])
def test_no_hopeless_refresh_on_the_predictors_jacobian(fresh: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    conv, n, err, made = _iteration(10 * FoamBDF.hopeless, fresh, monkeypatch)
    if fresh:  # the step is too long for any Jacobian: no factorisation, the step is halved by the caller
        assert not conv and made == [] and n < NEWTON_MAXITER
    else:  # an older Jacobian: refreshed, and the exact factors then converge
        assert conv and made == ["slow"] and err < TOL


def test_a_refresh_near_the_solution_is_made(monkeypatch: pytest.MonkeyPatch) -> None:
    conv, _, err, made = _iteration(0.01 * FoamBDF.hopeless, True, monkeypatch)
    assert conv and made == ["slow"] and err < TOL
