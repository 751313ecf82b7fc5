"""A frame mirrored with its empty margins: each foam is bounded by the empty region, not cut off by another's edge.

A rendered foam of 300 bubbles (the truth: the mesh it was drawn from) in a 512^2 frame with empty margins
(10 px on two sides, 30-40 px on the others), mirrored across its right and bottom edges to 1024^2: four foams
separated by empty strips 60-80 px wide, each foam's outline a long straight line of films. Those outlines are
walls; the foam side of each was the side the other walls were on, and for the outlines facing the strips
that is the other foam: every cell was beyond some wall and the whole frame was refused ("no whole bubble with
a closed film boundary"). A wall with no cells along it on one side faces an empty region: the foam is on the
other side, and nothing beyond the empty region is cut off. The mesh is one foam (one component): every
bubble of one of the four copies, where the truth has it, and nothing else.
"""

import numpy as np
from scipy.spatial import cKDTree

from analysis import reconstruct_frame
from analysis.reconstruction.synth import pixel_foam, render_foam


def test_a_frame_mirrored_with_its_empty_margins_keeps_a_whole_foam():
    mesh, size = pixel_foam(300, bubble_diameter=26.0, margin=10.0, seed=4)
    side = 512
    assert size < side - 40  # empty margins of 30 px or more on the right and at the bottom
    img = render_foam(mesh, (side, side), film_width=3.0, seed=4)
    big = np.pad(img, ((0, side), (0, side)), mode="symmetric")
    c0 = mesh.bubble_centroids()[mesh.bubble_ids()]
    copies = []
    for fx in (False, True):
        for fy in (False, True):
            c = c0.copy()
            if fx:
                c[:, 0] = 2 * side - 1 - c[:, 0]
            if fy:
                c[:, 1] = 2 * side - 1 - c[:, 1]
            copies.append(c)
    res = reconstruct_frame(big, roi=None)  # before: SegmentationError
    got = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    best = max(copies, key=lambda c: int((cKDTree(got).query(c)[0] < 3.0).sum()))
    d, _ = cKDTree(got).query(best)
    assert np.mean(d < 3.0) >= 0.99  # one copy whole
    d, _ = cKDTree(best).query(got)
    assert (d < 3.0).all()  # and nothing else
    assert res.stats["n_walls"] >= 8  # the outlines facing the strips are walls
