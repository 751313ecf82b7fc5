"""The top of issue 13's scale range: a foam photographed at 250 px per bubble diameter.

The truth is the relaxed polydisperse foam of ``tests/data/relaxed_foams`` (120 bubbles, curved
films meeting at 120 degrees) rendered at 250 px per unit of its length (a 2529^2 px frame, 6 px
films, blurred, noisy, unevenly lit); the reconstruction runs with its defaults (it finds the markers on
an image reduced 9 times and floods at full size, on levels made from the input itself). Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np

import foammesh as fm
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


@cache
def _case():
    mesh, size = to_pixels(fm.io.load(DATA / "poly120_pinned.foam.npz"), 250.0, 20.0)
    img = render_foam(mesh, (size, size), film_width=6.0, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    return mesh, reconstruct_frame(img)


def test_every_whole_bubble_found_once_at_250_px(synthetic_scores):
    mesh, res = _case()
    assert synthetic_scores(mesh, res).found >= 0.99 * mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles
    assert 225.0 < res.stats["bubble_diameter"] < 300.0  # the scale read from the image (truth: 250 px per unit)


def test_vertex_positions_within_half_a_pixel_median_at_250_px(synthetic_scores):
    mesh, res = _case()
    assert np.median(synthetic_scores(mesh, res).vertex_error) <= 0.5


def test_arc_heights_within_half_a_pixel_median_at_250_px(synthetic_scores):
    mesh, res = _case()
    s = synthetic_scores(mesh, res)
    assert s.matched >= 0.99
    assert np.median(s.height_error) <= 0.5
    bent = s.height_true > 1.0  # films a chord would miss by more than a pixel
    assert bent.sum() >= 0.25 * bent.size
    assert np.median(s.height_error[bent]) <= 0.5
