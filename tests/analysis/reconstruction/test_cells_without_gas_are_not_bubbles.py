"""A cell whose brightest point never nears the level of the gas in the cells around is no bubble.

The development foam's full frame (../shared/data, skipped where absent) holds the foam between
two cell walls; the grey band inside the right-hand wall (x > 735 px, the README's geometry and the
region of interest of ``test_real_frames``) is cut into cells that are not bubbles: the truth is
that no bubble lies there. (The sparkling-wine quarter that passed as dry: ``test_wet_foams_are_refused``.)
"""

from pathlib import Path

import numpy as np
import pytest

from analysis import reconstruct_frame

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


def test_the_grey_band_inside_a_wall_gives_fewer_false_bubbles():
    files = sorted((DATA / "trackpy-foam").glob("*.tif"))
    if not files:
        pytest.skip("real data trackpy-foam not available")
    res = reconstruct_frame(files[2])  # no region of interest: walls, liquid and band in the frame
    seg = res.segmentation
    flagged = np.flatnonzero(seg.no_gas)
    # 13 of the band's cells before the markers on the wall band's core were the band's, 4 now (fewer cells there)
    assert flagged.size >= 3
    x = seg.centroid[flagged, 0]
    assert ((x < 48) | (x > 735)).all()  # all in the walls' bands: no bubble of the foam is lost
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    assert ((c[:, 0] > 48) & (c[:, 0] < 735)).sum() >= 430  # the foam's bubbles are all kept
    assert (c[:, 0] > 735).sum() <= 9  # 18 before (the truth is 0; the band's brighter cells remain)
    assert res.stats["quality"]["rejected_no_gas"] == flagged.size
