"""Film width of a frame with empty margins: measured where the foam is, not on the empty strips.

The film width is measured on a crop of the frame, the central one. A render with empty margins mirrored
across its right and bottom edges (four copies of the foam with empty strips 160 px wide between them) has
the strips crossing at its centre; there the local normalisation makes "films" of the noise, clusters a pixel
wide, and 3 px films read 1.0 px. The crop now moves to where the bubbles found by the diameter estimate are
when the central one holds few of them. Truth: the films were rendered 3 px wide, which the estimate reads
2.7-2.8 px on rendered foams (:mod:`analysis.reconstruction.scale`); the mirrored frame holds the same foam,
so it must read as the render itself does.
"""

import numpy as np
import pytest

from analysis.reconstruction.scale import estimate_scale
from analysis.reconstruction.synth import pixel_foam, render_foam


@pytest.mark.parametrize(("side", "n", "margin", "seed"), [(1024, 1250, 80.0, 1), (1024, 800, 120.0, 3)])
def test_film_width_of_a_foam_mirrored_with_empty_margins(side, n, margin, seed):
    d = 0.97 * (side - 2 * margin) / np.sqrt(n * np.pi / 4)
    mesh, size = pixel_foam(n, bubble_diameter=d, margin=margin, seed=seed)
    img = render_foam(mesh, (max(size, side), max(size, side)), film_width=3.0, seed=seed)
    big = np.pad(img, ((0, img.shape[0]), (0, img.shape[1])), mode="symmetric")
    alone = estimate_scale(img)
    got = estimate_scale(big)  # before: 1.0 px
    assert 2.2 < alone.film_width < 3.3
    assert abs(got.film_width / alone.film_width - 1.0) < 0.08
    assert abs(got.bubble_diameter / alone.bubble_diameter - 1.0) < 0.05  # the diameter was right before
