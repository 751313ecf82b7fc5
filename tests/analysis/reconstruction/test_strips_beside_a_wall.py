"""A sliver beside a wall's line is told from a gap by the length of the lines bounding it (by construction).

A strip between a long straight line (a wall, drawn 1 px wide and fainter than the films, as a thin box line
is) and a short film parallel to it is beside a wall (:func:`analysis.reconstruction.strips.beside_a_wall`);
a gap between a short film and its second image is not (both end at the film's junctions), nor one between a
wall's film and its second image (a long line on both sides). Then a single-film render of a foam in a box
drawn as a 1 px line reads as single films: the strips that the line cuts off the outside cells counted as
gaps between doubled films before (sliver share 0.031, over the 0.025 limit).
"""

import numpy as np
import pytest
from foamtesting import foam_in_a_box
from scipy import ndimage

from analysis.reconstruction.components import label_moments
from analysis.reconstruction.markers import MIN_SLIVER_SHARE
from analysis.reconstruction.segment import segment
from analysis.reconstruction.strips import beside_a_wall

D, W = 30.0, 3.0  # bubble diameter and film width (px)


def _strip(left: tuple[float, int, int], right: tuple[float, int, int], inverted: bool = False) -> bool:
    """A 5 x 20 px strip at x 101-105, y 90-109, between a line at x 100 (depth, rows y0..y1) and a 3 px film at
    x 106-108 (depth, rows y0..y1), gas 1.0 elsewhere, blurred by 1 px: is it beside a wall?"""
    img = np.ones((200, 200))
    for x, (depth, y0, y1) in ((np.s_[100:101], left), (np.s_[106:109], right)):
        img[y0:y1, x] = 1.0 - depth
    img[60:62, 60:140] = 0.3  # a film across, for the gas level and the films' depth nearby
    img = ndimage.gaussian_filter(img, 1.0)
    if inverted:  # films bright, as the flooding levels have them
        img = 1.0 - img
    mask = np.zeros(img.shape, bool)
    mask[90:110, 101:106] = True
    markers, n, mom, origin = label_moments(mask)
    assert n == 1
    films = "bright" if inverted else "dark"
    return bool(beside_a_wall(img, markers, np.array([1]), (mom, origin), D, W, films=films)[0])


@pytest.mark.parametrize("inverted", [False, True])
def test_a_strip_beside_a_long_line_is_beside_a_wall(inverted):
    # the wall's line runs from y 0 to 200 (6.7 bubble diameters), the film beside the strip y 85-115
    assert _strip((0.5, 0, 200), (0.7, 85, 115), inverted)


def test_a_gap_between_a_film_and_its_second_image_is_not():
    # a film (y 85-115) and its second image (half the depth) beside it: both end at the film's junctions
    assert not _strip((0.35, 85, 115), (0.7, 85, 115))


def test_a_gap_between_a_walls_film_and_its_second_image_is_not():
    # both lines long: the wall's film and its second image
    assert not _strip((0.35, 0, 200), (0.7, 0, 200))


def test_a_box_drawn_as_a_thin_line_reads_as_single_films():
    img, _, _, _ = foam_in_a_box(102, 1, 5, 0.0)
    seg = segment(img, roi=None)
    assert seg.stats["sliver_share"] < MIN_SLIVER_SHARE  # 0.031 before
    assert seg.stats["n_slivers"] == 0
