"""The relaxed 100-bubble cluster is Surface Evolver's equilibrium: energies within 2e-4 of Evolver's, extrapolated.

Independent truth: Surface Evolver (K. Brakke), which minimises the length of
straight-edge polygons at fixed body areas; refined three times (2 to 16 edges per
film) its energy converges as 1/m^2 and is extrapolated to infinitely many
segments. The cluster is the issue's: the Voronoi cells of a jittered hexagonal
lattice, every target the mean area. Evolver started from foammesh's equilibrium
keeps it (same neighbour pairs) at the same energy; Evolver started from the
polygons finds its own final topology, and where it differs, foammesh started from
Evolver's final state keeps that topology too at Evolver's energy: two local minima
of the same problem, each confirmed by the other code.
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics import surface_evolver as se
from solvers.dynamics.bench_relax import hex_cluster

pytestmark = pytest.mark.skipif(not se.available(), reason="Surface Evolver ('evolver') is not installed")
TOL = 2e-4


def test_relaxed_cluster_is_an_evolver_equilibrium_and_evolvers_own_is_a_foammesh_one(tmp_path):
    m = hex_cluster(100, gas="mean")
    targets = np.full(m.n_bubble_slots, np.nanmean(m.bubble_areas()))
    start = m.copy()
    rep = relax(m, areas=targets)
    assert rep.converged and rep.max_area_error < 1e-9
    ours = set(se.neighbour_pairs(m))

    check = se.run_evolver(m, targets)
    e = np.array(check.energies)
    ratios = (e[:-2] - e[1:-1]) / (e[1:-1] - e[2:])
    assert np.all((ratios > 3.5) & (ratios < 4.5))  # 1/m^2 convergence: the extrapolation holds
    assert check.pairs == ours
    assert abs(m.total_film_length() / check.extrapolated - 1) < TOL

    own = se.run_evolver(start, targets, dump=tmp_path / "final.dmp")
    if own.pairs == ours:
        assert abs(m.total_film_length() / own.extrapolated - 1) < TOL
    else:  # Evolver's path popped other films: its minimum must be one of ours too
        p = Params()
        theirs = fm.read_evolver(tmp_path / "final.dmp", scale=own.unit, tension=p.tension, gap=p.gap)
        assert set(se.neighbour_pairs(theirs)) == own.pairs
        again = relax(theirs, p, areas=targets)
        assert again.converged and again.t1_count == 0
        assert set(se.neighbour_pairs(theirs)) == own.pairs
        assert abs(theirs.total_film_length() / own.extrapolated - 1) < TOL
