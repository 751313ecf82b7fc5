"""Connected components by runs give scipy.ndimage's labels (the same numbering), exact moments, sizes and first pixels, the
speck filter of scipy's 8-connected labels, their bounding boxes as scipy's find_objects gives them, and each region's largest distance to the background as
scipy's Euclidean distance transform gives it."""

import numpy as np
import pytest
from scipy import ndimage

from analysis.reconstruction.components import (
    component_boxes,
    drop_specks,
    image_moments,
    label_moments,
    label_sizes,
    region_reach,
)

RNG = np.random.default_rng(5)
CROSS = ndimage.generate_binary_structure(2, 1)
MASKS = [RNG.random((60, 75)) < p for p in (0.2, 0.5, 0.6, 0.8)] + [
    RNG.random((1, 40)) < 0.5,
    RNG.random((40, 1)) < 0.5,
    np.ones((7, 9), dtype=bool),
    np.zeros((5, 4), dtype=bool),
    np.indices((9, 10)).sum(axis=0) % 2 == 0,  # a checkerboard: every pixel its own 4-connected component
    ndimage.binary_dilation(RNG.random((80, 90)) < 0.02, iterations=3),  # blobs, some merged
]


@pytest.mark.parametrize("mask", MASKS)
def test_labels_and_moments(mask):
    ref, n = ndimage.label(mask, structure=CROSS)
    labels, k, m, origin = label_moments(mask)
    assert k == n and np.array_equal(labels, ref)
    rows, cols = np.nonzero(mask)
    for lab in range(1, n + 1):
        sel = ref[rows, cols] == lab
        r, c = rows[sel], cols[sel]
        first = np.argmin(r * mask.shape[1] + c)  # raster order
        x, y = c - c[first], r - r[first]
        assert origin[:, lab].tolist() == [c[first], r[first]]
        assert m[:, lab].tolist() == [x.size, x.sum(), y.sum(), (x * x).sum(), (y * y).sum(), (x * y).sum()]


@pytest.mark.parametrize("mask", MASKS)
def test_sizes_and_first_pixels(mask):
    ref, n = ndimage.label(mask, structure=CROSS)
    k, count, origin = label_sizes(mask)
    assert k == n and count.tolist() == [0] + np.bincount(ref.ravel(), minlength=n + 1)[1:].tolist()
    for lab in range(1, n + 1):
        r, c = np.nonzero(ref == lab)  # raster order: the first is the component's first pixel
        assert origin[:, lab].tolist() == [c[0], r[0]]


@pytest.mark.parametrize("mask", MASKS)
def test_specks_are_the_small_eight_connected_components(mask):
    lab, n = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
    keep = np.bincount(lab.ravel(), minlength=n + 1) >= 6
    keep[0] = False
    assert np.array_equal(drop_specks(mask, 6), keep[lab])


@pytest.mark.parametrize("mask", MASKS)
def test_boxes_of_the_eight_connected_components(mask):
    lab, n = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
    want = [[r.start, c.start, r.stop, c.stop] for r, c in ndimage.find_objects(lab)]
    box = component_boxes(mask)
    assert box.shape == (n, 4) and box.tolist() == want


@pytest.mark.parametrize("mask", MASKS)
def test_region_reach_is_the_largest_distance_transform_value(mask):
    lab, n = ndimage.label(mask, structure=CROSS)
    reach, edge = region_reach(mask)
    assert reach.size == edge.size == n
    if n == 0:
        return
    dist = ndimage.distance_transform_edt(mask).astype(np.float32) if (~mask).any() else np.full(mask.shape, np.inf)
    ref = ndimage.maximum(dist, lab, np.arange(1, n + 1))
    border = np.zeros(n + 1, dtype=bool)
    border[np.concatenate([lab[0], lab[-1], lab[:, 0], lab[:, -1]])] = True
    # regions come in no particular order: compare (reach, touches the border) as sorted pairs
    got = sorted(zip(reach.tolist(), edge.tolist(), strict=True))
    want = sorted(zip(np.asarray(ref, dtype=np.float32).tolist(), border[1:].tolist(), strict=True))
    assert got == want


def test_image_moments_of_a_label_image():
    labels = RNG.integers(-1, 6, size=(40, 50)).astype(np.int32)
    labels[:, 20:35] = 3  # long runs
    m, origin = image_moments(labels, 7)  # label 6 and 7: no pixels (6 never drawn: integers < 6)
    for lab in range(1, 8):
        r, c = np.nonzero(labels == lab)
        if r.size == 0:
            assert not m[:, lab].any() and not origin[:, lab].any()
            continue
        x, y = c - c[0], r - r[0]  # np.nonzero is in raster order
        assert origin[:, lab].tolist() == [c[0], r[0]]
        assert m[:, lab].tolist() == [x.size, x.sum(), y.sum(), (x * x).sum(), (y * y).sum(), (x * y).sum()]
