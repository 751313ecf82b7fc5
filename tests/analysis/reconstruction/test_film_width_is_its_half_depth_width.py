"""The reported film width is the full width at half depth of the films' profile, at any magnification or crop.

Truth from the construction: :func:`~analysis.reconstruction.synth.render_foam` covers a pixel whose centre is
``d`` px from a film by ``clip(w / 2 + 0.5 - d, 0, 1)`` and blurs the cover with a Gaussian of ``sigma`` px,
so a film's profile across it is that cover convolved with the Gaussian; its full width at half depth is
computed here on a fine grid, independently of the estimate. One relaxed foam is rendered at x0.5, x1, x2,
x4 (film width and blur scaled): the width read must be that of the construction, within 10%, at each.
Before, the film mask's width per skeleton pixel was reported: 1 px films read 2.06, 2.22, 1.33 px per x1
pixel at x1, x2, x4 (truth 2.12, 2.04, 2.02) and 6 px films 4.81 px; a render with 30 px empty margins,
mirrored, read 1.61 px for 3 px films and a 512^2 frame with 80 px margins 1.09 px (truth 3.16).
"""

from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.scale import estimate_scale
from analysis.reconstruction.synth import pixel_foam, render_foam, to_pixels

FOAMS = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


def test_the_truth_of_a_wide_film_is_its_width(half_depth_truth):
    assert abs(half_depth_truth(6.0, 0.8) - 6.0) < 0.02
    assert abs(half_depth_truth(1.0, 0.8) - 2.12) < 0.02  # blur and pixel widen a thin film


@pytest.mark.parametrize("mag", [0.5, 1.0, 2.0, 4.0])
@pytest.mark.parametrize("width", [1.0, 2.0, 3.0, 6.0])
def test_film_width_at_any_magnification(width, mag, half_depth_truth):
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0 * mag, 10.0 * mag)
    w, blur = width * mag, 0.8 * mag
    img = render_foam(mesh, (size, size), film_width=w, blur=blur, noise=0.02, gradient=0.3, seed=1)
    got = estimate_scale(img).film_fwhm
    assert abs(got / half_depth_truth(w, blur) - 1.0) < 0.10


@pytest.mark.parametrize(("side", "n", "margin", "mirror"), [(1024, 1250, 30.0, True), (512, 300, 80.0, False)])
def test_film_width_with_empty_margins(side, n, margin, mirror, half_depth_truth):
    d = 0.97 * (side - 2 * margin) / np.sqrt(n * np.pi / 4)
    mesh, size = pixel_foam(n, bubble_diameter=d, margin=margin, seed=1)
    img = render_foam(mesh, (max(size, side), max(size, side)), film_width=3.0, seed=1)
    if mirror:  # empty strips 60 px wide through the frame's centre
        img = np.pad(img, ((0, img.shape[0]), (0, img.shape[1])), mode="symmetric")
    got = estimate_scale(img).film_fwhm
    assert abs(got / half_depth_truth(3.0, 0.8) - 1.0) < 0.08


def test_film_width_is_measured_where_the_scale_is_given(half_depth_truth):
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=3.0, seed=2)
    sc = estimate_scale(img, bubble_diameter=34.0, film_width=2.0)
    assert sc.source == "given" and sc.film_width == 2.0
    assert abs(sc.film_fwhm / half_depth_truth(3.0, 0.8) - 1.0) < 0.10


FRAME = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "trackpy-foam" / "V1.75f3.1250001.tif"


@pytest.mark.parametrize("mag", [2.0, 4.0])
def test_the_development_frame_resized_reads_the_same_width(mag):
    """The same foam resized (scipy.ndimage.zoom, order 1) shows the same films: the width per x1 pixel must
    hold within 12% (before: 1.41 px at x1, 2.71 at x2, 3.22 at x4; now 2.47, 2.72, 2.57)."""
    if not FRAME.is_file():
        pytest.skip("real data trackpy-foam not available")
    from scipy import ndimage

    from analysis.reconstruction.frames import read_frame

    g = read_frame(FRAME, dtype=np.float32)
    at1 = estimate_scale(g).film_fwhm
    got = estimate_scale(ndimage.zoom(g, mag, order=1)).film_fwhm / mag
    assert abs(got / at1 - 1.0) < 0.12
