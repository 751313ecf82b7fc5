"""Relaxation at fixed areas: every area on its target, the pressures the multipliers, bad targets refused.

Independent truths: the targets themselves, Young-Laplace's closed form for one
bubble (``P - p_ext = lambda / R`` for a circle of area ``pi R^2``), Plateau's
120 degrees and Laplace's law on the mesh's own gas pressures after the gas was
rewritten from the multipliers.
"""

import numpy as np
import pytest
from foamtesting import bidisperse_targets

import foammesh as fm
from solvers import Params, SimulationError, relax
from solvers.dynamics.relax import laplace_residuals

P = Params()


@pytest.mark.parametrize("boundary", ["free", "pinned"])
def test_targets_half_to_twice_the_areas_are_met_to_1e9(boundary):
    m = fm.voronoi_foam(20, seed=7 if boundary == "free" else 0, boundary=boundary)
    a = m.bubble_areas()
    target = a * np.random.default_rng(1).uniform(0.5, 2.0, a.size)
    rep = relax(m, areas=target)
    assert rep.converged
    assert np.abs(m.bubble_areas() / target - 1).max() < 1e-9
    m.check(geometry=True)
    ang = np.degrees(m.vertex_angles())[~m.pinned]
    assert np.nanmax(np.abs(ang - 120)) < 0.1
    r = np.sqrt(np.nanmean(m.bubble_areas()) / np.pi)
    assert np.nanmax(np.abs(laplace_residuals(m, P))) < 1e-6 * P.tension / r  # on the rewritten gas's pressures


def test_one_bubble_at_a_target_area_is_a_circle_at_laplace_pressure():
    m = fm.from_polygons([[(0, 0), (4e-3, 0), (4e-3, 6e-3), (0, 6e-3)]], boundary="free")
    target = 3e-5  # m^2, 1.25 times the rectangle
    rep = relax(m, areas=[target])
    assert rep.converged
    r = np.sqrt(target / np.pi)
    assert m.bubble_areas()[0] == pytest.approx(target, rel=1e-9)
    assert m.total_film_length() == pytest.approx(2 * np.pi * r, rel=1e-9)
    assert rep.overpressure[0] == pytest.approx(P.tension / r, rel=1e-7)
    assert m.bubble_pressures()[0] - P.p_ext == pytest.approx(P.tension / r, rel=1e-6)


def test_dimensionless_unit_area_bubbles_like_evolvers():
    """Unit tension and gap, no atmosphere: the energy is the film length, the multipliers are curvatures."""
    m = fm.voronoi_foam(12, seed=3, boundary="free", bubble_diameter=2 / np.sqrt(np.pi), gap=1.0, p_ext=0.0)
    unit = Params(tension=1.0, gap=1.0, p_ext=0.0, t1_length=2e-2, t1_new_length=6e-2)
    rep = relax(m, unit, areas=np.ones(m.n_bubble_slots))
    assert rep.converged
    assert np.abs(m.bubble_areas() - 1).max() < 1e-9
    assert rep.energy == pytest.approx(m.total_film_length(), rel=1e-12)
    assert np.nanmax(np.abs(laplace_residuals(m, unit))) < 1e-6


@pytest.mark.parametrize("bad", [0.0, -1e-5, np.nan, np.inf])
def test_a_target_that_is_not_a_positive_area_is_refused_by_bubble(bad):
    m = fm.voronoi_foam(9, seed=1, boundary="free")
    target = m.bubble_areas()
    target[4] = bad
    before = (m.xy.copy(), m.height.copy(), m.gas.copy())
    with pytest.raises(ValueError, match="bubble 4"):
        relax(m, areas=target)
    assert all(np.array_equal(x, y, equal_nan=True) for x, y in zip(before, (m.xy, m.height, m.gas), strict=True))


def test_a_bubble_squeezed_to_a_hundredth_still_meets_its_target():
    m = fm.voronoi_foam(16, seed=4, boundary="free", numbering="seeds")
    target = m.bubble_areas()
    target[5] *= 1e-2
    rep = relax(m, areas=target)
    assert rep.converged and rep.t1_count > 0  # it loses neighbours on the way
    assert np.abs(m.bubble_areas() / target - 1).max() < 1e-9
    m.check(geometry=True)


def test_a_wall_film_squeezed_to_nothing_is_named_and_the_mesh_stays_valid():
    """In a container a film ending on the wall cannot T1: with these targets there is no equilibrium.

    Newton stops where two films of bubble 8 are pressed together (before the crossing check, it went
    through them and on until film 41, ending on the wall, shrank to nothing, leaving crossed films).
    """
    m = fm.voronoi_foam(20, seed=1, numbering="seeds")
    target = m.bubble_areas() * np.random.default_rng(1).uniform(0.5, 2.0, m.n_bubble_slots)
    with pytest.raises(SimulationError, match=r"(film \d+ shrinks|films \d+ and \d+ of bubble \d+).*pinned") as err:
        relax(m, areas=target)
    assert err.value.element.startswith("film ")
    m.check(geometry=True)


def test_a_bidisperse_cluster_one_to_ten_meets_its_areas_through_t1s():
    # Half the bubbles (at random) ten times the other half's area, the total kept: per-bubble
    # ratios 0.18x-1.8x of the current areas, reached through the staged targets and T1s.
    m = fm.voronoi_foam(50, seed=1, boundary="free")
    bub = m.bubble_ids()
    target = bidisperse_targets(m)
    rep = relax(m, areas=target)
    assert rep.converged
    assert rep.t1_count > 0  # the small bubbles cannot reach their areas in the Voronoi topology
    assert np.abs(m.bubble_areas()[bub] / target[bub] - 1).max() < 1e-9
    m.check(geometry=True)
    ang = np.degrees(m.vertex_angles())[~m.pinned]
    assert np.nanmax(np.abs(ang - 120)) < 0.1
