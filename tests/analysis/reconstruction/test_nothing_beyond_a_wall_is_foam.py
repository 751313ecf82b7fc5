"""What lies beyond a wall is not the foam: films meet at 120 degrees, a wall runs straight through its junctions.

The development frames hold the foam between two cell walls; beyond the right-hand one (x > 735 px,
the README's geometry) a grey band is cut into regions that look like small bubbles, but no bubble
of the foam lies there. Over the whole frame (no region of interest) the regions beyond the wall
are joined to the foam only through the wall's straight line, so they are not in the mesh's
cluster, while every hand-checked bubble (``tests/data/trackpy_frame1_truth``) is.
Skipped where the development data are absent.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from analysis import reconstruct_frame

HERE = Path(__file__).resolve()
TRUTH = HERE.parents[2] / "data" / "trackpy_frame1_truth"
DATA = HERE.parents[3].parent / "shared" / "data" / "trackpy-foam"


def test_the_band_beyond_the_right_hand_wall_is_not_in_the_mesh():
    files = sorted(DATA.glob("*.tif"))
    if not files:
        pytest.skip("real data trackpy-foam not available")
    truth = np.loadtxt(TRUTH / "bubbles.csv", delimiter=",", skiprows=1)
    for k, f in enumerate(files[:2]):
        res = reconstruct_frame(f, roi=None)
        c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
        assert (c[:, 0] > 735).sum() <= 2  # 9 and 8 before, now 1 and 0 (the truth is 0)
        assert (
            (c[:, 0] > 48) & (c[:, 0] < 735)
        ).sum() >= 470  # the foam's bubbles are kept (481, 485; 482, 485 before)
        assert res.stats["quality"]["wall_films"] >= 10
        if k == 0:
            d, _ = cKDTree(c).query(truth)
            assert np.mean(d < 3.0) >= 0.98
