"""Reconstruction of photographs of relaxed foams, whose films are the curved arcs of Laplace's law.

The truth is the mesh the frame is drawn from: a foam relaxed to mechanical equilibrium
at fixed areas (``tests/data/relaxed_foams``: 120 bubbles, areas spread lognormally in a
box, or half of them ten times the other half's area in a free cluster), scaled to a
mean bubble diameter of 34 px with a 10 px margin around its films. Its films are circular
arcs meeting at 120 degrees (checked below). The renderer draws the exact arcs (films 1-6 px
wide, blurred, noisy, unevenly lit, some frames rotated); the reconstruction, run with its
default options, never sees the mesh. Targets are issue 13's: >= 99% of whole bubbles,
median vertex error <= 0.5 px, median arc-height error <= 0.5 px. Where the reconstruction
does not meet them yet the test is a strict ``xfail`` whose reason states the measured
figure. Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"
DIAMETER = 34.0  # px, per unit of the stored foams' length


@cache
def _truth(name):
    return fm.io.load(DATA / f"{name}.foam.npz")


def _foam(name, width, degrees=0.0):
    mesh, size = to_pixels(_truth(name), DIAMETER, 10.0)
    if degrees:
        t = np.deg2rad(degrees)
        rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        new = int(np.ceil(size * (abs(np.cos(t)) + abs(np.sin(t)))))
        mesh.xy[:] = (mesh.xy - size / 2.0) @ rot.T + new / 2.0  # rigid: arc heights unchanged
        size = new
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=1)
    return mesh, img


CASES = {
    "poly-w1": ("poly120_pinned", 1.0, 0.0),
    "poly-w2": ("poly120_pinned", 2.0, 0.0),
    "poly-w5": ("poly120_pinned", 5.0, 0.0),
    "poly-w6": ("poly120_pinned", 6.0, 0.0),
    "poly-w3-rot30": ("poly120_pinned", 3.0, 30.0),
    "bi-w2": ("bidisperse120_free", 2.0, 0.0),
    "bi-w3-rot30": ("bidisperse120_free", 3.0, 30.0),
    "bi-w5": ("bidisperse120_free", 5.0, 0.0),
}


@cache
def _case(key, score):
    mesh, img = _foam(*CASES[key])
    return mesh, score(mesh, reconstruct_frame(img))


def _params(xfails):
    return [
        pytest.param(k, marks=pytest.mark.xfail(strict=True, reason=xfails[k])) if k in xfails else k for k in CASES
    ]


def test_the_truth_is_a_relaxed_foam():
    for name in ("poly120_pinned", "bidisperse120_free"):
        m = _truth(name)
        m.check(geometry=True)  # no two films cross
        ang = np.degrees(m.vertex_angles())[~m.pinned]
        assert np.nanmax(np.abs(ang - 120.0)) < 1e-6  # Plateau's law at every free vertex
    bi = _truth("bidisperse120_free")
    a = bi.bubble_areas()[bi.bubble_ids()]
    np.testing.assert_allclose(np.unique(np.round(a / a.min(), 6)), [1.0, 10.0])  # areas 1:10, 60 of each
    assert (a > 2 * a.min()).sum() == 60


def test_the_frame_holds_every_film():
    for key in ("poly-w2", "bi-w2"):
        mesh, img = _foam(*CASES[key])
        ends = mesh.film_ends()
        for f in mesh.film_ids():
            p = fm.arcs.sample_arc(mesh.xy[ends[f, 0]], mesh.xy[ends[f, 1]], mesh.height[f], 33)
            assert (p >= 9.9).all() and (p <= np.array(img.shape[::-1]) - 9.9).all()  # arcs bulge past vertices


@pytest.mark.parametrize(
    "key",
    _params({}),
)
def test_at_least_99_percent_of_whole_bubbles_found_once(key, synthetic_scores):
    mesh, s = _case(key, synthetic_scores)
    assert s.found >= 0.99 * mesh.n_bubbles


@pytest.mark.parametrize("key", _params({}))
def test_vertex_positions_within_half_a_pixel_median(key, synthetic_scores):
    _, s = _case(key, synthetic_scores)
    assert np.median(s.vertex_error) <= 0.5


@pytest.mark.parametrize("key", _params({}))
def test_arc_heights_within_half_a_pixel_median(key, synthetic_scores):
    _, s = _case(key, synthetic_scores)
    assert s.matched >= 0.95
    assert np.median(s.height_error) <= 0.5
    bent = s.height_true > 1.0  # the films that bulge by more than a pixel: a chord would miss them by > 1 px
    assert bent.sum() >= 20
    assert np.median(s.height_error[bent]) <= 0.5
