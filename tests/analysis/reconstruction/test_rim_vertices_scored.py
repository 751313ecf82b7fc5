"""Vertices at the foam's rim are scored against the truth of their kind: a box's corners against its corners.

``conftest.score`` matched every reconstructed vertex to the nearest true three-fold vertex. The four corners of a
foam pinned in a box are two-fold (the truth's and the reconstruction's, which puts a corner on its outside where a
film along it is no single arc), so a box corner found within 1-2 px read 23-38 px off: 4 of the 40 rim vertices
of the render below, and most of the rim's error. Now a two-fold vertex is scored against every true vertex, the
corners included, and the scores say which vertices are on the rim (on a film to the mesh's outside).

What is left at the rim of a pinned foam is the reconstruction's, not the scoring's: its rim vertices are pinned
where the outer arcs meet the box's line at any angle, not Plateau's 120 degrees, and the dark bands of films
meeting at a small angle run together for several px. Over five renders (films 2-4 px, box and free foams), the
rim's three-fold vertices read a median 0.13 px where their smallest angle is 115-125 degrees (107 vertices),
0.45 px at 80-100 (47), 0.83 px at 60-80 (43) and 1.82 px below 60 (57); a free foam's rim, all at 120 degrees,
reads as its inside. Truth: the relaxed 120-bubble foams of ``tests/data/relaxed_foams`` at 34 px per bubble.
"""

from functools import cache
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

import foammesh as fm
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"


@cache
def _case(name, width, seed):
    mesh, size = to_pixels(fm.io.load(DATA / f"{name}.foam.npz"), 34.0, 10.0)
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=seed)
    return mesh, reconstruct_frame(img)


def test_box_corners_are_scored_against_the_corners(synthetic_scores):
    mesh, res = _case("poly120_pinned", 3.0, 1)
    s = synthetic_scores(mesh, res)
    corner = res.mesh.vertex_degrees()[res.mesh.vertex_ids()] == 2
    # the box's four corners, each found within 0.9-2.1 px of the true one (read 23-38 px off before)
    assert corner.sum() == 4
    assert s.vertex_error[corner].max() <= 2.5
    assert s.rim[corner].all()
    # the rim is the mesh's outline: 40 of 242 vertices; inside it the vertices read 0.09 px (0.20 px p90)
    assert 30 <= s.rim.sum() <= 50
    inner = s.vertex_error[~s.rim]
    assert np.median(inner) <= 0.2 and np.percentile(inner, 90) <= 0.4


def test_a_free_rim_reads_as_its_inside(synthetic_scores):
    mesh, res = _case("bidisperse120_free", 3.0, 22)
    s = synthetic_scores(mesh, res)
    # no corners on a free foam: its outer films meet the inner ones at 120 degrees, as every junction does
    assert (res.mesh.vertex_degrees()[res.mesh.vertex_ids()] == 3).all()
    assert s.rim.sum() >= 25
    assert np.median(s.vertex_error[s.rim]) <= 0.3
    assert np.median(s.vertex_error[~s.rim]) <= 0.3


def _rim_by_angle(mesh, res, s):
    """The reconstruction's three-fold rim vertices: the smallest angle (degrees) between the films of the true
    vertex nearest each (the construction's, from its arcs' tangents) and the vertex's error (px)."""
    tid = mesh.vertex_ids()
    three = tid[mesh.vertex_degrees()[tid] == 3]
    smallest = np.degrees(np.nanmin(mesh.vertex_angles()[three], axis=1))
    rid = res.mesh.vertex_ids()
    k = np.flatnonzero(s.rim & (res.mesh.vertex_degrees()[rid] == 3))
    j = cKDTree(mesh.xy[three]).query(res.mesh.xy[rid[k]])[1]
    return smallest[j], s.vertex_error[k]


def test_acute_rim_junctions_lie_where_the_arcs_meet(synthetic_scores):
    # films meeting at an acute angle run together into one dark band for 1.75 film widths / (2 sin(theta / 2));
    # the vertex is where the films' arcs meet, not where the band parts. Three renders of the pinned foam, films
    # 2-4 px, rim vertices below 60 degrees (30), at 60-80 (45) and 80-100 (33): median 2.24, 0.76, 0.44 px when
    # placed where the band parts, 0.32, 0.20, 0.17 px now; the inner vertices 0.09-0.11 px as before
    cases = [_case("poly120_pinned", w, seed) for w, seed in ((2.0, 2), (3.0, 1), (4.0, 3))]
    scores = [synthetic_scores(m, r) for m, r in cases]
    rim = [_rim_by_angle(m, r, s) for (m, r), s in zip(cases, scores, strict=True)]
    ang, err = np.concatenate([a for a, _ in rim]), np.concatenate([e for _, e in rim])
    for lo, hi in ((0, 60), (60, 80), (80, 100)):
        k = (ang >= lo) & (ang < hi)
        assert k.sum() >= 20, (lo, hi)
        assert np.median(err[k]) <= 0.5, (lo, hi, np.median(err[k]))
    for s in scores:
        assert np.median(s.vertex_error[~s.rim]) <= 0.2
