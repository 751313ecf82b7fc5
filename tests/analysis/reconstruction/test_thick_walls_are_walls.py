"""A thick wall is a wall, not a liquid pool's rim: the foam in a box of 12-40 px walls ends at the box.

A rendered relaxed foam of 120 bubbles (34 px; the truth: the mesh it was drawn from) inside a box whose
dark sides, 12, 20 or 40 px thick (0.35-1.2 bubble diameters), are drawn outward from the foam's
straight outer films, with another foam's cells all round outside the box (more of them than inside);
upright and turned by 12 degrees, films dark or (inverted) bright. Every bubble inside must be found
where the truth has it and no cell outside the box may be in the mesh. Before the bands were marked, the
cells along the walls ran into their dark bands (liquid off the films): with 12 px walls the frame was
refused as a wet foam (2.0-2.6% of the cells' area liquid), with 20 and 40 px walls 35 of the 120
bubbles were lost as a pool's rim (38-50 in the region found). The band detector itself is checked on
masks drawn by hand: a straight band is marked, a disc, a ring of liquid round bubbles and a wavy band
of the same width are not.
"""

import numpy as np
import pytest
from foamtesting import foam_in_a_box
from scipy.spatial import cKDTree

from analysis import reconstruct_frame
from analysis.reconstruction.wallbands import mark_wall_bands


@pytest.mark.parametrize(
    ("wall", "turn", "inverted", "roi"),
    [
        (12, 0.0, False, None),
        (12, 12.0, True, "auto"),
        (20, 0.0, True, None),
        (20, 12.0, False, "auto"),
        (40, 0.0, False, "auto"),
        (40, 12.0, True, None),
    ],
)
def test_a_foam_in_a_box_of_thick_walls_ends_at_the_box(wall, turn, inverted, roi):
    img, truth, (x0, y0, x1, y1), (centre, r) = foam_in_a_box(102 if turn == 0 else 70, wall, 5, turn, outward=True)
    res = reconstruct_frame(1.0 - img if inverted else img.copy(), roi=roi)
    assert res.stats["films"] == ("bright" if inverted else "dark")
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    d, _ = cKDTree(c).query(truth)
    assert np.mean(d < 3.0) == 1.0  # every bubble in the box, where the truth has it (before: 85 of 120, or refused)
    x, y = ((c - centre) @ r + centre).T  # where they were before the turn
    assert ((x > x0) & (x < x1) & (y > y0) & (y < y1)).all()  # and nothing beyond the walls
    assert res.stats["n_wall_bands"] >= 1


def _marked(dark, d=30.0, off_film=3):
    markers = np.zeros(dark.shape, np.int32)
    m, _ = mark_wall_bands(markers, dark, d, off_film, 0)
    return m, markers > 0


def test_a_straight_band_is_a_wall_and_a_disc_a_ring_or_a_wavy_band_are_not():
    yy, xx = np.mgrid[:400, :400]
    band = (np.abs(xx - 200) <= 7) & (yy > 40) & (yy < 360)  # 15 px wide, 320 px (10.7 diameters) long
    m, marked = _marked(band)
    assert m == 1 and marked[200, 200] and not marked[~band].any()
    area = int(band.sum())
    disc = np.hypot(xx - 200, yy - 200) <= np.sqrt(area / np.pi)  # a pool holding as much liquid
    assert _marked(disc)[0] == 0
    # liquid round a row of bubbles (a wet row): 15 px bands round 30 px holes
    ring = np.zeros_like(band)
    for cx in range(50, 360, 44):
        rho = np.hypot(xx - cx, yy - 200)
        ring |= rho <= 22 + 7
    for cx in range(50, 360, 44):
        ring &= np.hypot(xx - cx, yy - 200) > 15
    assert _marked(ring)[0] == 0
    wavy = np.abs(xx - 200 - 40 * np.sin(yy / 20.0)) <= 7 / np.cos(np.arctan(2.0 * np.cos(yy / 20.0)))
    wavy &= (yy > 40) & (yy < 360)
    assert _marked(wavy)[0] == 0


def test_a_band_cut_by_the_region_edge_is_marked_to_the_edge():
    # a straight band 15 px wide, 320 px long, running out of the region of interest (rows under 300): its marker
    # reaches the region's edge as it reaches the frame's (before: it stopped its depth, 5 px, short of it)
    yy, xx = np.mgrid[:400, :400]
    band = (np.abs(xx - 200) <= 7) & (yy > 40) & (yy < 360)
    region = yy < 300
    markers = np.zeros(band.shape, np.int32)
    m, _ = mark_wall_bands(markers, band & region, 30.0, 3, 0, region)
    assert m == 1 and (markers[299, 198:203] == 1).all() and not (markers[~(band & region)] > 0).any()
    # cut off at the frame's edge instead, the same band is marked to the edge
    markers = np.zeros((300, 400), np.int32)
    assert mark_wall_bands(markers, band[:300], 30.0, 3, 0)[0] == 1 and (markers[299, 198:203] == 1).all()
    # and the region's edge adds no depth to a band it does not cut, nor makes a band of a thin dark strip along it
    markers = np.zeros(band.shape, np.int32)
    strip = band | ((yy >= 296) & (yy < 300))
    assert mark_wall_bands(markers, strip & region, 30.0, 3, 0, region)[0] == 1
    assert not (markers[296:300, :150] > 0).any() and not (markers[296:300, 250:] > 0).any()


def test_a_band_wider_than_a_bubble_takes_the_markers_in_its_middle():
    # a straight band 50 px wide (1.7 diameters of 30 px bubbles): the local decision can read its middle as
    # interior and put bubbles' markers there; the one on its core is the band's, the one beside it stays
    yy, xx = np.mgrid[:400, :400]
    band = (np.abs(xx - 200) <= 25) & (yy > 20) & (yy < 380)
    markers = np.zeros(band.shape, np.int32)
    markers[150:160, 195:205] = 1  # in the band's middle
    markers[150:160, 240:250] = 2  # a bubble beside it
    m, _ = mark_wall_bands(markers, band, 30.0, 3, 2)
    assert m == 1
    assert (markers[150:160, 195:205] == 3).all() and (markers[150:160, 240:250] == 2).all()
    assert not (markers == 1).any() and (markers[200, 190:211] == 3).all()


@pytest.mark.parametrize(("out", "seed"), [(70, 11), (50, 15)])
def test_a_turned_box_of_walls_wider_than_a_bubble_is_a_dry_foam(out, seed):
    # 50 px walls turned by 20 degrees: the markers in the walls' middle flooded cells of pure liquid (50-130 px
    # each) inside the band, 3.0% of the cells' area liquid off the films, and the frame was refused as a wet foam
    # (2.3-3.3% on seeds 11-13 turned by +-20 degrees). With 50 px of cells outside the box the turned walls run out
    # of the frame at its corners, where the band's core follows the frame's edge: 0.74 of it along straight
    # stretches, no band, and the frame was refused too (3.4%). Now 116-118 of the 120 are found: the 2-4 others
    # are pairs of bubbles merged where their film meets the wall
    img, truth, (x0, y0, x1, y1), (centre, r) = foam_in_a_box(out, 50, seed, 20.0, outward=True)
    res = reconstruct_frame(img, roi="auto")
    assert res.stats["n_wall_bands"] >= 1 and res.stats["off_film_liquid"] < 0.005
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    d, _ = cKDTree(c).query(truth)
    assert (d < 3.0).sum() >= 118
    x, y = ((c - centre) @ r + centre).T
    assert ((x > x0) & (x < x1) & (y > y0) & (y < y1)).all()
