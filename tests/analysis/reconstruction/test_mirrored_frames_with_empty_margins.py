"""Frames holding several foams apart: every foam is kept, each bounded by the empty region around it.

A rendered foam of 300 bubbles (the truth: the mesh it was drawn from) in a 512^2 frame with empty margins
(10 px on two sides, 30-40 px on the others), mirrored across its right and bottom edges to 1024^2: four foams
separated by empty strips 60-80 px wide, each foam's outline a long straight line of films. Those outlines are
walls; the foam side of each was the side the other walls were on, and for the outlines facing the strips
that is the other foam: every cell was beyond some wall and the whole frame was refused ("no whole bubble with
a closed film boundary"). A wall with no cells along it on one side faces an empty region: the foam is on the
other side, and nothing beyond the empty region is cut off. The mesh holds the four foams (four components,
each with its own outside): every bubble of each copy, where the truth has it, and nothing else; the mesh
kept only the largest of them (one copy, 300 of 1200). Two different foams side by side likewise.

The same with the foam region found (``roi="auto"``): it ended at the empty strips, the longest run of rows and
of columns crossed by films, so it held one of the foams (300 bubbles of the 1200, of the 500 side by side and of the
500 one above the other). Empty lines inside a run between walls now stay in the region.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from analysis import reconstruct_frame
from analysis.reconstruction.synth import pixel_foam, render_foam

SIDE = 512


def _components(mesh):
    """The mesh's connected components as sets of bubble ids."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    ends = mesh.film_ends()[mesh.film_ids()]
    n = mesh.xy.shape[0]
    _, comp = connected_components(coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(n, n)))
    bub = mesh.bubble_ids()
    of = comp[mesh.he_origin[mesh.b_halfedge[bub]]]
    return [set(bub[of == c].tolist()) for c in np.unique(of)]


def _every_foam_found(res, foams):
    """Each truth foam (its bubbles' centroids) is one component of the mesh, found whole; nothing else."""
    mesh = res.mesh
    mesh.check(geometry=res.stats["n_still_crossing"] == 0)
    got = mesh.bubble_centroids()[mesh.bubble_ids()]
    truth = np.concatenate(foams)
    d, _ = cKDTree(truth).query(got)
    assert (d < 3.0).all()  # nothing but the foams' bubbles
    comps = _components(mesh)
    assert len(comps) == len(foams)  # before: the largest foam only
    assert mesh.exterior_ids().size == len(foams)
    assert res.stats["n_foams"] == res.stats["quality"]["n_foams"] == len(foams)
    ids = mesh.bubble_ids()
    found = []
    for c in foams:
        d, k = cKDTree(got).query(c)
        hit = d < 3.0
        found.append(int(hit.sum()))
        assert hit.mean() >= 0.99  # whole
        assert {int(ids[i]) for i in k[hit]} in comps  # and one component of its own
    return found


def _foam(n, seed):
    mesh, size = pixel_foam(n, bubble_diameter=26.0, margin=10.0, seed=seed)
    assert size < SIDE - 40  # empty margins of 30 px or more on the right and at the bottom
    return mesh, render_foam(mesh, (SIDE, SIDE), film_width=3.0, seed=seed)


@pytest.mark.parametrize("roi", [None, "auto"])
def test_a_frame_mirrored_with_its_empty_margins_keeps_all_four_foams(roi):
    mesh, img = _foam(300, 4)
    big = np.pad(img, ((0, SIDE), (0, SIDE)), mode="symmetric")
    c0 = mesh.bubble_centroids()[mesh.bubble_ids()]
    copies = []
    for fx in (False, True):
        for fy in (False, True):
            c = c0.copy()
            if fx:
                c[:, 0] = 2 * SIDE - 1 - c[:, 0]
            if fy:
                c[:, 1] = 2 * SIDE - 1 - c[:, 1]
            copies.append(c)
    res = reconstruct_frame(big, roi=roi)  # before: SegmentationError, then one copy (300 bubbles; "auto": 300)
    found = _every_foam_found(res, copies)
    assert sum(found) >= 0.99 * 1200
    assert res.stats["n_walls"] >= 8  # the outlines facing the strips are walls


@pytest.mark.parametrize(("roi", "axis"), [(None, 1), ("auto", 1), ("auto", 0)])
def test_two_different_foams_side_by_side(roi, axis):
    m1, img1 = _foam(300, 4)
    m2, img2 = _foam(200, 7)
    frame = np.concatenate([img1, img2], axis=axis)  # empty strip 40-50 px wide between them
    c1 = m1.bubble_centroids()[m1.bubble_ids()]
    c2 = m2.bubble_centroids()[m2.bubble_ids()] + ([SIDE, 0.0] if axis == 1 else [0.0, SIDE])
    res = reconstruct_frame(frame, roi=roi)  # before: the 300-bubble foam only (with either region)
    _every_foam_found(res, [c1, c2])
