"""On a linear stiff system with its exact Jacobian, the factors kept across step-size changes never ask for a refresh.

``FoamBDF`` keeps the factors of ``I - c_lu J`` for steps whose ``c = h / alpha`` is within a factor
``lu_ratio`` (2) of ``c_lu``. Solved with them, the increments of a stiff mode (``c |lambda| >> 1``)
come out ``c / c_lu`` times too large and those of a slow mode right, so the plain iteration contracts
at ``|1 - c / c_lu|`` on the stiff modes: up to 1 (no convergence) at the ratio's edge. Scaled by
``2 / (1 + c / c_lu)`` (CVODE's BDF correction), every mode contracts at most at
``|r - 1| / (r + 1)`` (``r = c / c_lu``), 1/3 over the kept range, below the refresh threshold
``slow_rate`` (0.6) (``FoamBDF.gamrat``, an option). The law: y' = A (y - g(t)) + g'(t) with A symmetric, eigenvalues -1 to -1e5,
has the solution y = g(t) from y(0) = g(0); with the exact (constant) Jacobian the integration
needs no Jacobian beyond the first but those a factorisation for a new step takes anyway (``FoamBDF.fresh_causes``),
makes every factorisation for a change of ``c`` alone (none for a slow or failed iteration), makes far
fewer factorisations than steps, and follows g to a few times the tolerance (scipy's BDF: 1.1-3.4 times on
these seeds). Without the scaling 5 of these 6 seeds refresh the Jacobian (1-2 slow refreshes each).
"""

from __future__ import annotations

import numpy as np
import pytest
from foamtesting import STIFF_LAM, follow_to_the_end, stiff_basis, stiff_dg, stiff_g

from solvers.dynamics.bdf import FoamBDF

RTOL, ATOL = 1e-6, 1e-9


@pytest.mark.parametrize("seed", range(6))
def test_linear_stiff_system_keeps_its_jacobian(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(FoamBDF, "gamrat", True)
    q = stiff_basis(seed)
    a = -(q * STIFF_LAM) @ q.T

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return a @ (y - stiff_g(t)) + stiff_dg(t)

    s = FoamBDF(fun, 0.0, stiff_g(0.0), 20.0, jac=lambda t, y: a, rtol=RTOL, atol=ATOL)
    steps, worst = follow_to_the_end(s, RTOL, ATOL)
    # The exact Jacobian is re-evaluated only where a step factors anyway (FoamBDF.fresh_causes), never to refresh.
    assert s.njev == 1 + sum(s.lu_reasons.get(why, 0) for why in FoamBDF.fresh_causes)
    assert set(s.lu_reasons) <= {"start", "step", "order", "bound"}, s.lu_reasons
    assert sum(s.lu_reasons.values()) == s.nlu
    assert s.nlu * 10 < steps
    assert worst < 10.0
