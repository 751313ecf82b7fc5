"""The automatic region of interest keeps the foam and leaves out cell walls and dark bands whose
positions are known (drawn into a synthetic frame, or read by eye off the real trackpy frames)."""

from pathlib import Path

import numpy as np
import pytest

from analysis import SegmentationError, read_frame, reconstruct_frame
from analysis.reconstruction.roi import detect_roi
from analysis.reconstruction.synth import pixel_foam, render_foam

DATA = Path(__file__).resolve().parents[3].parent / "shared" / "data"


def _foam_in_a_cell(seed):
    """A rendered foam between two textured walls with dark edges, above a dark band; and the foam's box."""
    mesh, size = pixel_foam(150, bubble_diameter=30.0, margin=0.0, seed=seed)
    foam = render_foam(mesh, (size, size), seed=seed, gradient=0.2)
    rng = np.random.default_rng(seed)
    wall, band = 40, 60
    img = np.empty((size + band, size + 2 * wall))
    img[:, :wall] = 0.75 + 0.1 * rng.standard_normal((img.shape[0], wall))  # textured walls
    img[:, -wall:] = 0.75 + 0.1 * rng.standard_normal((img.shape[0], wall))
    img[:, wall - 6 : wall] = 0.3  # their dark edges
    img[:, -wall : -wall + 6] = 0.3
    img[:size, wall:-wall] = foam
    img[size:, wall:-wall] = 0.05  # a dark band below
    return np.clip(img, 0, 1), (wall, 0, wall + size, size)


@pytest.mark.parametrize("seed", [0, 1])
def test_walls_and_band_are_left_out_and_the_foam_kept(seed):
    img, (x0, y0, x1, y1) = _foam_in_a_cell(seed)
    rx0, ry0, rx1, ry1 = detect_roi(img)
    # inside the cell, and no more than a film width plus the margin inside the foam's edge
    assert x0 <= rx0 <= x0 + 8 and x1 - 8 <= rx1 <= x1
    assert y0 <= ry0 <= y0 + 8 and y1 - 8 <= ry1 <= y1  # (the foam box has straight outer films)


def test_walls_give_no_bubbles_by_default():
    img, (x0, y0, x1, y1) = _foam_in_a_cell(2)
    res = reconstruct_frame(img)  # the region of interest is found unless told otherwise
    c = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    assert res.mesh.n_bubbles >= 100
    assert ((c[:, 0] > x0) & (c[:, 0] < x1) & (c[:, 1] < y1)).all()
    # the rectangle ends a third of a bubble outside the walls' 6 px dark edges, not deep in the 40 px walls
    q = res.stats["quality"]
    assert x0 - 20 <= q["roi_x0"] <= x0 and x1 <= q["roi_x1"] <= x1 + 20 and y1 - 12 <= q["roi_y1"] <= y1


def test_a_frame_without_walls_is_kept_whole():
    mesh, size = pixel_foam(100, bubble_diameter=30.0, margin=-8.0, seed=3)
    img = render_foam(mesh, (size - 16, size - 16), seed=3)
    assert detect_roi(img) == (0, 0, img.shape[1], img.shape[0])


def test_unknown_roi_word_is_refused():
    img, _ = _foam_in_a_cell(0)
    with pytest.raises(SegmentationError, match="'auto'"):
        reconstruct_frame(img, roi="walls")


def test_trackpy_frames_get_the_rectangle_read_by_eye():
    files = sorted((DATA / "trackpy-foam").glob("*.tif"))
    if not files:
        pytest.skip("real data trackpy-foam not available")
    # by eye: cell walls end at x ~ 45 and x ~ 732, the dark band starts at y ~ 655
    x0, y0, x1, y1 = detect_roi(read_frame(files[0]))
    assert 45 <= x0 <= 60 and 720 <= x1 <= 735 and y0 == 0 and 640 <= y1 <= 660
    res = reconstruct_frame(files[0], roi="auto")
    # at the frame's scale the rectangle ends outside the walls' dark edges (x ~ 37-47, 732-740), so
    # the bubbles along the walls stay whole
    rx0, ry0, rx1, ry1 = res.segmentation.stats["roi"]
    assert 25 <= rx0 <= 37 and 740 <= rx1 <= 752 and ry0 == 0 and 640 <= ry1 <= 660
    assert res.mesh.n_bubbles >= 450
    assert res.stats["quality"]["roi_x0"] == rx0
    res.mesh.check(geometry=True)


def test_thick_films_along_a_column_are_not_a_wall():
    # a foam filling the frame has no wall whatever its films' width; a column running along a chain of
    # 4-8 px films (30 px bubbles) has a dark median but meets bubble interiors every bubble diameter or so
    mesh, size = pixel_foam(100, bubble_diameter=30.0, margin=-8.0, seed=3)
    for width in (4.0, 6.0, 8.0):
        img = render_foam(mesh, (size - 16, size - 16), seed=3, film_width=width)
        full = (0, 0, img.shape[1], img.shape[0])
        assert detect_roi(img) == full, width
        if width != 6.0:  # the premise: the columns' medians alone read a wall there
            assert detect_roi(img, window=0) != full
