"""A bubble whose film runs 2-3 px inside the image border is whole, at any bubble size.

A cell within a strip along the border counts as cut by it. The strip was 3 px at every scale,
0.23 of a diameter at 13 px bubbles and 0.12 at 26 px: the development foam resized x0.5 lost the
bubbles along the crop's edges that x1, x2 and x4 keep. The truth is the construction: a pinned
Voronoi foam drawn with its box film ``margin`` px inside the image, every bubble bounded by films.
"""

import numpy as np
import pytest

from analysis.reconstruction.cells import edge_strip
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import pixel_foam, render_foam


@pytest.mark.parametrize(("diameter", "margin"), [(14.0, 2.5), (16.0, 2.5), (20.0, 2.0)])
def test_bubbles_along_a_film_near_the_border_are_kept(diameter, margin):
    mesh, size = pixel_foam(150, bubble_diameter=diameter, margin=margin, seed=7)
    img = render_foam(mesh, (size, size), film_width=1.0, blur=0.8, noise=0.03, gradient=0.2, seed=3)
    res = reconstruct_frame(img)
    c = mesh.bubble_centroids()[mesh.bubble_ids()]
    lab = res.segmentation.labels[np.round(c[:, 1]).astype(int), np.round(c[:, 0]).astype(int)]
    uniq, counts = np.unique(lab[np.isin(lab, res.bubble_label)], return_counts=True)
    found = int(np.isin(lab, uniq[counts == 1]).sum())
    # measured 149, 150, 150 of 150; a 3 px strip at every scale found 131, 135, 119
    assert found >= 0.98 * mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles  # no cut bubble kept in their place


def test_edge_strip_scales_with_the_bubbles():
    assert [edge_strip(d) for d in (8.0, 13.3, 20.0, 25.2, 100.0)] == [2, 2, 2, 3, 3]
