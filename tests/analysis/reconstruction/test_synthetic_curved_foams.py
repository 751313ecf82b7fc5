"""Reconstruction of photographs of foams whose films are curved arcs obeying Laplace's law.

The truth is the mesh the frame is drawn from: a Voronoi foam in pixels whose every
interior film is given the circular arc of Laplace's law ``P_i - P_j = kappa`` (unit
tension) for the pressure field ``P = s / sqrt(area)`` (small bubbles at higher
pressure), so all films around a bubble bend consistently. The renderer draws the
exact arcs (films 2-5 px wide, bubbles ~34 px across, blurred, noisy, unevenly lit);
the reconstruction, run with its default options, never sees the mesh. Targets are
issue 13's: >= 99% of whole bubbles, median vertex error <= 0.5 px, median arc-height
error <= 0.5 px. Where the reconstruction does not meet them yet the test is an
``xfail`` whose reason states the measured figure.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.segment import NoFilmNetworkError
from analysis.reconstruction.synth import pixel_foam, render_foam

DIAMETER = 34.0  # px
LAPLACE = 8.0  # pressure scale s (px^-1 * px): median |arc height| 0.93 px on ~17 px chords


def _laplace_heights(mesh, s):
    """Set every interior film to the arc of curvature ``P[left] - P[right]``, ``P = s / sqrt(area)``."""
    p = np.zeros(mesh.exterior.size)
    ids = mesh.bubble_ids()
    p[ids] = s / np.sqrt(mesh.bubble_areas()[ids])
    fids = mesh.film_ids()
    hb = mesh.he_bubble.reshape(-1, 2)[fids]
    ends = mesh.film_ends()[fids]
    c = np.hypot(*(mesh.xy[ends[:, 1]] - mesh.xy[ends[:, 0]]).T)
    kappa = np.where(mesh.exterior[hb].any(axis=1), 0.0, p[hb[:, 0]] - p[hb[:, 1]])
    theta = np.arcsin(np.clip(kappa * c / 2.0, -0.9, 0.9))  # kappa = 2 sin(theta) / c
    mesh.height[fids] = c / 2.0 * np.tan(theta / 2.0)  # theta = 2 atan(2 h / c)


def _foam(width, degrees, s=LAPLACE, seed=1):
    mesh, size = pixel_foam(120, bubble_diameter=DIAMETER, margin=10.0, seed=seed)
    _laplace_heights(mesh, s)
    if degrees:
        t = np.deg2rad(degrees)
        rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        new = int(np.ceil(size * (abs(np.cos(t)) + abs(np.sin(t)))))
        mesh.xy[:] = (mesh.xy - size / 2.0) @ rot.T + new / 2.0  # rigid: arc heights unchanged
        size = new
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=seed)
    return mesh, img


def _scores(mesh, res):
    """Bubbles found once, vertex errors (px) and arc-height errors (px) against the true mesh."""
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
    return found, verr, herr, len(common) / len(truth)


CASES = {"w2": (2.0, 0.0), "w3": (3.0, 0.0), "w5": (5.0, 0.0), "w3-rot30": (3.0, 30.0)}


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def case(request):
    mesh, img = _foam(*CASES[request.param])
    return request.param, mesh, _scores(mesh, reconstruct_frame(img))


def test_at_least_99_percent_of_whole_bubbles_found_once(case):
    _, mesh, (found, *_) = case
    assert found >= 0.99 * mesh.n_bubbles


def test_arc_heights_within_half_a_pixel_median(case):
    _, mesh, (_, _, herr, matched) = case
    heights = np.abs(mesh.height[mesh.film_ids()])
    assert np.median(heights[heights > 0]) > 0.8  # the films really are curved
    assert matched >= 0.95
    assert np.median(herr) <= 0.5


@pytest.mark.xfail(
    strict=True,
    reason="measured; probable cause: refine_vertices crosses straight lines fitted 1.5-8 px from the vertex, a secant of a "
    "curved film: measured median vertex error 0.73 (w2), 0.73 (w3), 0.83 (w5), 0.69 (w3-rot30) px "
    "against 0.40 px for the same foam with straight films",
)
def test_vertex_positions_within_half_a_pixel_median(case):
    _, _, (_, verr, _, _) = case
    assert np.median(verr) <= 0.5


def test_straight_film_control_meets_the_vertex_target():
    """The same foam with straight films: the vertex metric is met, so the xfail above is the curvature."""
    mesh, img = _foam(3.0, 0.0, s=0.0)
    found, verr, _, _ = _scores(mesh, reconstruct_frame(img))
    assert found >= 0.99 * mesh.n_bubbles
    assert np.median(verr) <= 0.5


@pytest.mark.xfail(
    strict=True,
    reason="1 px films: the scale estimate gives 17 px bubbles (true 34 px), 1435 mesh bubbles for 120, "
    "95/120 true bubbles found once",
)
def test_one_pixel_films():
    mesh, img = _foam(1.0, 0.0)
    found, *_ = _scores(mesh, reconstruct_frame(img))
    assert found >= 0.99 * mesh.n_bubbles


@pytest.mark.xfail(
    strict=True,
    raises=NoFilmNetworkError,
    reason="6 px films on 34 px bubbles: NoFilmNetworkError, bubbles fill a median 69% of their cells "
    "(the wet/dry limit is 72%)",
)
def test_six_pixel_films():
    mesh, img = _foam(6.0, 0.0)
    found, *_ = _scores(mesh, reconstruct_frame(img))
    assert found >= 0.99 * mesh.n_bubbles
