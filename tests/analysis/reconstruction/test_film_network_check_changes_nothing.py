"""The film-network check only reads the segmentation: its labels, flags and stats are the same before
and after it, whether it passes or refuses the frame (a rendered dry foam beside a painted liquid pool,
whose pool the segmentation has already flagged: as it is, and asked for more bubbles than it holds)."""

import copy
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import foammesh as fm
from analysis.reconstruction.film_network import check_film_network
from analysis.reconstruction.segment import segment
from analysis.reconstruction.segmentation import NoFilmNetworkError
from analysis.reconstruction.synth import render_foam, to_pixels

FOAMS = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


def _dry_foam_with_pool() -> np.ndarray:
    """A disc of textured liquid at half the gas level painted into a rendered dry foam (1.8 bubble diameters)."""
    mesh, size = to_pixels(fm.io.load(FOAMS / "poly120_pinned.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=3.0, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    yy, xx = np.mgrid[0 : img.shape[0], 0 : img.shape[1]]
    disc = np.hypot(xx - 90.0, yy - 90.0) < 60.0
    tex = ndimage.gaussian_filter(np.random.default_rng(2).standard_normal(img.shape), 3.0)
    light = ndimage.maximum_filter(ndimage.gaussian_filter(img, 2.0), 41)
    img[disc] = (0.5 + 0.05 * tex[disc] / tex.std()) * light[disc]
    return img


def _state(seg):
    return copy.deepcopy(
        {k: getattr(seg, k) for k in ("labels", "area", "centroid", "border", "oversize", "no_gas", "pool")}
    ), copy.deepcopy(seg.stats)


def _same(a, b):
    arrays, stats = a
    arrays2, stats2 = b
    assert all(np.array_equal(arrays[k], arrays2[k], equal_nan=arrays[k].dtype.kind == "f") for k in arrays)
    assert stats.keys() == stats2.keys()
    assert repr(stats) == repr(stats2)


def test_a_passing_check_changes_nothing_and_the_pool_is_flagged_before_it():
    seg = segment(_dry_foam_with_pool(), roi="auto")
    assert seg.pool.sum() >= 3 and seg.stats["n_pool"] == int(seg.pool.sum())
    before = _state(seg)
    check_film_network(seg)
    _same(before, _state(seg))


def test_a_refusing_check_changes_nothing():
    seg = segment(_dry_foam_with_pool(), roi="auto")
    before = _state(seg)
    with pytest.raises(NoFilmNetworkError, match="whole bubble"):
        check_film_network(seg, min_bubbles=10**6)
    _same(before, _state(seg))
