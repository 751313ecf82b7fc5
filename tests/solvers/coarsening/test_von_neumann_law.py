"""von Neumann's law: in a relaxed dry foam every interior n-sided bubble grows at kappa (n - 6).

The rate is measured from the run: the bubble areas of a disordered, relaxed foam
before and after one quasi-static gas step of the coarsening, against the closed form
``kappa = pi k lambda / (3 P0)`` of :func:`solvers.von_neumann_rate`.
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, coarsen, von_neumann_rate
from solvers.dynamics.permeation import interior_bubbles


def test_kappa_closed_form():
    p = Params(permeability=2e-4, tension=0.06, p_ext=9e4)
    assert von_neumann_rate(p) == pytest.approx(np.pi * 2e-4 * 0.06 / (3 * 9e4), rel=1e-15)
    assert von_neumann_rate(Params()) == 0.0


@pytest.fixture(scope="module")
def one_step():
    mesh = fm.voronoi_foam(90, seed=3, boundary="pinned")
    params = Params(permeability=1e-3)
    kappa = von_neumann_rate(params)
    mean_area = 25e-6 * np.pi / 4  # 5 mm bubbles
    duration = 0.005 * mean_area / kappa
    traj = coarsen(mesh, params, duration, record_every=duration, progress=False, step_fraction=0.01)
    return mesh, traj, kappa


def test_every_interior_bubble_follows_von_neumann(one_step):
    mesh, traj, kappa = one_step
    assert traj.n_frames == 2 and traj.meta["coarsen"]["steps"] == 1
    assert traj.meta["coarsen"]["t1_count"] == 0 and traj.meta["coarsen"]["t2_count"] == 0
    rate = (traj.bubble_area[1] - traj.bubble_area[0]) / (traj.time[1] - traj.time[0])
    sides = mesh.bubble_sides()
    inner = interior_bubbles(mesh)
    seen = set()
    for n in range(4, 9):
        sel = inner & (sides == n)
        if n != 6:
            assert sel.sum() >= 1, f"the test foam has no interior {n}-sided bubble"
            np.testing.assert_allclose(rate[sel] / (kappa * (n - 6)), 1.0, atol=0.02)
        else:
            assert sel.sum() >= 5
            assert np.max(np.abs(rate[sel])) < 0.02 * kappa
        seen.add(n)
    assert seen == {4, 5, 6, 7, 8}
