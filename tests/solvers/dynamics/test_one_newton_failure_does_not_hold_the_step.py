"""One failed Newton iteration in a hold does not hold the step size down for the rest of it.

After Newton's iteration fails at a step ``h``, ``FoamBDF`` caps the steps at ``0.8 h`` and lifts the
cap as steps succeed. In a hold (the drive at rest, the foam settling) the error estimate asks for
ever longer steps; a cap that grew 3 % a step whatever the iteration held one 8 s hold of a 3·10^4-bubble
cycle to 182 steps where 74 do (``solvers.dynamics.bdf``). The law here: a ramp then a hold of a linear
stiff system, y' = -λ (y - g(t)) with g a ramp to 2 held from t = 2 s, integrated with and without
one failed iteration at t = 20 s (the rate not finite twice, as at a wild iterate); the failure may
cost a few steps, not a tenth of the run (56 more steps with the 3 % growth alone), and the end state
is the held value to the tolerance either way.
"""

from __future__ import annotations

import numpy as np

from solvers.dynamics.bdf import FoamBDF

LAM = np.array([1.0, 50.0])  # s^-1: a slow and a fast mode, as the foam's vertices and films


def _run(glitch: bool) -> tuple[int, int, np.ndarray]:
    left = [2 if glitch else 0]

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        if left[0] and t > 20.0:
            left[0] -= 1
            return np.full_like(y, np.nan)
        return -LAM * (y - min(t, 2.0))

    s = FoamBDF(fun, 0.0, np.zeros(2), 200.0, jac=lambda t, y: np.diag(-LAM), rtol=1e-6, atol=1e-9,
                first_step=1e-4)  # fmt: skip
    steps = 0
    while s.status == "running":
        s.step()
        steps += 1
    assert s.status == "finished"
    return steps, s.rejected, s.y


def test_one_newton_failure_costs_a_few_steps_not_the_hold():
    clean, clean_rejected, y_clean = _run(glitch=False)
    steps, rejected, y = _run(glitch=True)
    assert rejected > clean_rejected  # the failure happened and was thrown away
    assert steps - clean <= max(10, clean // 20)
    np.testing.assert_allclose(y, 2.0, rtol=1e-5)
    np.testing.assert_allclose(y_clean, 2.0, rtol=1e-5)
