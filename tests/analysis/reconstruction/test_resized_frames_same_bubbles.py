"""A photograph resized up (as a higher-resolution camera would see the foam) gives the same bubbles.

Resizing by linear interpolation correlates the pixel noise, which a noise estimate made for
uncorrelated noise reads as nearly none (x2: 0.04 of its level; x4: 0): every noise speck then
passed for a faint film, and a polydisperse foam of 120 bubbles rendered at 20 px per bubble with
1.2 px films came out as 374 / 671 / 1117 "bubbles" at x1 / x2 / x4 (at x1 through the doubled
image on which bubbles under 20 px get their markers). The truth is the mesh the frame is drawn
from, its coordinates scaled as :func:`scipy.ndimage.zoom` maps pixel centres; issue 13's scale
range starts at 12 px per bubble, so x0.5 (10 px: 113/120 found) is not asked for.
"""

import copy
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import foammesh as fm
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


@cache
def _frame():
    mesh, size = to_pixels(fm.io.load(DATA / "poly120_pinned.foam.npz"), 20.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=1.2, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    return mesh, img


@cache
def _resized(factor):
    mesh, img = _frame()
    big = img if factor == 1 else ndimage.zoom(img, factor, order=1)
    k = (big.shape[0] - 1) / (img.shape[0] - 1)  # zoom maps the corner pixels' centres onto each other
    truth = copy.deepcopy(mesh)
    truth.xy[:] *= k
    truth.height[:] *= k
    return truth, reconstruct_frame(big), k


@pytest.mark.parametrize("factor", [1, 2, 4])
def test_resized_frame_finds_the_same_whole_bubbles_in_the_same_places(factor, synthetic_scores):
    truth, res, k = _resized(factor)
    s = synthetic_scores(truth, res)
    assert s.found >= 0.99 * truth.n_bubbles  # each true bubble's centroid in a bubble of its own
    assert res.mesh.n_bubbles <= 1.01 * truth.n_bubbles  # and no extra bubbles (no over-segmentation)
    c = truth.bubble_centroids()[truth.bubble_ids()]
    lab = res.segmentation.labels[np.round(c[:, 1]).astype(int), np.round(c[:, 0]).astype(int)]
    slot = {int(b): i for i, b in enumerate(res.bubble_label)}
    pairs = [(j, slot[int(v)]) for j, v in enumerate(lab) if int(v) in slot]
    got = res.mesh.bubble_centroids()[[p[1] for p in pairs]]
    err = np.hypot(*(got - c[[p[0] for p in pairs]]).T) / k  # px of the frame as rendered
    assert err.max() <= 0.5  # measured at most 0.29-0.32 px at x1, x2, x4
