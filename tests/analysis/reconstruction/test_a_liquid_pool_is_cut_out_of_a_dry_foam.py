"""A dry foam beside a pool of liquid is reconstructed with the pool cut out; liquid spread between bubbles is not.

A pool is one connected body of liquid: the cells the watershed cuts it into hold no gas, and the
bubbles on its rim run into it; the foam around it is dry. Painted into a photograph rendered from a
relaxed dry foam (the truth: the mesh it was drawn from) and pasted into a development frame (the
truth: ``tests/data/trackpy_frame1_truth``, bubbles checked by eye), the pool must be flagged and
reported (``seg.pool``, the quality report's ``rejected_pool`` and ``pool_*``), no bubble of the
mesh may lie in it, and every true bubble a bubble diameter clear of it must be found. A wet foam,
whose liquid cells are spread between all its bubbles, stays refused
(``test_wet_foams_are_refused``: the sparkling-wine frame 060's top-left quarter).
"""

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import cKDTree

import foammesh as fm
from analysis import reconstruct_frame
from analysis.reconstruction.frames import read_frame
from analysis.reconstruction.synth import render_foam, to_pixels

HERE = Path(__file__).resolve()
FOAMS = HERE.parents[2] / "data" / "relaxed_foams"
TRUTH = HERE.parents[2] / "data" / "trackpy_frame1_truth"
FRAME = HERE.parents[3].parent / "shared" / "data" / "trackpy-foam" / "V1.75f3.1250001.tif"


def _paint_pool(img, cx, cy, radius, level):
    """A disc of liquid: ``level`` times the local illumination (the gas level around it), with a texture."""
    yy, xx = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    disc = np.hypot(xx - cx, yy - cy) < radius
    tex = ndimage.gaussian_filter(np.random.default_rng(2).standard_normal(img.shape), 3.0)
    light = ndimage.maximum_filter(ndimage.gaussian_filter(img, 2.0), 41)  # the bubbles' level nearby
    out = img.copy()
    out[disc] = (level + 0.05 * tex[disc] / tex.std()) * light[disc]
    return out


def _check(res, truth, cx, cy, radius, diameter):
    q = res.stats["quality"]
    assert q["rejected_pool"] >= 3
    x0, y0, x1, y1 = q["pool_x0"], q["pool_y0"], q["pool_x1"], q["pool_y1"]
    # the pool's box holds the pool's centre and lies within a bubble diameter of the disc
    assert x0 < cx < x1 and y0 < cy < y1
    assert x0 > cx - radius - 1.5 * diameter and x1 < cx + radius + 1.5 * diameter
    assert q["pool_px"] > 0.5 * np.pi * radius**2
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    assert (np.hypot(c[:, 0] - cx, c[:, 1] - cy) < radius - 0.25 * diameter).sum() == 0  # no bubble in the pool
    clear = np.hypot(truth[:, 0] - cx, truth[:, 1] - cy) > radius + diameter
    d, _ = cKDTree(c).query(truth[clear])
    assert np.mean(d < 3.0) >= 0.98  # the foam around it is all found


@pytest.mark.parametrize("radius", [40.0, 80.0])  # 1.2 and 2.4 bubble diameters
def test_a_pool_painted_into_a_rendered_dry_foam_is_cut_out(radius):
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=3.0, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    res = reconstruct_frame(_paint_pool(img, 90.0, 90.0, radius, 0.5))  # was refused: liquid off the films
    truth = mesh.bubble_centroids()[mesh.bubble_ids()]
    _check(res, truth, 90.0, 90.0, radius, 34.0)


def test_a_pool_pasted_into_a_development_frame_is_cut_out():
    if not FRAME.exists():
        pytest.skip("real data trackpy-foam not available")
    truth = np.loadtxt(TRUTH / "bubbles.csv", delimiter=",", skiprows=1)
    res = reconstruct_frame(_paint_pool(read_frame(FRAME), 310.0, 210.0, 45.0, 0.5))
    _check(res, truth, 310.0, 210.0, 45.0, 30.0)
