"""A box drawn as a thin line is found side by side, and a turned thick box is not cut by the region found.

A rendered relaxed foam of 120 bubbles (34 px; the truth: the mesh it was drawn from) in a box, with
another foam's cells all round outside it (:func:`foamtesting.foam_in_a_box`).

Drawn as a 1 px dark line on the foam's outline (the films meeting it from its two sides are 3 px wide),
the junctions on the line sit a pixel or two off it, on the side of the film meeting it there, so its
pieces zig-zag and few of them read as straight through their junctions: one side of the four was found
as a wall (the truth: the four sides drawn). Each side found must lie within 2 px and 1 degree of the
line drawn, and no cell outside the box may be in the mesh: the outside cells that the line cuts leave strips
along it of a sliver's shape, which read the frame's films as doubled (their markers went, and the inside cells
flooded across the line, breaking it) until strips beside a long straight line no longer counted as gaps
(:mod:`analysis.reconstruction.strips`).

With 40 px walls drawn outward and the frame turned by 12 degrees, each turned side darkens a run of
79 columns, wider than the two bubble diameters up to which a dark run with something beyond it is a
thick wall: the region found ended inside it and cut the bubbles along the turned sides (82 of 120).
"""

import numpy as np
import pytest
from foamtesting import foam_in_a_box
from scipy.spatial import cKDTree

import analysis.reconstruction.reconstruct as rc
from analysis import reconstruct_frame
from analysis.reconstruction.roi import detect_roi
from analysis.reconstruction.scale import estimate_scale


def _sides_found(lines: np.ndarray, box, centre, r) -> int:
    x0, y0, x1, y1 = box
    corners = (np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float) - centre) @ r.T + centre
    found = 0
    for k in range(4):
        p, q = corners[k], corners[(k + 1) % 4]
        t = (q - p) / np.hypot(*(q - p))
        n = np.array([-t[1], t[0]])
        for cx, cy, tx, ty, _, _ in lines:
            if abs(tx * t[0] + ty * t[1]) > np.cos(np.radians(1.0)) and abs((np.array([cx, cy]) - p) @ n) < 2.0:
                found += 1
                break
    return found


@pytest.mark.parametrize(
    ("seed", "turn", "inverted", "least"),
    [(5, 0.0, False, 4), (5, 0.0, True, 4), (7, 0.0, False, 4), (6, 12.0, True, 4), (9, 0.0, False, 4)],
)
def test_a_box_drawn_as_a_thin_line_is_found_side_by_side(monkeypatch, seed, turn, inverted, least):
    img, truth, box, (centre, r) = foam_in_a_box(102 if turn == 0 else 70, 1, seed, turn)
    got = {}
    find = rc.find_walls

    def keep(*args):
        got["walls"] = find(*args)
        return got["walls"]

    monkeypatch.setattr(rc, "find_walls", keep)
    res = reconstruct_frame(1.0 - img if inverted else img.copy(), roi=None)
    # before: 1, 1, 1 and 2 sides (the pieces' chords 5-14 degrees off the side, few seeds, none gathered); then
    # 4, 4, 3, 3 while the strips along the line made the frame's films read as doubled
    assert _sides_found(got["walls"].lines, box, centre, r) >= least
    # and nothing beyond the line: the strips that it cuts off the outside cells are no gaps between doubled films
    # (before: 16, 16, 55 and 30 outside cells in the mesh, the inside cells flooded across the line; seed 9: 27,
    # its left side found 4 degrees off, along its lower part only, before walls were turned to the best line)
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    x0, y0, x1, y1 = box
    x, y = ((c - centre) @ r + centre).T
    assert ((x > x0) & (x < x1) & (y > y0) & (y < y1)).all()
    d, _ = cKDTree(c).query(truth)
    assert (d < 3.0).sum() >= 119


@pytest.mark.parametrize(("seed", "inverted"), [(6, False), (6, True), (5, False), (10, True)])
def test_a_turned_thick_box_is_not_cut_by_the_region_found(seed, inverted):
    img, truth, (x0, y0, x1, y1), (centre, r) = foam_in_a_box(70, 40, seed, 12.0, outward=True)
    res = reconstruct_frame(1.0 - img if inverted else img.copy(), roi="auto")
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    d, _ = cKDTree(c).query(truth)
    # 82 of 120 before the turned bands were read across; then 118, 119 and 119 (seeds 6, 5, 10): the region's
    # top and bottom edges cut the turned bands at the box's corners, and the band's marker stopped its depth
    # short of the edge, so the bubble in a cut corner flooded along the unmarked rim to the region's edge
    assert (d < 3.0).sum() == 120
    x, y = ((c - centre) @ r + centre).T
    assert ((x > x0) & (x < x1) & (y > y0) & (y < y1)).all()


def _region(img):
    """The rectangle found as the segmentation finds it (its scale: walls' edges up to a bubble diameter, thick
    walls up to two)."""
    d = estimate_scale(img.astype(np.float32)).bubble_diameter
    m, run = max(3, int(round(0.35 * d))), max(4, int(0.15 * d))
    return detect_roi(img, films="dark", margin=m, background=2.4 * d, min_run=run, wall=int(d), inner_wall=int(2 * d))


def test_a_turned_wall_running_out_of_the_frame_is_a_wall_not_a_band():
    # 50 px walls turned by -15 degrees: the box's right-hand corner (x 441 of 479) lies in the frame's last 102
    # columns, darkened by the turned wall that runs out of the frame there; a dark run along the frame's edge
    # was a band whatever it held, and the region ended 12 px inside it (x1 365), cutting 21 of the 120 bubbles
    img, truth, (x0, y0, x1, y1), (centre, r) = foam_in_a_box(70, 50, 13, -15.0, outward=True)
    corners = (np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float) - centre) @ r.T + centre
    rx0, ry0, rx1, ry1 = _region(img)
    assert ((corners[:, 0] >= rx0) & (corners[:, 0] < rx1) & (corners[:, 1] >= ry0) & (corners[:, 1] < ry1)).all()
    # a straight dark band along the frame's edge (beyond the box, 52 px of cells outside), wider than a bubble and
    # narrower than two, is still left out
    img, *_ = foam_in_a_box(102, 50, 13, 0.0, outward=True)
    img[:, -45:] = 0.25
    assert _region(img)[2] <= img.shape[1] - 45
