"""Four bubbles between walls: pinned outer vertices do not move, in either dynamics; A and B still do."""

import numpy as np
import pytest

from solvers.dynamics.params import Params
from solvers.models.four_bubble import four_bubble_paths

HEAVY = Params(vertex_mass=1e-5, film_mass=1e-5)  # a cheap RK4 step (the invariant does not depend on the mass)


@pytest.mark.parametrize("dynamics", ["overdamped", "inertial"])
def test_pinned_outer_vertices_stay_put_while_a_and_b_move(dynamics):
    run = four_bubble_paths(0.7, 1.0, boundary="pinned", dynamics=dynamics, params=HEAVY, samples=40)
    xy, outer = run["vertex_xy"], run["outer"]
    assert len(outer) == 4 and run["a"] not in outer and run["b"] not in outer
    assert np.array_equal(xy[:, outer], np.broadcast_to(xy[0, outer], xy[:, outer].shape))
    for v in (run["a"], run["b"]):
        assert np.ptp(xy[:, v, 0]) > 1e-5  # m; the drive moves A by ~0.3 mm


def test_free_outer_vertices_move():
    run = four_bubble_paths(0.7, 1.0, samples=40)
    xy = run["vertex_xy"][:, run["outer"]]
    assert np.ptp(xy[..., 0], axis=0).min() > 1e-4  # m: the free cluster is pushed out and back
