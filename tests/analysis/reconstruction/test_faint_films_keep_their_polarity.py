"""Faint 1 px films are still the films: a foam of them keeps its polarity under an illumination gradient.

Truth: the relaxed bidisperse foam of seed 3 of ``tests/data/relaxed_foams`` (1:10 areas, free cluster),
rendered at 34 px per bubble with 1 px films (blur 0.8 px, noise 0.04, gradient 0.35), dark films on a
bright background or the inverse, so the polarity is known by construction. The films are a few percent
of the pixels: the mean top-hats are within 30% of each other (the noise inside the bubbles), and the
gradient widens both tails of the histogram, which read these dark films as bright films and the
reconstruction then refused the frame ("no bubble scale", the regions between the bubbles' noise
5.3 px across). Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.frames import detect_polarity
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


@cache
def _case(films, seed):
    mesh, size = to_pixels(fm.io.load(DATA / "bidisperse120_free_seed3.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=1.0, films=films, blur=0.8, noise=0.04, gradient=0.35, seed=seed)
    return mesh, np.asarray(img, dtype=np.float32)


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("films", ["dark", "bright"])
def test_faint_films_keep_their_polarity(films, seed):
    _, img = _case(films, seed)
    assert detect_polarity(img) == films


def test_a_foam_of_faint_films_is_reconstructed(synthetic_scores):
    truth, img = _case("dark", 1)
    res = reconstruct_frame(img)
    s = synthetic_scores(truth, res)
    assert s.found >= 0.99 * truth.n_bubbles
    assert res.mesh.n_bubbles <= truth.n_bubbles
