"""Small bubbles in a large frame: the bubble diameter read from the frame is the foam's, not the reduction's.

The bubble diameter is measured on the frame reduced to at most 1024 px a side. A 4096^2 frame is reduced
x4, and bubbles of 14-20 px become 3.5-5 px: their inscribed discs are 2 or 4 px across and every such
frame read 21.3 px (8192^2 of 16 px bubbles, reduced x8: 42.6 px). Truth: the median equivalent-circle
diameter sqrt(4 A / pi) of the mesh the foam was rendered from; the large frame is the render mirrored
(with its empty margins) to 4096^2, so it holds the same foam, and the estimate on it must agree with the
truth and with the estimate on the render itself.
"""

import numpy as np
import pytest

from analysis.reconstruction.scale import estimate_scale
from analysis.reconstruction.synth import pixel_foam, render_foam


@pytest.mark.parametrize(("d", "n"), [(14.0, 4500), (20.0, 2200)])
def test_small_bubbles_in_a_4096_frame(d, n):
    mesh, size = pixel_foam(n, bubble_diameter=d, margin=10.0, seed=2)
    img = render_foam(mesh, (size, size), film_width=2.0, noise=0.03, gradient=0.3, seed=2)
    a = mesh.bubble_areas()[mesh.bubble_ids()]
    truth = float(np.median(np.sqrt(4.0 * a / np.pi)))
    big = np.pad(img, ((0, 4096 - size), (0, 4096 - size)), mode="symmetric")[:4096, :4096]
    got = estimate_scale(big).bubble_diameter  # before: 21.3 px for both
    assert abs(got / truth - 1.0) < 0.05
    assert abs(got / estimate_scale(img).bubble_diameter - 1.0) < 0.02
