"""Relaxation reaches the closed-form equilibria: the circle, the standard double bubble, Plateau and Laplace."""

import numpy as np
import pytest
from foamtesting import standard_double_bubble

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.energy import mesh_free_energy
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.relax import laplace_residuals

LAM = Params().tension


def test_single_free_bubble_becomes_a_circle_with_laplace_pressure():
    m = fm.from_polygons([[(0, 0), (5e-3, 0), (5e-3, 5e-3), (0, 5e-3)]], boundary="free")
    rep = relax(m)
    assert rep.converged
    a = m.bubble_areas()[0]
    r = np.sqrt(a / np.pi)
    assert m.bubble_perimeters()[0] == pytest.approx(2 * np.pi * r, rel=1e-9)
    assert np.allclose(m.film_curvatures()[m.film_ids()], 1 / r, rtol=1e-8)  # every arc on one circle
    assert m.bubble_pressures()[0] - m.p_ext == pytest.approx(LAM / r, rel=1e-6)


@pytest.mark.parametrize(
    "polys",
    [
        [[(0, 0), (5e-3, 0), (5e-3, 5e-3), (0, 5e-3)], [(5e-3, 0), (1e-2, 0), (1e-2, 5e-3), (5e-3, 5e-3)]],
        [[(0, 0), (5e-3, 0), (5e-3, 5e-3), (0, 5e-3)], [(5e-3, 0), (8e-3, 0), (8e-3, 3e-3), (5e-3, 3e-3)]],
    ],
    ids=["equal", "unequal"],
)
@pytest.mark.parametrize("fixed", ["gas", "area"])
def test_double_bubble_from_two_squares_is_the_standard_double_bubble(polys, fixed):
    m = fm.from_polygons(polys, boundary="free")
    a0 = m.bubble_areas()
    assert relax(m, fixed=fixed).converged
    if fixed == "area":
        assert m.bubble_areas() == pytest.approx(a0, rel=1e-9)
    a = m.bubble_areas()
    big = int(np.argmax(a))
    perimeter, kappa_mid = standard_double_bubble(a[big], a[1 - big])
    assert m.total_film_length() == pytest.approx(perimeter, rel=1e-4)
    ang = np.degrees(m.vertex_angles())
    assert np.abs(ang - 120).max() < 0.1
    mid = [f for f in m.film_ids() if not m.exterior[m.he_bubble[2 * f]] and not m.exterior[m.he_bubble[2 * f + 1]]]
    assert len(mid) == 1
    f = mid[0]
    p = m.bubble_pressures()
    dp = p[m.he_bubble[2 * f]] - p[m.he_bubble[2 * f + 1]]
    kappa = m.film_curvatures()[f]
    assert kappa == pytest.approx(dp / LAM, rel=1e-6, abs=1e-6)  # abs: P0 round-off (1e-11 Pa) over lambda
    assert abs(kappa) == pytest.approx(abs(kappa_mid), rel=1e-3, abs=1e-6)


@pytest.mark.parametrize("method", ["newton", "flow", "continuation"])
def test_relaxed_voronoi_foam_obeys_plateau_and_laplace(method):
    m = fm.voronoi_foam(25, seed=2, boundary="free")
    e0 = mesh_free_energy(m, Params(model="variational"))
    rep = relax(m, method=method)
    assert rep.converged
    assert rep.energy_drop > 0 and mesh_free_energy(m, Params(model="variational")) < e0
    m.check(geometry=True)
    ang = np.degrees(m.vertex_angles())
    assert np.nanmax(np.abs(ang - 120)) < 0.5
    scale = LAM / np.sqrt(np.nanmean(m.bubble_areas()) / np.pi)  # lambda / R of a typical bubble
    assert np.nanmax(np.abs(laplace_residuals(m))) < 1e-3 * scale


def test_relax_refuses_an_unknown_method_by_name():
    m = fm.voronoi_foam(9, seed=1, boundary="free")
    before = m.xy.copy()
    with pytest.raises(ValueError, match="newton"):
        relax(m, method="bogus")
    assert np.array_equal(m.xy, before, equal_nan=True)


def test_film_length_never_increases_at_fixed_gas():
    """Free energy (and so, at nearly fixed volumes, the film length) only goes down without a drive."""
    m = fm.voronoi_foam(16, seed=4, boundary="free")
    p = Params(model="variational", film_drag_exponent=1.0, film_drag=5e-3, max_speed=1e9)
    ev = Evolver(m, p, t1=False)
    lengths, energies = [m.total_film_length()], [mesh_free_energy(m, p)]
    t = 0.0
    for _ in range(30):
        t = ev.advance(t, t + 0.05)
        lengths.append(m.total_film_length())
        energies.append(mesh_free_energy(m, p))
    assert np.all(np.diff(energies) <= 1e-15)
    # The gas term changes by far less than the tension term: length itself is monotone.
    assert np.all(np.diff(lengths) <= 1e-12 * lengths[0])
    assert lengths[-1] < lengths[0]
