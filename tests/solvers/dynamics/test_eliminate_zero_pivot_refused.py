"""A zero height pivot makes the height elimination refuse the matrix (no exception out of the compiled kernel).

Newton's step then takes its next Hessian shift, as for any failed factorisation; a
``ZeroDivisionError`` from the kernel had ended a 10^4-bubble coarsening run at its 29th step.
"""

import numpy as np

from solvers.dynamics.eliminate import reduce_matrix


def test_zero_height_pivot_is_reported_not_raised():
    data = np.array([2.0, 0.0, 1.0])  # K's values: one reduced entry, a zero height pivot, a coupling
    src, dst = np.array([0]), np.array([0])
    pos_hh = np.array([1])
    pos_u = np.full((1, 6), -1, dtype=np.int64)
    pos_u[0, 0] = 2
    pos_s = np.full((1, 21), -1, dtype=np.int64)
    pos_s[0, 0] = 0
    out, piv, u = np.empty(1), np.empty(1), np.empty((1, 6))
    reduce_matrix(data, src, dst, pos_hh, pos_u, pos_s, out, piv, u)
    assert piv[0] == 0.0  # what SaddleLayout.solve checks to refuse the factorisation
    assert out[0] == 2.0  # nothing divided by the zero pivot
    data[1] = 4.0  # a regular pivot: the Schur complement 2 - 1 * 1 / 4
    reduce_matrix(data, src, dst, pos_hh, pos_u, pos_s, out, piv, u)
    assert out[0] == 2.0 - 1.0 / 4.0
