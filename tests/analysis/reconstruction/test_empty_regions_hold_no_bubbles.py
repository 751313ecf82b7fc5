"""Where the frame holds no foam (flat background, no films) there are no bubbles, and the report says where the foam is.

A photograph rendered from a relaxed dry foam (the truth: the mesh it was drawn from) and a
development frame (the truth: ``tests/data/trackpy_frame1_truth``, bubbles checked by eye) are
padded on the right with flat background at the bubbles' level (with the rendering's noise): the
foam fills the left part only. With the foam region found (the default) and over the whole frame
(``roi=None``), every true bubble must be found, no bubble of the mesh may lie in the empty part,
and the quality report must put the foam region (``roi_*``) and the mesh (``foam_*``, ``foam_px``)
in the foam's part. The development frame padded to twice its width was refused before: its
longest run of columns without a wall was the empty half.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import foammesh as fm
from analysis import reconstruct_frame
from analysis.reconstruction.frames import read_frame
from analysis.reconstruction.imfilters import correct_background
from analysis.reconstruction.roi import empty_lines
from analysis.reconstruction.synth import render_foam, to_pixels

HERE = Path(__file__).resolve()
FOAMS = HERE.parents[2] / "data" / "relaxed_foams"
TRUTH = HERE.parents[2] / "data" / "trackpy_frame1_truth"
FRAME = HERE.parents[3].parent / "shared" / "data" / "trackpy-foam" / "V1.75f3.1250001.tif"


def _pad(img, width, level, noise):
    flat = level + noise * np.random.default_rng(3).standard_normal((img.shape[0], width))
    return np.clip(np.hstack([img, flat]), 0.0, 1.0)


def _check(res, truth, edge, diameter, roi):
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    d, _ = cKDTree(c).query(truth)
    assert np.mean(d < 3.0) >= 0.98  # the foam is all found
    assert (c[:, 0] > edge).sum() == 0  # nothing in the empty part
    q = res.stats["quality"]
    if roi == "auto":
        assert q["roi_x1"] <= edge + 2 * diameter  # the foam region found ends at the foam
    assert q["foam_x1"] <= edge + 3 and q["foam_x0"] >= 0
    assert 0 < q["foam_px"] <= edge * res.segmentation.labels.shape[0]


def test_flat_lines_are_empty_and_lines_crossed_by_films_are_not():
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0, 10.0)
    for width, noise in [(1.0, 0.0), (1.0, 0.04), (1.0, 0.1), (6.0, 0.1)]:
        img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=noise, gradient=0.35, seed=1)
        foam = correct_background(img[10:-10, 10:-10].astype(np.float32), 2.4 * 34.0)
        assert not empty_lines(foam, 0, min_run=34).any() and not empty_lines(foam, 1, min_run=34).any()
    for noise in [0.0, 0.01, 0.04]:
        flat = (0.8 + 0.8 * noise * np.random.default_rng(4).standard_normal((foam.shape[0], 300))).astype(np.float32)
        framed = np.hstack([foam, flat])  # beside a foam, which sets the level
        assert empty_lines(framed, 0, min_run=34)[foam.shape[1] :].all()


@pytest.mark.parametrize("roi", ["auto", None])
def test_a_rendered_foam_beside_flat_background(roi):
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=3.0, blur=0.8, noise=0.04, gradient=0.0, seed=1)
    res = reconstruct_frame(_pad(img, size, 1.0, 0.04), roi=roi)
    _check(res, mesh.bubble_centroids()[mesh.bubble_ids()], size, 34.0, roi)


@pytest.mark.parametrize("roi", ["auto", None])
def test_a_development_frame_beside_flat_background(roi):
    if not FRAME.exists():
        pytest.skip("real data trackpy-foam not available")
    im = read_frame(FRAME)
    level = float(np.median(im[:640, 48:735]))  # the bubbles' level
    res = reconstruct_frame(_pad(im, im.shape[1], level, 0.01), roi=roi)
    _check(res, np.loadtxt(TRUTH / "bubbles.csv", delimiter=",", skiprows=1), im.shape[1], 30.0, roi)
