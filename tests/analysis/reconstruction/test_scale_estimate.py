"""The bubble diameter and film width read from a rendered foam match the foam it was drawn from.

Truth: the median equivalent-circle diameter sqrt(4 A / pi) of the mesh's bubbles and the
film width the frame was rendered with; the estimate sees only the pixels.
"""

import numpy as np
import pytest

from analysis.reconstruction.scale import ScaleError, estimate_scale
from analysis.reconstruction.segment import segment
from analysis.reconstruction.segmentation import SegmentationError
from analysis.reconstruction.synth import pixel_foam, render_foam


def _frame(d, n, width, seed=1):
    mesh, size = pixel_foam(n, bubble_diameter=d, margin=10.0, seed=seed)
    img = render_foam(mesh, (size, size), film_width=width, noise=0.03, gradient=0.3, seed=seed)
    a = mesh.bubble_areas()[mesh.bubble_ids()]
    return img, float(np.median(np.sqrt(4.0 * a / np.pi)))


@pytest.mark.parametrize(("d", "n", "width"), [(14.0, 300, 2.0), (30.0, 150, 3.0), (90.0, 40, 4.0)])
def test_bubble_diameter_within_ten_percent(d, n, width):
    img, truth = _frame(d, n, width)
    sc = estimate_scale(img)  # films dark
    assert abs(sc.bubble_diameter / truth - 1.0) < 0.10
    assert sc.source == "image"


def test_film_width_of_a_three_pixel_film():
    img, _ = _frame(30.0, 150, 3.0)
    assert abs(estimate_scale(img).film_width - 3.0) <= 1.0


def test_given_scale_overrides_the_estimate():
    img, _ = _frame(30.0, 150, 3.0)
    seg = segment(img, bubble_diameter=31.0, film_width=2.5)
    assert seg.stats["bubble_diameter"] == 31.0 and seg.stats["film_width"] == 2.5
    assert seg.stats["scale_source"] == "given"
    with pytest.raises(ScaleError, match="bubble_diameter must be a positive"):
        estimate_scale(img, bubble_diameter=-3.0)


def test_no_scale_in_a_foam_free_image():
    with pytest.raises(ScaleError, match="no closed region between films"):
        estimate_scale(np.ones((64, 64)))


def test_a_given_bubble_diameter_larger_than_the_frame_is_refused_by_name():
    img, _ = _frame(30.0, 150, 3.0)
    crop = img[:40, :40]
    with pytest.raises(SegmentationError, match=r"a 40x40 px image is too small for 900 px bubbles"):
        segment(crop, bubble_diameter=900.0, film_width=3.0)
