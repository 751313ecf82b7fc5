"""Reconstruction of photographs of relaxed foams, whose films are the curved arcs of Laplace's law.

The truth is the mesh the frame is drawn from: a foam relaxed to mechanical equilibrium
at fixed areas (``tests/data/relaxed_foams``: 120 bubbles, areas spread lognormally in a
box, or half of them ten times the other half's area in a free cluster), scaled to a
mean bubble diameter of 34 px. Its films are circular arcs meeting at 120 degrees
(checked below). The renderer draws the exact arcs (films 1-6 px wide, blurred, noisy,
unevenly lit, some frames rotated); the reconstruction, run with its default options,
never sees the mesh. Targets are issue 13's: >= 99% of whole bubbles, median vertex
error <= 0.5 px, median arc-height error <= 0.5 px. Where the reconstruction does not
meet them yet the test is a strict ``xfail`` whose reason states the measured figure.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

import foammesh as fm
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.segment import NoFilmNetworkError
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


def _scores(mesh, res):
    """Bubbles found once, vertex errors (px), arc-height errors (px) and true heights of the matched films."""
    c = mesh.bubble_centroids()[mesh.bubble_ids()]
    lab = res.segmentation.labels[np.round(c[:, 1]).astype(int), np.round(c[:, 0]).astype(int)]
    uniq, counts = np.unique(lab[np.isin(lab, res.bubble_label)], return_counts=True)
    found = int(np.isin(lab, uniq[counts == 1]).sum())
    tv = mesh.xy[mesh.vertex_ids()][mesh.vertex_degrees()[mesh.vertex_ids()] == 3]  # not the box corners
    verr, _ = cKDTree(tv).query(res.mesh.xy[res.mesh.vertex_ids()])
    label_to_true = dict(zip(lab.tolist(), mesh.bubble_ids().tolist(), strict=True))
    face_true = np.array([label_to_true.get(int(b), -1) for b in res.bubble_label])

    def table(m, face_map):
        hb = m.he_bubble.reshape(-1, 2)
        out = {}
        for f in m.film_ids():
            a, b = (face_map(int(x)) for x in hb[f])
            if a >= 0 and b >= 0:
                out[(min(a, b), max(a, b))] = m.height[f] if a < b else -m.height[f]
        return out

    truth = table(mesh, lambda x: x if x < mesh.n_bubble_slots and not mesh.exterior[x] else -1)
    got = table(res.mesh, lambda x: int(face_true[x]) if x < res.mesh.n_bubble_slots else -1)
    common = sorted(set(truth) & set(got))
    herr = np.abs(np.array([got[k] - truth[k] for k in common]))
    htrue = np.abs(np.array([truth[k] for k in common]))
    return found, verr, herr, htrue, len(common) / len(truth)


CASES = {
    "poly-w2": ("poly120_pinned", 2.0, 0.0),
    "poly-w5": ("poly120_pinned", 5.0, 0.0),
    "poly-w3-rot30": ("poly120_pinned", 3.0, 30.0),
    "bi-w2": ("bidisperse120_free", 2.0, 0.0),
    "bi-w3-rot30": ("bidisperse120_free", 3.0, 30.0),
    "bi-w5": ("bidisperse120_free", 5.0, 0.0),
}


@cache
def _case(key):
    mesh, img = _foam(*CASES[key])
    return mesh, _scores(mesh, reconstruct_frame(img))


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


@pytest.mark.parametrize(
    "key",
    _params(
        {
            "bi-w2": "measured: 114/120 true bubbles found once (116 mesh bubbles)",
            "bi-w3-rot30": "measured: 112/120 true bubbles found once (114 mesh bubbles)",
            "bi-w5": "measured: 54/120 true bubbles found once (75 mesh bubbles)",
        }
    ),
)
def test_at_least_99_percent_of_whole_bubbles_found_once(key):
    mesh, (found, *_) = _case(key)
    assert found >= 0.99 * mesh.n_bubbles


@pytest.mark.parametrize("key", _params({"bi-w5": "measured: median vertex error 0.58 px (54/120 bubbles found)"}))
def test_vertex_positions_within_half_a_pixel_median(key):
    _, (_, verr, _, _, _) = _case(key)
    assert np.median(verr) <= 0.5


@pytest.mark.parametrize(
    "key",
    _params(
        {
            "bi-w2": "measured: 94% of the true films matched (arc heights within 0.17 px median)",
            "bi-w3-rot30": "measured: 90% of the true films matched (arc heights within 0.18 px median)",
            "bi-w5": "measured: 45% of the true films matched",
        }
    ),
)
def test_arc_heights_within_half_a_pixel_median(key):
    _, (_, _, herr, htrue, matched) = _case(key)
    assert matched >= 0.95
    assert np.median(herr) <= 0.5
    bent = htrue > 1.0  # the films that bulge by more than a pixel: a chord would miss them by > 1 px
    assert bent.sum() >= 20
    assert np.median(herr[bent]) <= 0.5


@pytest.mark.xfail(
    strict=True,
    reason="1 px films: the scale estimate gives 17 px bubbles (true 34 px), 1468 mesh bubbles for 120, "
    "102/120 true bubbles found once",
)
def test_one_pixel_films():
    mesh, img = _foam("poly120_pinned", 1.0)
    found, *_ = _scores(mesh, reconstruct_frame(img))
    assert found >= 0.99 * mesh.n_bubbles


@pytest.mark.xfail(
    strict=True,
    raises=NoFilmNetworkError,
    reason="6 px films on 34 px bubbles: NoFilmNetworkError, bubbles fill a median 70% of their cells "
    "(the wet/dry limit is 72%)",
)
def test_six_pixel_films():
    mesh, img = _foam("poly120_pinned", 6.0)
    found, *_ = _scores(mesh, reconstruct_frame(img))
    assert found >= 0.99 * mesh.n_bubbles
