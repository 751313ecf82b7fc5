"""The same foam photographed differently gives the same bubbles (../shared/data, skipped where absent).

Truth is the foam itself: a crop, an inverted or unevenly lit copy, or a magnified copy of a
development frame shows the same bubbles at the same (scaled) places as the frame; each
variant is reconstructed without being told its scale or polarity.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree
from skimage.transform import rescale

from analysis.reconstruction.frames import read_frame
from analysis.reconstruction.reconstruct import reconstruct_frame

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data" / "trackpy-foam"


def _centroids(res):
    m = res.mesh
    return m.bubble_centroids()[m.bubble_ids()]


@pytest.fixture(scope="module")
def frame():
    files = sorted(DATA.glob("*.tif"))
    if not files:
        pytest.skip("real data trackpy-foam not available")
    img = read_frame(files[0])
    base = img[60:330, 48:735]  # the dry foam between the walls, above the wet interface
    res = reconstruct_frame(base)
    return img, base, res, _centroids(res)


def test_crops_find_every_whole_bubble_where_the_frame_does(frame):
    img, base, res, c = frame
    c = c + [48.0, 60.0]
    d = res.stats["bubble_diameter"]
    for y0, x0 in ((170, 304), (102, 157), (61, 66), (140, 480)):
        h, w = 150, 250
        cc = _centroids(reconstruct_frame(img[y0 : y0 + h, x0 : x0 + w])) + [x0, y0]
        inside = (c[:, 0] > x0 + d) & (c[:, 0] < x0 + w - d) & (c[:, 1] > y0 + d) & (c[:, 1] < y0 + h - d)
        assert inside.sum() >= 20
        dist, _ = cKDTree(cc).query(c[inside])
        assert (dist < 1.0).all(), (y0, x0, dist.max())


def test_inverted_contrast_gives_the_same_bubbles(frame):
    _, base, res, c = frame
    inv = reconstruct_frame(1.0 - base)
    assert inv.stats["films"] == "bright" and res.stats["films"] == "dark"
    dist, _ = cKDTree(_centroids(inv)).query(c)
    assert inv.mesh.n_bubbles == res.mesh.n_bubbles and (dist < 0.5).all()


def test_strong_illumination_gradient(frame):
    _, base, res, c = frame
    xx = np.arange(base.shape[1])[None, :] / (base.shape[1] - 1)
    lit = reconstruct_frame(base * (0.3 + 0.7 * xx))  # a third of the light on the left
    dist, _ = cKDTree(_centroids(lit)).query(c)
    assert np.mean(dist < 1.0) >= 0.9


# x0.5: -0.7% of the bubbles (-2.9% while the border strip was 3 px at every scale: cells.edge_strip)
@pytest.mark.parametrize(("factor", "count_tol"), [(0.5, 0.02), (2.0, 0.02), (4.0, 0.02)])
def test_magnification(frame, factor, count_tol):
    _, base, res, c = frame
    big = reconstruct_frame(rescale(base, factor, order=1, anti_aliasing=factor < 1))
    assert abs(big.stats["bubble_diameter"] / (factor * res.stats["bubble_diameter"]) - 1.0) < 0.1
    cc = (_centroids(big) + 0.5) / factor - 0.5  # back to the frame's pixels
    assert abs(cc.shape[0] / c.shape[0] - 1.0) < count_tol
    dist, _ = cKDTree(cc).query(c)
    assert np.mean(dist < 3.0) >= 0.95


def test_strong_illumination_gradient_across_the_full_frame(frame):
    # the whole frame (walls, wet interface) lit from a fifth on the left to full on the right
    img = frame[0]
    full = reconstruct_frame(img)
    c = _centroids(full)
    xx = np.arange(img.shape[1])[None, :] / (img.shape[1] - 1)
    lit = reconstruct_frame(img * (0.2 + 0.8 * xx))
    assert lit.stats["films"] == "dark"
    assert lit.stats["roi"] == full.stats["roi"]  # the walls and the wet interface found as without the gradient
    assert abs(lit.mesh.n_bubbles / full.mesh.n_bubbles - 1.0) < 0.02
    dist, _ = cKDTree(_centroids(lit)).query(c)
    assert np.mean(dist < 1.0) >= 0.95
