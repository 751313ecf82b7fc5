"""Reconstruction of rendered foams matches the known foam: bubbles, vertices, arc heights.

The truth is the mesh the frame was drawn from (films 2-4 px wide, blurred, noisy,
unevenly lit); the reconstruction never sees it. Scores: ``conftest.score``.
"""

import numpy as np
import pytest

from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import curve_films, pixel_foam, render_foam


@pytest.fixture(scope="module", params=[(2.0, 1), (3.0, 2), (4.0, 3)], ids=["w2", "w3", "w4"])
def case(request, synthetic_scores):
    width, seed = request.param
    mesh, size = pixel_foam(120, bubble_diameter=30.0, margin=10.0, seed=seed)
    curve_films(mesh, 0.08, seed)
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=seed)
    res = reconstruct_frame(img)
    return mesh, res, synthetic_scores(mesh, res)


def test_at_least_99_percent_of_bubbles_are_found_once(case):
    mesh, res, s = case
    assert s.found >= 0.99 * mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles  # no invented bubbles


def test_vertex_positions_within_one_pixel_median(case):
    _, _, s = case
    assert np.median(s.vertex_error) < 1.0
    assert np.percentile(s.vertex_error, 90) < 2.5


def test_arc_heights_within_one_pixel(case):
    _, _, s = case
    assert s.matched >= 0.95
    assert np.median(s.height_error) < 0.5
    assert np.mean(s.height_error < 1.0) >= 0.9
