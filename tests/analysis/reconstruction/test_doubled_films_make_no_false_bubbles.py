"""A foam photographed with every film doubled (two images of each film a few px apart) gets one bubble
per true bubble: the gaps between the two images of a film are no bubbles.

Foams between two glass plates show each film twice where the camera is not quite normal to the
plates: the films meet the two plates in Plateau borders that a fixed parallax shift sets apart
(the development frames: slivers are 17-19% of the markers). The renderer draws this
(``render_foam(second_image=(dx, dy), second_depth=...)``: the two images absorb independently,
checked below against the closed form of the transmitted light). The truth is the relaxed
120-bubble foam of ``tests/data/relaxed_foams`` at 34 px per bubble; the films' position is that of
the first (darker) image. Before the flooded cells were checked for slivers and fragments, these
frames read as single-filmed (no sliver markers: the gaps top-hat as bright ridges or flood into
small cells) and gave 126, 121 and 133 mesh bubbles for 120 (the first three cases below, in order).
A flooded cell that a sliver's shape or a small size makes a candidate is dropped only where a film fainter
than the frame's films (the second image) parts it from a larger neighbour (the exact check below). Targets are issue 13's: >= 99% of the whole bubbles found once, >= 98% of the
reported bubbles real, median vertex error <= 0.5 px. Scores: ``conftest.score``.
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

import foammesh as fm
from analysis.reconstruction.markers import FAINT_BOUNDARY, faint_cells, weakest_boundary
from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import render_foam, to_pixels

DATA = Path(__file__).resolve().parents[2] / "data" / "relaxed_foams"

#: name: (foam, film width px, shift length px, shift direction degrees, depth of the second image)
CASES = {
    "poly-w3-s5": ("poly120_pinned", 3.0, 5.0, -37.0, 0.5),
    "poly-w2-s5": ("poly120_pinned", 2.0, 5.0, 0.0, 0.5),
    "bi-w2-s5": ("bidisperse120_free", 2.0, 5.0, 60.0, 0.5),
    # the second image cuts squeezed small bubbles' interiors to a sliver's shape (elongation 2.5-4.4,
    # 0.9-1.1 px wide): 112/120 found when such markers were dropped, 118 while the squeezed small bubbles
    # between two films counted as slivers (the frame read as doubled; pairing.two_film_slivers)
    "bi-w2-s4": ("bidisperse120_free", 2.0, 4.0, 60.0, 0.5),
    # fragments at the vertices (18-46 px^2, not elongated) over 0.05 of a median cell that the slivers and
    # small bubbles make 144 px^2: 132 mesh bubbles for 120 when only the median's fraction found them
    "bi-w3-s5": ("bidisperse120_free", 3.0, 5.0, 120.0, 0.5),
}

#: Cases whose gaps kept no marker of their own (2 px between the images, blurred shut): nothing to refuse.
NO_GAP_MARKERS = {"bi-w2-s4"}

#: Cases that do not meet the targets yet, with the measured figures.
XFAIL: dict[str, str] = {}


def _shift(length, degrees):
    t = np.deg2rad(degrees)
    return (length * np.cos(t), length * np.sin(t))


@cache
def _case(key):
    name, width, length, degrees, depth = CASES[key]
    mesh, size = to_pixels(fm.io.load(DATA / f"{name}.foam.npz"), 34.0, 10.0)
    img = render_foam(
        mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=1,
        second_image=_shift(length, degrees), second_depth=depth,
    )  # fmt: skip
    return mesh, reconstruct_frame(img)


def test_the_second_image_absorbs_independently_of_the_first():
    # a two-bubble foam in a box, no blur, noise or gradient: the transmitted light is 1 off the films,
    # 1 - c d where only the second image (6 px to the right) covers a pixel, (1 - c)(1 - c d) where both
    # do (c = contrast, d = depth of the second image)
    mesh = fm.voronoi_foam(2, seed=0, bubble_diameter=40.0, lloyd=0, boundary="pinned")
    c, d = 0.6, 0.5
    kw = {"film_width": 3.0, "blur": 0.0, "noise": 0.0, "gradient": 0.0, "contrast": c}
    size = (int(mesh.xy[mesh.vertex_ids()].max()) + 2,) * 2
    one = render_foam(mesh, size, **kw)
    two = render_foam(mesh, size, second_image=(6.0, 0.0), second_depth=d, **kw)
    full, none = one < 1.0 - (1 - 1e-9) * c, one == 1.0  # fully covered by a film / by none
    back_full, back_none = np.roll(full, 6, axis=1), np.roll(none, 6, axis=1)  # the images 6 px to the right
    inside = np.zeros(one.shape, dtype=bool)
    inside[:, 6:] = True  # np.roll wraps the last columns round
    alone, both, far = inside & none & back_full, inside & full & back_full, inside & none & back_none
    assert min(alone.sum(), both.sum(), far.sum()) > 20
    np.testing.assert_allclose(two[alone], 1.0 - c * d, atol=1e-12)
    np.testing.assert_allclose(two[both], (1.0 - c) * (1.0 - c * d), atol=1e-12)
    np.testing.assert_allclose(two[far], 1.0, atol=1e-12)
    with pytest.raises(ValueError, match="second_depth"):
        render_foam(mesh, size, second_image=(3.0, 0.0), second_depth=1.5, **kw)


@pytest.mark.parametrize(
    "key", [pytest.param(k, marks=pytest.mark.xfail(strict=True, reason=XFAIL[k])) if k in XFAIL else k for k in CASES]
)
def test_doubled_films_every_bubble_found_once_and_none_made(key, synthetic_scores):
    mesh, res = _case(key)
    s = synthetic_scores(mesh, res)
    assert s.found >= 0.99 * mesh.n_bubbles
    # reported bubbles that are real: mesh bubbles holding a true bubble's centroid
    c = mesh.bubble_centroids()[mesh.bubble_ids()]
    lab = set(res.segmentation.labels[np.round(c[:, 1]).astype(int), np.round(c[:, 0]).astype(int)].tolist())
    real = sum(int(b) in lab for b in res.bubble_label)
    assert real >= 0.98 * res.mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles
    assert np.median(s.vertex_error) <= 0.5
    if key not in NO_GAP_MARKERS:
        assert res.segmentation.stats["n_slivers"] > 0  # the gaps were seen and refused, not missed


def test_a_cell_parted_from_a_larger_one_by_a_fainter_film_is_a_gap():
    # four cells, one-pixel lines between them, interiors at level 0: full films (200) between A and B, A and
    # D, C and D; a second image at half the contrast (100) between the narrow B and C, the cell B lies in
    labels = np.zeros((20, 30), dtype=np.int32)
    labels[:, :10], labels[:10, 11:13], labels[:10, 14:], labels[11:, 11:] = 1, 2, 3, 4
    levels = np.zeros(labels.shape, dtype=np.uint8)
    levels[:, 10], levels[10, 11:] = 200, 200
    levels[:10, 13] = 100
    weak, across = weakest_boundary(labels, levels, 4)
    # each boundary over the mean of the films of the cell across it (B's 150, C's (100 * 10 + 200 * 16) / 26;
    # B-D is 2 px long, under MIN_BOUNDARY): A and D 200 / 200, B 100 / (4200 / 26), C 100 / 150
    np.testing.assert_allclose(weak[1:], [1.0, 26 / 42, 2 / 3, 1.0])
    np.testing.assert_array_equal(across[1:], [4, 3, 2, 1])
    area = np.bincount(labels.ravel(), minlength=5).astype(float)
    assert faint_cells(labels, levels, area).tolist() == [False, False, True, False, False]  # B only, not C


def test_of_two_halves_of_one_size_parted_by_a_fainter_film_one_goes():
    # a small bubble that its second image (100) cuts into two halves of 5 x 18 px, full films (200) between
    # them and the large cell around; the halves' faintest boundary is the one between them, and neither is
    # larger than the other: one half goes (its marker), for the other to flood the whole bubble
    labels = np.full((40, 40), 3, dtype=np.int32)
    labels[9:22, 9:29] = 0
    labels[10:15, 10:28], labels[16:21, 10:28] = 1, 2
    levels = np.zeros(labels.shape, dtype=np.uint8)
    levels[labels == 0] = 200
    levels[15, 10:28] = 100
    area = np.bincount(labels.ravel(), minlength=4).astype(float)
    assert area[1] == area[2]
    weak, across = weakest_boundary(labels, levels, 3)
    assert across[1:3].tolist() == [2, 1] and (weak[1:3] < FAINT_BOUNDARY).all()
    flagged = faint_cells(labels, levels, area)
    assert flagged.tolist() == [False, False, True, False]  # one half (the higher label), not the large cell
