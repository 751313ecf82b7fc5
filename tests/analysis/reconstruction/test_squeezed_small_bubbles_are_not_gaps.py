"""A squeezed small bubble lies between two films; the gap between a film and its second image does not.

Both make markers of a sliver's shape (small, elongated, thin), and a frame with enough of them is read as
doubled-filmed (their markers become candidates for dropping, the area floor rises). Across the marker the
two differ (``analysis.reconstruction.pairing.two_film_slivers``): a squeezed small bubble is bounded by two
real films of the same depth with gas between them; a gap by a film and a fainter second image, or by two
lines so close that the gap stays darker than the gas. Truth by construction below, then a 1:10
bidisperse relaxed foam (``tests/data/relaxed_foams``, seed 4, which no other test uses) rendered with
single films at 34 px per bubble: its squeezed small bubbles were 6-17% sliver-shaped markers, the frame
was read as doubled and 112-114 of 120 bubbles were found. Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import foammesh as fm
from analysis.reconstruction.components import label_moments
from analysis.reconstruction.markers import MIN_SLIVER_SHARE, select_markers
from analysis.reconstruction.pairing import two_film_slivers
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


def _strip(upper, lower, gap_level=1.0, gap=(28, 33)):
    """A bright strip (rows gap[0]..gap[1]-1, level ``gap_level``) between a line of depth ``upper`` above it
    and one of depth ``lower`` below it (2 px each), on gas of level 1; blurred 0.8 px. The marker: the strip."""
    g = np.ones((64, 96))
    g[gap[0] - 2 : gap[0], 10:86] = 1.0 - upper
    g[gap[1] : gap[1] + 2, 10:86] = 1.0 - lower
    g[gap[0] : gap[1], 10:86] = gap_level
    g = ndimage.gaussian_filter(g, 0.8)
    marker = np.zeros(g.shape, dtype=bool)
    marker[gap[0] : gap[1], 20:76] = True
    labels, n, mom, origin = label_moments(marker)
    assert n == 1
    return two_film_slivers(g, labels, np.array([1]), (mom, origin), 40.0, 2.0)[0]


def test_a_strip_between_two_equal_films_with_gas_is_a_bubble():
    assert _strip(0.6, 0.6)
    assert _strip(0.6, 0.57)  # 5% shallower: still the same depth


def test_a_strip_between_a_film_and_its_fainter_second_image_is_a_gap():
    assert not _strip(0.6, 0.3)  # the second image at half the depth
    assert not _strip(0.3, 0.6)  # on either side


def test_a_strip_darker_than_the_gas_between_two_close_lines_is_a_gap():
    assert not _strip(0.6, 0.6, gap_level=0.6)  # the interior 1/3 of the way up from the lines to the gas


@cache
def _case(width):
    mesh, size = to_pixels(fm.io.load(DATA / "bidisperse120_free_seed4.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    return mesh, reconstruct_frame(img)


@pytest.mark.parametrize("width", [2.0, 4.0])
def test_single_films_of_a_bidisperse_foam_are_not_read_as_doubled(width, synthetic_scores):
    mesh, res = _case(width)
    bi = mesh.bubble_areas()[mesh.bubble_ids()]
    assert np.unique(np.round(bi / bi.min(), 6)).tolist() == [1.0, 10.0]  # the truth: areas 1:10
    assert res.segmentation.stats["sliver_share"] < MIN_SLIVER_SHARE
    s = synthetic_scores(mesh, res)
    assert s.found >= 0.99 * mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles  # no bubble made of a squeezed one's pieces
    assert np.median(s.vertex_error) <= 0.5


def _grid(second_image):
    """Square bubbles 30 px apart (films 2 px, depth 0.6, on gas of level 1), a bright strip 2 px high along the
    top border above the first row of films and one 2 px wide along the left border; with ``second_image``,
    every third row of horizontal films has a second image of half the depth 4 px below it. Interiors: brighter
    than 0.8."""
    g = np.ones((302, 302))
    for k in range(2, 302, 30):
        g[:, k : k + 2] = 0.4
        g[k : k + 2, :] = 0.4
        if second_image and k % 90 == 2:
            g[k + 5 : k + 7, :] *= 0.7
    g = ndimage.gaussian_filter(g, 0.5)
    return g, g > 0.8


@pytest.mark.parametrize("second_image", [False, True])
def test_strips_along_the_border_alone_make_no_doubled_films(second_image):
    g, interior = _grid(second_image)
    info = select_markers(interior, None, 30.0, 1.0, 4.0, image=g, film_width=2.0)[2]
    # the strips cut by the border are slivers by their shape, as the gaps are
    _, _, old, _ = select_markers(interior, None, 30.0, 1.0, 4.0)
    assert old["doubled"] and old["sliver_share"] > 0.05
    # the border's strips (a line on one side only) count for no doubled films where they are all there is,
    # and as gaps where the frame shows gaps between a film and its second image (as the x4 bench frame and
    # crops of the development frames, whose gaps the border cuts, need)
    assert info["doubled"] == second_image
    assert (info["sliver_share"] > MIN_SLIVER_SHARE) if second_image else info["sliver_share"] == 0.0
