"""What lies beyond a wall is not the foam: films meet at 120 degrees, a wall is a long straight line.

The development frames hold the foam between two cell walls; beyond the right-hand one (x > 735 px,
the README's geometry) a grey band is cut into regions that look like small bubbles, but no bubble
of the foam lies there (the truth: 0 on every frame). Over the whole frame (no region of interest), and
in the region found (which reaches past the wall on two frames), none of them may be in the mesh, on
all nine frames, while every hand-checked bubble
(``tests/data/trackpy_frame1_truth``) is. On frame 9 the wall's straight line is broken where films
meet it from its two sides a few px apart (the piece between their junctions reads 21-23 degrees off
straight on the pixel grid), on frame 1 where wet bubbles' films run along it: 8 and 1 false bubbles
before walls were found as whole lines.

A rendered relaxed foam (the truth: the mesh it was drawn from) inside a box of thick dark walls, with
another foam's cells all round outside the box (more of them than inside), upright and turned by 12
degrees: every bubble inside must be found and no cell outside the box may be in the mesh, over the
whole frame and in the region found.
The right half of a frame, holding the right-hand wall alone, keeps the foam on its side (the bubbles the
whole frame gives there) and nothing beyond it. Skipped where the development data are absent (the box case always runs).
"""

from pathlib import Path

import numpy as np
import pytest
from foamtesting import foam_in_a_box
from scipy.spatial import cKDTree

from analysis import reconstruct_frame
from analysis.reconstruction.frames import read_frame

HERE = Path(__file__).resolve()
TRUTH = HERE.parents[2] / "data" / "trackpy_frame1_truth"
DATA = HERE.parents[3].parent / "shared" / "data" / "trackpy-foam"


def test_the_band_beyond_the_right_hand_wall_is_not_in_the_mesh():
    files = sorted(DATA.glob("*.tif"))
    if not files:
        pytest.skip("real data trackpy-foam not available")
    truth = np.loadtxt(TRUTH / "bubbles.csv", delimiter=",", skiprows=1)
    beyond, beyond_auto = [], []
    for k, f in enumerate(files):
        auto = reconstruct_frame(f)  # the region found reaches past the wall on frames 6 and 9 (x 31-768)
        c = auto.mesh.bubble_centroids()[auto.mesh.bubble_ids()]
        beyond_auto.append(int((c[:, 0] > 735).sum()))
        res = reconstruct_frame(f, roi=None)
        c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
        beyond.append(int((c[:, 0] > 735).sum()))
        assert ((c[:, 0] > 48) & (c[:, 0] < 735)).sum() >= 470  # the foam's bubbles are kept (481-488)
        assert res.stats["quality"]["wall_films"] >= 10
        if k == 0:
            d, _ = cKDTree(c).query(truth)
            assert np.mean(d < 3.0) >= 0.98
    assert beyond == [0] * len(files)  # 1, 0, 0, 0, 0, 2, 0, 2, 8 with walls read junction by junction
    assert beyond_auto == [0] * len(files)  # 0, 0, 0, 0, 0, 2, 0, 0, 6


def test_a_crop_holding_one_wall_keeps_the_foam_on_its_side():
    # the right half of a frame: the right-hand wall's inner edge (x 731-745) and its outer edge (x 760) are
    # both walls, a bubble diameter apart; the foam's side is not the one the other edge is on. The crop
    # must give the bubbles the whole frame gives there (the foam's, whole in the crop) and none beyond.
    frame = DATA / "V1.75f3.1250001.tif"
    if not frame.exists():
        pytest.skip("real data trackpy-foam not available")
    whole = reconstruct_frame(frame, roi=None)
    c0 = whole.mesh.bubble_centroids()[whole.mesh.bubble_ids()]
    res = reconstruct_frame(read_frame(frame)[:, 400:], roi=None)
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()] + [400.0, 0.0]
    d, _ = cKDTree(c).query(c0[(c0[:, 0] > 440) & (c0[:, 0] < 735)])
    # 97.7% (5 of 214 differ near the top, cut otherwise at the crop's own scale); 16 bubbles in all when the
    # foam's side of a wall was the side the other walls were on, whatever their distance
    assert np.mean(d < 3.0) >= 0.95 and (c[:, 0] > 735).sum() == 0
    assert res.stats["n_walls"] >= 2


@pytest.mark.parametrize("roi", [None, "auto"])
@pytest.mark.parametrize(("out", "wall", "seed", "turn"), [(102, 8, 5, 0.0), (50, 5, 6, 12.0)])
def test_a_foam_in_a_box_ends_at_the_box(out, wall, seed, turn, roi):
    img, truth, (x0, y0, x1, y1), (centre, r) = foam_in_a_box(out, wall, seed, turn)
    res = reconstruct_frame(img.copy(), roi=roi)
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    d, _ = cKDTree(c).query(truth)
    assert np.mean(d < 3.0) >= 0.99  # the foam in the box is found
    x, y = ((c - centre) @ r + centre).T  # where they were before the turn
    inside = (x > x0) & (x < x1) & (y > y0) & (y < y1)
    assert inside.all()  # and nothing beyond its walls (before: 255, 74 outside cells; turned, 74 with the region)
    if roi is None:
        assert res.stats["n_walls"] >= 4  # the four sides
