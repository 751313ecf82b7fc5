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
