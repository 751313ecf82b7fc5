"""An aged (coarsened) initial foam is in the coarsening regime: mu2 below Poisson-Voronoi's, Lewis's law.

Independent truths: the side-number variance of the Poisson-Voronoi tessellation it starts
from, mu2 = 1.781 (Hinde & Miles 1980), which coarsening lowers towards the scaling state's
~1.2-1.5 (Glazier, Stavans); Lewis's law, the mean area of n-sided bubbles growing linearly
with n (the small bubbles, the ones that shrink by von Neumann's law, have few sides);
and gas diffusion only moves gas between bubbles of a gas-tight raft (total kept).
"""

import numpy as np

from solvers.dynamics.initial import initial_foam, short_film_fraction
from solvers.dynamics.permeation import interior_bubbles


def test_coarsened_raft_has_lewis_law_and_lower_mu2():
    m = initial_foam(60, "coarsened", seed=2, coarsen_factor=2.0)
    m.check(geometry=True)
    assert 45 <= m.n_bubbles <= 60
    f = short_film_fraction(m)
    assert f["mu2"] < 1.78
    bub = interior_bubbles(m)
    n = m.bubble_sides()[bub]
    a = m.bubble_areas()[bub]
    assert np.polyfit(n, a / a.mean(), 1)[0] > 0.1  # Lewis: area grows with the number of sides
    assert np.corrcoef(n, a)[0, 1] > 0.5
    assert f["area_cv"] > 0.5  # broader than the Poisson-Voronoi start it came from would be after Lloyd steps
