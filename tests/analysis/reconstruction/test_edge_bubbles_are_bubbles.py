"""A bubble bounded by films all round is a bubble, also at a free cluster's edge, where the outside is background.

Truth by construction: a label image of one round bubble (radius 30 px) with a crescent-shaped small
bubble on its top side (6 px thick, cut off by straight films to the background) and a wider one below
it, in a background that touches the frame's border, with one-pixel watershed lines between the regions.
The round bubble meets the background on either side, between the two others: two films between the
same two regions, which the network read as a boundary that is no closed chain of films, and it dropped
the round bubble. The films between the round bubble and the others are arcs of its circle, so they run
straight into its outer films at both their junctions (read a quarter bubble diameter along the lines):
wall seeds by that test alone, which cut the others off the cluster although no wall (a straight line
of several bubble diameters) is there.
"""

import numpy as np
import pytest

from analysis.reconstruction.reconstruct import build_mesh
from analysis.reconstruction.segmentation import LINE, Segmentation
from analysis.reconstruction.skeleton import extract_network

R, T, CUT = 30.0, 6.0, 45.0  # the bubble's radius, the crescent's thickness, the crescent's lower edge (px)


def _segmentation(lower=True):
    yy, xx = np.mgrid[0:120, 0:120].astype(float)
    r = np.hypot(xx - 60.0, yy - 65.0)
    region = np.ones((120, 120), dtype=np.int32)  # 1: the background
    region[r < R] = 2  # the large bubble
    region[(r >= R) & (r < R + T) & (yy < CUT)] = 3  # the small bubble on its edge
    if lower:
        region[(r >= R) & (r < R + 2 * T) & (yy > 130.0 - CUT)] = 4  # a wider one on the other side
    labels = region.copy()
    # one-pixel lines: a pixel with a 4-neighbour of a smaller label is on the line between the two
    pad = np.pad(region, 1, mode="edge")
    smaller = np.zeros_like(region, dtype=bool)
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        smaller |= pad[1 + dr : 121 + dr, 1 + dc : 121 + dc] < region
    labels[smaller] = LINE
    n = int(region.max())
    area = np.bincount(labels.ravel().clip(0), minlength=n + 1).astype(float)
    area[0] = 0.0
    cx = np.bincount(labels.ravel().clip(0), weights=xx.ravel(), minlength=n + 1) / np.maximum(area, 1)
    cy = np.bincount(labels.ravel().clip(0), weights=yy.ravel(), minlength=n + 1) / np.maximum(area, 1)
    border = np.arange(n + 1) == 1
    seg = Segmentation(
        labels, "dark", area, np.column_stack([cx, cy]), border, np.zeros(n + 1, bool), np.ones(n + 1),
        stats={"bubble_diameter": 2.0 * R, "n_border": 1, "n_oversize": 0},
    )  # fmt: skip
    return seg, region


@pytest.mark.parametrize("lower", [True, False])
def test_bubbles_on_the_edge_and_the_bubble_behind_them_are_all_meshed(lower):
    # lower: the round bubble meets the background along two films; without it, along one, and its film
    # to the crescent runs straight into it at both junctions
    seg, region = _segmentation(lower)
    net = extract_network(seg.labels, seg.centroid, excluded=seg.border, background=seg.border)
    assert not net.bad_labels
    mesh, bubble_label, _, _, counts = build_mesh(seg, net, boundary="free")
    assert sorted(bubble_label.tolist()) == ([2, 3, 4] if lower else [2, 3])
    assert counts["n_outside_main_cluster"] == 0
    # each mesh bubble's area is its region's, lines included on one side: within a line's width of its outline
    areas = np.abs(mesh.bubble_areas()[mesh.bubble_ids()])
    for a, lab in zip(areas, bubble_label, strict=True):
        true = float((region == lab).sum())
        assert abs(a - true) < 0.1 * true + 2.0 * np.sqrt(true)
