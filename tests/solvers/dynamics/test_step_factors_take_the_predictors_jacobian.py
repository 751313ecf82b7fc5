"""A factorisation made at a step's start takes the Jacobian at that step's time, not an older one.

``FoamBDF`` keeps its factors across steps while the step's ``c = h / alpha`` stays within
``lu_ratio`` of theirs; when a step must factor anyway (its ``c`` left that range after a step-size or
order change, it was halved, or cut at ``t_bound``), the Jacobian is taken at the step's own predicted
state rather than the one held from an earlier step (the drag's slope moves across a step: see
``solvers.dynamics.bdf``, (vii)). The law: y' = A(t) (y - g(t)) + g'(t), with A(t) symmetric, its
eigenvalues -1 to -1e5 modulated by half their size at 0.4 rad/s, has the solution y = g(t) from
y(0) = g(0) and the exact Jacobian A(t). Every factorisation of those causes must then be of
``I - c A(t_new)`` with ``t_new = t + c alpha_k`` the step's time (without the rule the Jacobian is one
evaluated at or before the last accepted step), and the integration follows g to a few times the
tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest
from foamtesting import STIFF_LAM, follow_to_the_end, stiff_basis, stiff_dg, stiff_g

from solvers.dynamics.bdf import FoamBDF

NU = 0.4  # rad/s of the eigenvalues' modulation
RTOL, ATOL = 1e-6, 1e-9


@pytest.mark.parametrize("seed", range(4))
def test_factors_made_at_a_step_start_are_of_its_own_jacobian(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    q = stiff_basis(seed)

    def a_at(t: float) -> np.ndarray:
        return -(q * (STIFF_LAM * (1.0 + 0.5 * np.sin(NU * t + seed)))) @ q.T

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return a_at(t) @ (y - stiff_g(t)) + stiff_dg(t)

    evaluated: list[tuple[np.ndarray, float]] = []  # every Jacobian handed out, with its time

    def jac(t: float, y: np.ndarray) -> np.ndarray:
        evaluated.append((a_at(t), t))
        return evaluated[-1][0]

    made: list[tuple[str, float, float]] = []  # (cause, the Jacobian's time, the step's time)
    factorise = FoamBDF._factorise

    def spy(self: FoamBDF, c: float, why: str, j=None):  # type: ignore[no-untyped-def]
        held = self.J if j is None else j
        at = next(t for m, t in evaluated if m is held)
        made.append((why, at, self.t + c * self.alpha[self.order]))
        return factorise(self, c, why, j)

    monkeypatch.setattr(FoamBDF, "_factorise", spy)
    s = FoamBDF(fun, 0.0, stiff_g(0.0), 20.0, jac=jac, rtol=RTOL, atol=ATOL)
    _, worst = follow_to_the_end(s, RTOL, ATOL)
    assert worst < 10.0
    fresh = [(at, t_new) for why, at, t_new in made if why in FoamBDF.fresh_causes]
    assert len(fresh) >= 3, s.lu_reasons  # step-size changes and t_bound do cut the factors
    for at, t_new in fresh:
        assert at == pytest.approx(t_new, rel=1e-12, abs=1e-12)
