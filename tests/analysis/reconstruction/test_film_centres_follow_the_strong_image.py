"""Vertices and arcs follow the films' centre lines, and the first (strong) image where every film shows twice.

The watershed line runs on whole pixels, and where a film's second image (a few px off, fainter) merges
with the first it runs between the two. The line pixels are moved to the darkness centroid across their
film, the second image taken out of the profile first (:mod:`analysis.reconstruction.filmcentre`). Truth:
the relaxed 120-bubble foam of ``tests/data/relaxed_foams`` at 34 px per bubble, its films drawn by the
renderer, the second image ``second_image`` px from the first (the truth is the first). Before, the
doubled frames below gave a median vertex error of 0.77 and 0.56 px and the single-film frame 0.31 px
(the tests fail there); before the films' shapes entered the second image's estimate, the frame of 3 px films
2.5 px apart gave 0.45 px; scores from ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import foammesh as fm
from analysis.reconstruction.filmcentre import _deghost
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"
#: name: (foam, film width px, shift length px, shift direction degrees, depth of the second image, noise seed)
DOUBLED = {
    "poly-w2-s3": ("poly120_pinned", 2.0, 3.0, 20.0, 0.7, 2),
    "bi-w2-s2": ("bidisperse120_free", 2.0, 2.0, 60.0, 0.5, 2),  # the two images merge into one band
    # merged, 3 px films 2.5 px apart: the profiles' lean alone gave a shift 0.9 px off (2.77, 1.05) at depth 0.3,
    # vertices 0.45 px off and 0.39 px towards the second image; the films' shapes made alike settle it
    "bi-w3-s2.5": ("bidisperse120_free", 3.0, 2.5, 5.0, 0.7, 7),
    # merged into one band, 3 and 2 px films 2 px apart: taking the second image out leaves 0.61 and 0.48 of the
    # profiles' asymmetry (a second image that stands apart leaves at most 0.07), so it was not found at all
    # (vertices 0.66 and 0.68 px off, 0.63 and 0.65 px towards it); a merged one is found where at most 0.8 is left
    "poly-w3-s2": ("poly120_pinned", 3.0, 2.0, -80.0, 0.6, 7),
    "bi-w2-s2-down": ("bidisperse120_free", 2.0, 2.0, -30.0, 0.6, 2),
}


def _shift(length, degrees):
    return length * np.array([np.cos(np.deg2rad(degrees)), np.sin(np.deg2rad(degrees))])


@cache
def _case(name, width, length=0.0, degrees=0.0, depth=0.0, seed=2):
    mesh, size = to_pixels(fm.io.load(DATA / f"{name}.foam.npz"), 34.0, 10.0)
    kw = {"second_image": tuple(_shift(length, degrees)), "second_depth": depth} if length else {}
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=seed, **kw)
    return mesh, reconstruct_frame(img)


def _along(mesh, res, shift):
    """Median component (px) along the shift of each reconstructed vertex's offset from the nearest true one."""
    tv = mesh.xy[mesh.vertex_ids()][mesh.vertex_degrees()[mesh.vertex_ids()] == 3]
    rv = res.mesh.xy[res.mesh.vertex_ids()]
    _, j = cKDTree(tv).query(rv)
    return float(np.median((rv - tv[j]) @ (shift / np.hypot(*shift))))


@pytest.mark.parametrize("key", DOUBLED)
def test_the_second_image_is_found_and_vertices_follow_the_first(key, synthetic_scores):
    mesh, res = _case(*DOUBLED[key])
    shift = _shift(*DOUBLED[key][2:4])
    si = res.network.second_image
    assert si is not None
    assert np.hypot(si.dx - shift[0], si.dy - shift[1]) < 0.5  # the shift, sign included
    s = synthetic_scores(mesh, res)
    assert s.found >= 0.99 * mesh.n_bubbles
    assert np.median(s.vertex_error) <= 0.3
    assert abs(_along(mesh, res, shift)) <= 0.15  # not pulled towards the second image
    assert s.matched >= 0.95 and np.median(s.height_error) <= 0.2


def test_single_films_read_to_a_fraction_of_a_pixel(synthetic_scores):
    mesh, res = _case("poly120_pinned", 3.0)
    assert res.network.second_image is None
    s = synthetic_scores(mesh, res)
    assert s.found >= 0.99 * mesh.n_bubbles
    assert np.median(s.vertex_error) <= 0.2
    assert s.matched >= 0.95 and np.median(s.height_error) <= 0.1


@pytest.mark.parametrize("delta", [2.3, -1.1, 0.1])
def test_deghost_solves_the_two_image_profile(delta):
    # a Gaussian film profile g and its image delta px off at depth d: v = g + d g(u - delta) exactly on the
    # grid (delta a multiple of the step after rounding it), so g comes back to rounding error
    step, d = 0.25, 0.6
    delta = round(delta / step) * step
    u = np.arange(-40, 41) * step
    g = np.exp(-0.5 * (u / 1.2) ** 2)
    v = g + d * np.exp(-0.5 * ((u - delta) / 1.2) ** 2)
    np.testing.assert_allclose(_deghost(v, delta, d, step), g, atol=1e-6)
