"""Segmentation: the linear-time flooding agrees with scikit-image's watershed, lines are one pixel
wide, polarity and region of interest behave, noise specks get no bubble."""

import numpy as np
import pytest
from scipy import ndimage
from skimage.segmentation import watershed

from analysis.reconstruction.frames import detect_polarity
from analysis.reconstruction.roi import roi_mask
from analysis.reconstruction.segment import segment
from analysis.reconstruction.synth import pixel_foam, render_foam
from analysis.reconstruction.watershed import flood_watershed


@pytest.fixture(scope="module")
def foam():
    mesh, size = pixel_foam(40, bubble_diameter=30.0, margin=10.0, seed=7)
    return mesh, render_foam(mesh, (size, size), seed=7)


def test_flooding_matches_scikit_image_watershed(foam):
    # evenly lit, so that a threshold gives one marker per bubble (two markers in one bubble
    # meet on a plateau, where the meeting line depends on the queue order only)
    img = ndimage.gaussian_filter(render_foam(foam[0], foam[1].shape, gradient=0.0, noise=0.02, seed=1), 1.0)
    markers, n = ndimage.label(img > 0.75, structure=ndimage.generate_binary_structure(2, 1))
    big = np.bincount(markers.ravel()) >= 30  # noise specks make ties whose order is arbitrary
    big[0] = False
    markers = np.where(big[markers], np.cumsum(big)[markers], 0).astype(np.int32)
    ref = watershed(-img, markers, watershed_line=True)
    lev = np.clip((img.max() - img) / np.ptp(img) * 255, 0, 255).astype(np.uint8)
    lab = markers.astype(np.int32)
    flood_watershed(lev, lab, 256)
    both = (ref > 0) & (lab > 0)
    assert (ref[both] == lab[both]).mean() > 0.999
    assert abs((lab == 0).mean() - (ref == 0).mean()) < 0.01


def test_watershed_line_is_one_pixel_and_separates_regions(foam):
    lab = segment(foam[1]).labels
    # no two different regions touch across a pixel side
    for a, b in ((lab[1:, :], lab[:-1, :]), (lab[:, 1:], lab[:, :-1])):
        assert not ((a > 0) & (b > 0) & (a != b)).any()
    # one pixel wide: no 2x2 block is all line
    line = lab == 0
    assert not (line[1:, 1:] & line[:-1, 1:] & line[1:, :-1] & line[:-1, :-1]).any()


def test_polarity_is_detected_and_inverse_images_segment_alike(foam):
    img = foam[1]
    assert detect_polarity(img) == "dark"
    assert detect_polarity(1.0 - img) == "bright"
    a, b = segment(img), segment(1.0 - img)
    assert b.films == "bright"
    assert a.bubbles.size == b.bubbles.size == foam[0].n_bubbles


def test_region_of_interest_flags_cut_bubbles(foam):
    img = foam[1]
    h, w = img.shape
    full = segment(img)
    half = segment(img, roi=(0, 0, w // 2, h))
    assert (half.labels[:, w // 2 :] == -1).all()
    assert half.border.sum() > 1  # bubbles cut by the rectangle's edge are flagged, not dropped
    assert half.bubbles.size < full.bubbles.size
    poly = np.array([[0, 0], [w // 2, 0], [w // 2, h], [0, h]])
    assert np.array_equal(
        roi_mask(poly, img.shape)[:, : w // 2 - 1], roi_mask((0, 0, w // 2, h), img.shape)[:, : w // 2 - 1]
    )


def test_noise_specks_get_no_bubble(foam):
    img = foam[1].copy()
    rng = np.random.default_rng(1)
    # dark specks of 1-2 px inside bubbles split no bubble and add none
    r, c = rng.integers(5, img.shape[0] - 5, 200), rng.integers(5, img.shape[1] - 5, 200)
    img[r, c] = 0.2
    assert segment(img).bubbles.size == foam[0].n_bubbles
