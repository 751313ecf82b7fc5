"""A development frame's bubbles and junctions match the ones checked by eye (tests/data/trackpy_frame1_truth).

The truth (its README says how it was made) lists every bubble whose centroid lies in a window
of the frame; the frame is reconstructed with the default options (region of interest, scale,
polarity all found from the image). Skipped where the development data are absent.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree
from skimage.transform import rescale

from analysis.reconstruction.frames import read_frame
from analysis.reconstruction.reconstruct import reconstruct_frame

HERE = Path(__file__).resolve()
TRUTH = HERE.parents[2] / "data" / "trackpy_frame1_truth"
FRAME = HERE.parents[3].parent / "shared" / "data" / "trackpy-foam" / "V1.75f3.1250001.tif"
X0, Y0, X1, Y1 = 200, 120, 420, 300


@pytest.fixture(scope="module")
def result():
    if not FRAME.exists():
        pytest.skip("real data trackpy-foam not available")
    return reconstruct_frame(FRAME)


def test_whole_bubbles_found_and_reported_bubbles_real(result):
    truth = np.loadtxt(TRUTH / "bubbles.csv", delimiter=",", skiprows=1)
    m = result.mesh
    c = m.bubble_centroids()[m.bubble_ids()]
    inside = (c[:, 0] > X0) & (c[:, 0] < X1) & (c[:, 1] > Y0) & (c[:, 1] < Y1)
    d_found, _ = cKDTree(c).query(truth)
    assert np.mean(d_found < 3.0) >= 0.98  # whole bubbles found
    d_real, _ = cKDTree(truth).query(c[inside])
    assert np.mean(d_real < 3.0) >= 0.98  # reported bubbles are real


def test_junctions_found_where_seen(result):
    truth = np.loadtxt(TRUTH / "junctions.csv", delimiter=",", skiprows=1)
    m = result.mesh
    d, _ = cKDTree(m.xy[m.vertex_ids()]).query(truth)
    assert np.mean(d < 1.5) >= 0.98


@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_the_frame_resized_finds_the_same_hand_checked_bubbles(factor):
    # the truth, not the x1 reconstruction: at x0.5 the frame's 13 px bubbles lose some of the small cells that x1
    # finds, most of them the gaps between a film and its second image (the one false bubble of the window among them)
    if not FRAME.exists():
        pytest.skip("real data trackpy-foam not available")
    img = rescale(read_frame(FRAME), factor, order=1, anti_aliasing=factor < 1)
    res = reconstruct_frame(img)
    truth = np.loadtxt(TRUTH / "bubbles.csv", delimiter=",", skiprows=1)
    m = res.mesh
    c = (m.bubble_centroids()[m.bubble_ids()] + 0.5) / factor - 0.5  # back to the frame's pixels
    inside = (c[:, 0] > X0) & (c[:, 0] < X1) & (c[:, 1] > Y0) & (c[:, 1] < Y1)
    d_found, _ = cKDTree(c).query(truth)
    assert np.mean(d_found < 3.0) >= 0.98  # whole bubbles found
    d_real, _ = cKDTree(truth).query(c[inside])
    assert np.mean(d_real < 3.0) >= 0.98  # reported bubbles are real
