"""Newton's relaxation never accepts a state with crossing films (Phi sees signed areas only).

A pinned container at fixed areas, half the bubbles ten times the other half's area (total kept): the
small bubbles on the wall cannot leave it (films on or at a pinned wall do not T1), so these targets
have no equilibrium in the container. Before, Newton went through the wall ("converged", or failed on a
film ending on the wall) and left films crossing; now it stops with the two films named and a valid mesh.
"""

import numpy as np
import pytest
from foamtesting import bidisperse_targets

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.errors import SimulationError


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_impossible_targets_in_a_pinned_container_stop_with_named_films_and_no_crossing(seed):
    m = fm.voronoi_foam(16, seed=seed)
    with pytest.raises(SimulationError, match=r"(films \d+ and \d+ of .*pressed|film \d+ shrinks).*pinned") as err:
        relax(m, areas=bidisperse_targets(m))
    assert err.value.element.startswith("film ")
    # The mesh itself, at the last accepted iterate: no crossing outside the Plateau borders (relax's margin, the
    # T1 length; there two films of a pinned corner do meet again, seed 1: films 5 and 23)
    m.check(geometry=True, near=Params().t1_length)
    err.value.last_good.check(geometry=True, near=Params().t1_length)


def test_the_same_targets_in_a_free_cluster_are_met_without_crossing():
    m = fm.voronoi_foam(16, seed=1, boundary="free")
    target = bidisperse_targets(m)
    rep = relax(m, areas=target)
    assert rep.converged
    bub = m.bubble_ids()
    assert np.abs(m.bubble_areas()[bub] / target[bub] - 1).max() < 1e-9
    m.check(geometry=True)
