"""A thin small bubble between wide films keeps the marker its bright ridge gives.

Between films 4-6 px wide, a small bubble of a 1:10 bidisperse foam squeezed between larger ones leaves only a
bright ridge a pixel or two across, which the film-scale top-hat takes for film
(``analysis.reconstruction.thresholds.interior_masks``'s ``ridge``). Two rules dropped such ridges: their
4-connected pieces of 5-11 px^2 fell under the specks' floor (1% of the median piece, about 10 px^2 beside the
large bubbles' interiors), and a ridge along a diagonal fell apart into pieces of a pixel or two. Truth by
construction below, then a 1:10 bidisperse relaxed foam (``tests/data/relaxed_foams``, seed 25, which no other
test uses) rendered with single films 6 px wide at 34 px per bubble: 118 of 120 bubbles were found, each lost
one a squeezed small bubble merged into a neighbour. Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

import foammesh as fm
from analysis.reconstruction.markers import bridge_diagonals, select_markers
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


def _two_bubbles_and_a_ridge(ridge_px):
    """Interiors of two large bubbles (32 x 32 px each) and, 10 px from them, the ridge pixels ``ridge_px`` of a
    small bubble (the top-hat took them for film). Returns the markers' count of :func:`select_markers` and the
    labels at the large bubbles' centres and on the ridge."""
    interior = np.zeros((96, 128), dtype=bool)
    interior[8:40, 8:40] = True
    interior[8:40, 88:120] = True
    ridge = np.zeros_like(interior)
    rr, cc = zip(*ridge_px, strict=True)
    ridge[list(rr), list(cc)] = True
    markers, n, info, _ = select_markers(interior, ridge, 40.0, 1.0, 4.0)
    return n, markers, info


def test_a_small_ridge_under_the_specks_floor_is_a_bubble():
    # 8 px along a row: under 1% of the large interiors' 1024 px^2 (the specks' floor), over the area floor
    px = [(70, c) for c in range(60, 68)]
    n, markers, info = _two_bubbles_and_a_ridge(px)
    assert info["n_ridge_px"] == 8
    assert n == 3  # the truth: three bubbles
    assert markers[70, 60] > 0 and len({markers[24, 24], markers[24, 104], markers[70, 60]}) == 3


def test_a_diagonal_ridge_is_one_marker():
    px = [(60 + k, 56 + k) for k in range(9)]  # one pixel wide along a diagonal: no two 4-neighbours
    n, markers, _ = _two_bubbles_and_a_ridge(px)
    assert n == 3
    assert len({int(markers[r, c]) for r, c in px}) == 1 and markers[60, 56] > 0
    # the eight steps are bridged by one pixel each, beside the ridge
    one = np.zeros((96, 128), dtype=bool)
    one[[r for r, _ in px], [c for _, c in px]] = True
    assert bridge_diagonals(one, np.zeros_like(one), None).sum() == 9 + 8
    assert ndimage.label(bridge_diagonals(one, np.zeros_like(one), None))[1] == 1


def test_ridge_noise_specks_stay_specks():
    # single ridge pixels scattered (no two adjacent, none diagonal): under the area floor, no marker
    px = [(60, 50), (60, 60), (70, 55), (80, 70), (66, 80)]
    n, _, _ = _two_bubbles_and_a_ridge(px)
    assert n == 2


@cache
def _case(render_seed):
    mesh, size = to_pixels(fm.io.load(DATA / "bidisperse120_free_seed25.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=6.0, blur=0.8, noise=0.04, gradient=0.35, seed=render_seed)
    return mesh, reconstruct_frame(img)


@pytest.mark.parametrize("render_seed", [1, 2])
def test_thin_small_bubbles_between_six_px_films_are_found(synthetic_scores, render_seed):
    mesh, res = _case(render_seed)
    bi = mesh.bubble_areas()[mesh.bubble_ids()]
    assert np.unique(np.round(bi / bi.min(), 6)).tolist() == [1.0, 10.0]  # the truth: areas 1:10
    s = synthetic_scores(mesh, res)
    assert s.found >= 0.99 * mesh.n_bubbles  # was 118
    assert res.mesh.n_bubbles <= mesh.n_bubbles  # no bubble made
    assert np.median(s.vertex_error) <= 0.5
