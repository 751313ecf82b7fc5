"""The closed-form film Hessians equal the complex-step derivatives of the analytic gradient.

Independent truth: complex-step differentiation (``Im grad(q + i e e_j) / e``, exact to
round-off, no subtraction) of the film gradients, over flat, nearly flat (the Taylor
series' range and both sides of its edges), bulged and more-than-semicircular films.
"""

import numpy as np

from solvers.dynamics.hessian import complex_step_derivatives, film_derivatives


def test_closed_forms_match_the_complex_step():
    rng = np.random.default_rng(7)
    n = 4000
    xy = rng.normal(size=(2 * n, 2))
    chord = np.hypot(*(xy[1::2] - xy[0::2]).T)
    t = np.concatenate([[0.0, 0.025, -0.025, 0.05, 0.0505, -0.0499, 0.1001],  # theta = 4 h / c near 0, 0.1, 0.2
                        rng.uniform(-1e-6, 1e-6, 993), rng.uniform(-0.06, 0.06, 1000), rng.uniform(-0.5, 0.5, 1000),
                        rng.uniform(-3, 3, 1000)])  # fmt: skip
    films = np.arange(n)
    out = [[np.empty((n, 5)), np.empty((n, 5)), np.empty((n, 5, 5)), np.empty((n, 5, 5))] for _ in range(2)]
    film_derivatives(xy, np.arange(2 * n), t * chord, films, *out[0])
    complex_step_derivatives(xy, np.arange(2 * n), t * chord, films, *out[1])
    for k in range(4):
        scale = np.abs(out[1][k]).reshape(n, -1).max(axis=1)
        err = np.abs(out[0][k] - out[1][k]).reshape(n, -1).max(axis=1) / scale
        assert err.max() < 1e-10, (k, int(err.argmax()), float(err.max()))
    assert np.abs(out[0][2] - out[0][2].transpose(0, 2, 1)).max() < 1e-12  # symmetric
