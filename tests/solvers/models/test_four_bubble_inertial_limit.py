"""The paper's inertial four-bubble model by RK4 tends to the overdamped one as the masses vanish, linearly."""

import numpy as np
import pytest

from solvers.dynamics.errors import SimulationError
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax
from solvers.models.four_bubble import LEFT, central_vertices, four_bubble_mesh, four_bubble_paths
from solvers.models.inertial_rk4 import rk4_sine


def test_inertial_paths_approach_the_overdamped_limit_linearly_in_the_mass():
    ref = four_bubble_paths(0.7, 1.0, samples=50)  # the implicit overdamped solver
    span = np.ptp(ref["vertex_xy"][:, ref["a"], 0])  # ~0.9 mm
    dev = []
    for m in (4e-5, 1e-5):  # kg; inertial times m / vertex_drag of 8 and 2 ms
        run = four_bubble_paths(0.7, 1.0, samples=50, dynamics="inertial", params=Params(vertex_mass=m, film_mass=m))
        assert run["vertex_xy"].shape == ref["vertex_xy"].shape
        dev.append(float(np.abs(run["vertex_xy"] - ref["vertex_xy"]).max()))
    assert dev[1] < 0.01 * span
    # First order in the mass. Not exactly 4: the overdamped rate inverts a slightly different
    # regularisation of the film drag near its crossover speed (up to ~3% apart there), a
    # mass-independent floor of ~5e-7 m here.
    assert 3.0 < dev[0] / dev[1] < 4.5


def test_rk4_step_above_the_stability_limit_is_refused():
    with pytest.raises(ValueError, match="stable step"):
        four_bubble_paths(0.7, 1.0, samples=10, dynamics="inertial", dt=1e-3)


def test_unknown_variant_names_the_option():
    with pytest.raises(ValueError, match="boundary must be one of"):
        four_bubble_paths(0.7, 1.0, boundary="walls")
    with pytest.raises(ValueError, match="disorder must be one of"):
        four_bubble_paths(0.7, 1.0, disorder="bottom")


def test_a_film_below_the_t1_length_stops_the_inertial_run_naming_it():
    mesh = four_bubble_mesh(0.7)
    relax(mesh)
    a, b = central_vertices(mesh)
    ends = mesh.he_origin.reshape(-1, 2)
    central = int(np.flatnonzero((np.sort(ends, axis=1) == sorted((a, b))).all(axis=1))[0])  # A-B, ~1.5 mm
    p = Params(vertex_mass=1e-5, film_mass=1e-5, t1_length=2e-3, t1_new_length=3e-3)
    with pytest.raises(SimulationError, match="no T1s") as err:
        rk4_sine(mesh, p, period=1.0, active=[LEFT], fraction=0.3, samples=10)
    assert err.value.element == f"film {central}"
