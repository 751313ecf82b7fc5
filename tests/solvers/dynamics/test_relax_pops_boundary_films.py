"""In a free cluster a film between a bubble and the outside that shrinks is popped, and relaxation goes on.

The inputs are the ones that stopped the time integration (issue 14): a film facing
the outside shrank to nothing because it could not T1. Now the bubble leaves the
boundary (a boundary T1) and the relaxation reaches Plateau's and Laplace's laws,
checked on the mesh's own geometry; without T1s the same film is named in the error.
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, SimulationError, relax
from solvers.dynamics.bench_relax import hex_cluster
from solvers.dynamics.relax import laplace_residuals


def outside_films(m):
    return {int(f) for f in m.film_ids() if m.exterior[m.he_bubble[2 * f]] or m.exterior[m.he_bubble[2 * f + 1]]}


def boundary_bubbles(m):
    nb = m.n_bubble_slots
    return {int(b) for f in outside_films(m) for b in m.he_bubble[2 * f : 2 * f + 2] if b < nb}


@pytest.mark.parametrize(
    "make",
    [lambda: fm.voronoi_foam(50, seed=1, boundary="free"), lambda: hex_cluster(100, gas="own")],
    ids=["voronoi50", "hex100-own-areas"],
)
def test_boundary_film_is_popped_and_the_cluster_relaxes(make):
    m = make()
    on_boundary = boundary_bubbles(m)
    rep = relax(m)
    assert rep.converged and rep.boundary_t1_count >= 1
    assert on_boundary - boundary_bubbles(m)  # a bubble left the boundary
    m.check(geometry=True)
    assert np.nanmax(np.abs(np.degrees(m.vertex_angles()) - 120)) < 1e-6
    r = np.sqrt(np.nanmean(m.bubble_areas()) / np.pi)
    assert np.nanmax(np.abs(laplace_residuals(m))) < 1e-6 * Params().tension / r


def test_without_t1s_the_vanishing_boundary_film_is_named():
    m = fm.voronoi_foam(50, seed=1, boundary="free")
    with pytest.raises(SimulationError, match=r"film \d+ shrinks to nothing") as err:
        relax(m, t1=False)
    f = int(err.value.element.split()[1])
    assert f in outside_films(m)
    m.check()
