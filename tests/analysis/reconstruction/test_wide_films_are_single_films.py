"""A squeezed small bubble between wide films is a bubble, though its narrow interior stays below the gas level.

Between two films 6 px wide, the gas of a small bubble squeezed between two larger ones is a strip a few px
across, which the blur keeps darker than the gas (its brightest point 0.4-0.7 of the way up from the films):
``analysis.reconstruction.pairing.two_film_slivers`` took such markers for the gaps between a film and its
second image, enough of them to read the frame as doubled-filmed. Its two bounding lines are the frame's films,
as deep as the films nearby, and it is narrow (a wide interior that stays dark is no gas: the existing
``test_a_strip_darker_than_the_gas_between_two_close_lines_is_a_gap``); the gaps of a doubled frame lie between
lines fainter than the films nearby (each one image of a film, where the frame's deepest lines are the two
images on top of each other). Truth by
construction below, then a 1:10 bidisperse relaxed foam (``tests/data/relaxed_foams``, seed 15, which no other
test uses) rendered with single films 6 px wide at 34 px per bubble: it was read as doubled (sliver share
0.041-0.050) and 111 of 120 bubbles were found. Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
from scipy import ndimage

import foammesh as fm
from analysis.reconstruction.components import label_moments
from analysis.reconstruction.markers import MIN_SLIVER_SHARE
from analysis.reconstruction.pairing import MIN_INTERIOR, _profiles, principal_axes, two_film_slivers
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


def _narrow_strip(depth, films=None):
    """A gas strip 2 px high (rows 30-31, level 1) between two lines 6 px wide of depth ``depth``, blurred 1 px;
    with ``films``, two lines of that depth across the whole image 20 px above and below. The marker: the strip.
    Returns (two films?, the interior's rise)."""
    g = np.ones((64, 96))
    g[24:30, 10:86] = 1.0 - depth
    g[32:38, 10:86] = 1.0 - depth
    if films is not None:
        g[4:10, :] = 1.0 - films
        g[54:60, :] = 1.0 - films
    g = ndimage.gaussian_filter(g, 1.0)
    marker = np.zeros(g.shape, dtype=bool)
    marker[30:32, 20:76] = True
    labels, n, mom, origin = label_moments(marker)
    assert n == 1
    ids = np.array([1])
    rise = _profiles(g.astype(np.float32), labels, ids, principal_axes(ids, (mom, origin)), 8.0, 40)[0, 1]
    return two_film_slivers(g, labels, ids, (mom, origin), 40.0, 4.0)[0], rise


def test_a_narrow_strip_between_the_frames_films_is_a_bubble():
    two, rise = _narrow_strip(0.6)
    assert rise < MIN_INTERIOR  # the blur keeps the narrow gas below the gas level
    assert two
    assert _narrow_strip(0.6, films=0.6)[0]  # the films nearby as deep as its lines
    assert _narrow_strip(0.6, films=0.65)[0]


def test_a_narrow_strip_between_lines_fainter_than_the_films_nearby_is_a_gap():
    assert not _narrow_strip(0.3, films=0.6)[0]  # lines at half the films' depth
    assert not _narrow_strip(0.5, films=0.9)[0]


@cache
def _case(render_seed):
    mesh, size = to_pixels(fm.io.load(DATA / "bidisperse120_free_seed15.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=6.0, blur=0.8, noise=0.04, gradient=0.35, seed=render_seed)
    return mesh, reconstruct_frame(img)


def test_six_px_films_of_a_bidisperse_foam_are_single_films(synthetic_scores):
    mesh, res = _case(1)
    bi = mesh.bubble_areas()[mesh.bubble_ids()]
    assert np.unique(np.round(bi / bi.min(), 6)).tolist() == [1.0, 10.0]  # the truth: areas 1:10
    assert res.segmentation.stats["sliver_share"] < MIN_SLIVER_SHARE
    s = synthetic_scores(mesh, res)
    assert s.found >= 0.99 * mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles  # no bubble made
    assert np.median(s.vertex_error) <= 0.5
