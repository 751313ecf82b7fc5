"""The small bubbles of a 1:10 bidisperse foam photographed small keep a bubble of their own.

The truth is the relaxed bidisperse foam of ``tests/data/relaxed_foams`` (60 bubbles ten times the
area of the other 60) rendered at 20 px per unit of its length: the estimate reads 26 px per
bubble, the small bubbles are 8.5 px across and a squeezed one has an interior of 10 px^2 only,
under the 12 px^2 floor that is set by the fragments of doubled films (which single films do not
make). Resized x0.5 (13 px per bubble as estimated, small bubbles 4.2 px across with 0.6 px films),
the issue's target of 99% is not met: 112 of 120 (93 with the 12 px^2 floor). Scores:
``conftest.score``.
"""

import copy
from functools import cache
from pathlib import Path

import pytest
from scipy import ndimage

import foammesh as fm
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


@cache
def _case(factor):
    mesh, size = to_pixels(fm.io.load(DATA / "bidisperse120_free.foam.npz"), 20.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=1.2, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    small = img if factor == 1 else ndimage.zoom(img, factor, order=1)
    k = (small.shape[0] - 1) / (img.shape[0] - 1)  # zoom maps the corner pixels' centres onto each other
    truth = copy.deepcopy(mesh)
    truth.xy[:] *= k
    truth.height[:] *= k
    return truth, reconstruct_frame(small)


@pytest.mark.parametrize(
    "factor",
    [
        1,
        pytest.param(
            0.5,
            marks=pytest.mark.xfail(
                strict=True, reason="measured: 112/120 found once (small bubbles 4.2 px across, 0.6 px films)"
            ),
        ),
    ],
)
def test_at_least_99_percent_of_a_small_bidisperse_foam_found_once(factor, synthetic_scores):
    truth, res = _case(factor)
    s = synthetic_scores(truth, res)
    assert s.found >= 0.99 * truth.n_bubbles
    assert res.mesh.n_bubbles <= truth.n_bubbles  # no bubble made of noise
