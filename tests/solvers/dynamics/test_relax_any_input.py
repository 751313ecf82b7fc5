"""Relaxation takes foams the builders did not make: near-degenerate polygons, pixel units.

Independent truths: Plateau's 120 degrees on the mesh's own arc tangents, the targets,
and scale invariance (at fixed areas the equilibrium shape does not depend on the unit
of length: the same foam in pixels relaxes to the foam in metres divided by the scale).
"""

import numpy as np
import pytest
from scipy.spatial import Voronoi

import foammesh as fm
from solvers import Params, relax


def square_lattice_polygons(k=4, jitter=1e-3, spacing=4.4e-3, seed=0):
    """Voronoi cells of a (2k+1)^2 square lattice whose seeds move by ``jitter`` spacings: every four-fold
    corner splits into two three-fold ones joined by a film ~``jitter`` of the bubble size."""
    i, j = np.meshgrid(np.arange(-k - 2, k + 3), np.arange(-k - 2, k + 3))
    p = np.column_stack([i.ravel(), j.ravel()]) * spacing
    inner = (np.abs(i.ravel()) <= k) & (np.abs(j.ravel()) <= k)
    p = p + np.random.default_rng(seed).normal(scale=jitter * spacing, size=p.shape)
    vor = Voronoi(p)
    return [vor.vertices[vor.regions[vor.point_region[q]]] for q in np.flatnonzero(inner)]


@pytest.mark.parametrize("fixed", ["gas", "area"])
def test_polygons_with_films_a_thousandth_of_a_bubble_relax(fixed):
    m = fm.from_polygons(square_lattice_polygons(), boundary="free")
    size = np.sqrt(np.nanmean(m.bubble_areas()))
    lengths = m.film_lengths()[m.film_ids()]
    assert lengths.min() < 1e-3 * size and (lengths < 1e-2 * size).sum() > 50
    a0 = m.bubble_areas()
    rep = relax(m, fixed=fixed)
    assert rep.converged and rep.t1_count > 0
    m.check(geometry=True)
    assert np.nanmax(np.abs(np.degrees(m.vertex_angles()) - 120)) < 1e-6
    if fixed == "area":
        assert np.abs(m.bubble_areas() / a0 - 1).max() < 1e-9


def test_the_same_foam_in_pixels_relaxes_to_the_same_shape():
    scale = 2.5e-5  # m per pixel: 5 mm bubbles are 200 px across
    metres = fm.voronoi_foam(30, seed=6, boundary="free")
    pixels = metres.copy()
    pixels.xy /= scale
    pixels.height /= scale
    p_m = Params()
    p_px = Params(gap=1.0, t1_length=p_m.t1_length / scale, t1_new_length=p_m.t1_new_length / scale)
    rep_m = relax(metres, p_m, fixed="area")
    rep_px = relax(pixels, p_px, fixed="area")
    assert rep_m.converged and rep_px.converged and rep_m.t1_count == rep_px.t1_count
    v = metres.vertex_ids()
    size = np.sqrt(np.nanmean(metres.bubble_areas()))
    assert np.abs(pixels.xy[v] * scale - metres.xy[v]).max() < 1e-9 * size
    assert pixels.total_film_length() * scale == pytest.approx(metres.total_film_length(), rel=1e-10)
