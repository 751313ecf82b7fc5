"""Film polarity is a property of the foam, not of the lighting: thin dark films stay dark films.

Truth: rendered foams whose polarity is known by construction (dark films on a bright
background, or the inverse), lit by gradients that put the light at a fifth on one side.
"""

import numpy as np
import pytest

from analysis.reconstruction.frames import detect_polarity
from analysis.reconstruction.synth import pixel_foam, render_foam


@pytest.mark.parametrize("films", ["dark", "bright"])
@pytest.mark.parametrize("low", [1.0, 0.2])
def test_polarity_holds_under_a_strong_gradient(films, low):
    mesh, size = pixel_foam(60, bubble_diameter=30.0, margin=8.0, seed=2)
    img = render_foam(mesh, (size, size), film_width=3.0, films=films, gradient=0.0, seed=2)
    xx = np.arange(size)[None, :] / (size - 1)
    assert detect_polarity(img * (low + (1.0 - low) * xx)) == films
    assert detect_polarity(img * (low + (1.0 - low) * xx.T)) == films


@pytest.mark.parametrize("films", ["dark", "bright"])
def test_polarity_of_a_large_frame_reads_its_films_at_full_resolution(films):
    # 3 px films in a 4096^2 frame: a subsample every 4th pixel would alias them away.
    mesh, size = pixel_foam(60, bubble_diameter=30.0, margin=8.0, seed=2)
    img = render_foam(mesh, (size, size), film_width=3.0, films=films, gradient=0.0, seed=2)
    big = np.pad(img, ((0, 4096 - size), (0, 4096 - size)), mode="symmetric")[:4096, :4096]
    assert detect_polarity(big) == films
