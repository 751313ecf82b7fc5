"""Anderson's mixing of the implicit step's increments (:mod:`solvers.dynamics.anderson`).

On a linear map the mixed iteration is a Krylov method (Walker and Ni 2011): an iteration
``y <- y + M^-1 (b - A y)`` whose matrix ``M`` is wrong on ``k`` modes (the plain iteration diverges
on them) reaches ``A^-1 b`` in ``k + 1`` mixed steps when the depth holds ``k`` differences. In
:class:`~solvers.dynamics.bdf.FoamBDF` the same mixing lets the simplified Newton iteration converge
on a Jacobian wrong on the stiffest modes: on the linear stiff law (eigenvalues -1 to -1e5) with a
Jacobian that has the fastest eigenvalue (1e5 s^-1) at 0.3 of its value, the plain iteration diverges at
every step where ``c |lambda| >> 1`` (its factor ``1 - (1 + c lambda) / (1 + 0.3 c lambda)`` is about
-2.3), so it halves its way down to ``c |lambda| ~ 1`` (2000 steps reach t = 0.08 s of 2 s on these
seeds); mixed, the solver follows the known solution to 2 s in 38-186 steps.
"""

from __future__ import annotations

import numpy as np
import pytest
from foamtesting import STIFF_LAM, stiff_basis, stiff_dg, stiff_g

from solvers.dynamics.anderson import Anderson
from solvers.dynamics.bdf import FoamBDF

RTOL, ATOL = 1e-6, 1e-9


@pytest.mark.parametrize("seed", range(3))
def test_mixing_solves_a_linear_map_wrong_on_two_modes(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 40
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    lam = rng.uniform(1.0, 10.0, n)
    a = (q * lam) @ q.T
    wrong = lam.copy()
    wrong[:2] *= 0.3  # the plain iteration's factor on these two modes: 1 - 1 / 0.3 = -2.3
    m_inv = (q / wrong) @ q.T
    b = rng.standard_normal(n)
    exact = np.linalg.solve(a, b)
    scale = np.full(n, 1.0)
    mix = Anderson(3, scale)
    y = np.zeros(n)
    plain = np.zeros(n)
    for _ in range(3):
        y += mix.step(y, m_inv @ (b - a @ y))
    for _ in range(10):
        plain += m_inv @ (b - a @ plain)
    assert np.max(np.abs(y - exact)) < 1e-9 * np.max(np.abs(exact))
    assert np.max(np.abs(plain - exact)) > 1.0 * np.max(np.abs(exact))  # the plain iteration diverges


def test_mixing_needs_depth() -> None:
    with pytest.raises(ValueError, match="depth"):
        Anderson(0, np.ones(3))


def _run(seed: int, anderson: int, budget: int) -> tuple[int, float, FoamBDF]:
    q = stiff_basis(seed)
    a = -(q * STIFF_LAM) @ q.T
    lam_j = STIFF_LAM.copy()
    lam_j[-1:] *= 0.3
    j = -(q * lam_j) @ q.T

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return a @ (y - stiff_g(t)) + stiff_dg(t)

    s = FoamBDF(fun, 0.0, stiff_g(0.0), 2.0, jac=lambda t, y: j, rtol=RTOL, atol=ATOL)
    s.anderson = anderson
    steps, worst = 0, 0.0
    while s.status == "running" and steps < budget:
        s.step()
        steps += 1
        exact = stiff_g(s.t)
        worst = max(worst, float(np.max(np.abs(s.y - exact) / (ATOL + RTOL * np.abs(exact)))))
    return steps, worst, s


@pytest.mark.parametrize("seed", range(3))
def test_mixed_newton_rides_a_jacobian_wrong_on_the_stiff_modes(seed: int) -> None:
    steps, worst, s = _run(seed, FoamBDF.anderson, 2000)
    assert s.status == "finished", (steps, s.lu_reasons)
    assert steps < 400
    assert worst < 10.0
    plain_steps, _, plain = _run(seed, 0, 2000)
    assert plain.status == "running" and plain_steps == 2000  # without the mixing: still halving at the budget
