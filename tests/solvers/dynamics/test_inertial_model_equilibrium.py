"""The inertial (paper's second-order) foam model, integrated by Dormand-Prince, settles on Plateau and Laplace."""

import numpy as np

import foammesh as fm
from solvers import Params
from solvers.dynamics.integrate import dopri, rk4
from solvers.dynamics.relax import laplace_residuals
from solvers.dynamics.system import FoamSystem


def test_inertial_double_bubble_settles_to_plateau_and_laplace():
    sq = [[(0, 0), (5e-3, 0), (5e-3, 5e-3), (0, 5e-3)], [(5e-3, 0), (8e-3, 0), (8e-3, 3e-3), (5e-3, 3e-3)]]
    m = fm.from_polygons(sq, boundary="free")
    p = Params(vertex_mass=1e-4, film_mass=1e-4)
    s = FoamSystem(m, p, inertial=True)
    ts, ys = dopri(s.rate, 0.0, s.state(), 8.0, rtol=1e-8, atol=1e-12)
    s.load(ys[-1])
    assert np.nanmax(np.abs(np.degrees(m.vertex_angles()) - 120)) < 0.5
    r = np.sqrt(m.bubble_areas().min() / np.pi)
    assert np.nanmax(np.abs(laplace_residuals(m, p))) < 5e-3 * p.tension / r
    assert np.abs(ys[-1][s.n :]).max() < 1e-4  # nearly at rest: velocities (m/s) have decayed


def test_rk4_is_fourth_order_on_an_exact_solution():
    """RK4 on y' = -y: the error at t = 1 falls 16-fold when the step halves."""
    errs = [abs(rk4(lambda t, y: -y, 0.0, np.ones(1), 1.0, dt)[1][-1, 0] - np.exp(-1.0)) for dt in (0.1, 0.05)]
    assert 15 < errs[0] / errs[1] < 17


def test_dopri_meets_its_tolerance_on_an_exact_solution():
    ts, ys = dopri(lambda t, y: np.array([y[1], -y[0]]), 0.0, np.array([0.0, 1.0]), 10.0, rtol=1e-9, atol=1e-12)
    assert abs(ys[-1, 0] - np.sin(10.0)) < 1e-7
