"""Two bubbles whose shared film fades along a few pixels are two bubbles (analysis.reconstruction.waists).

Truth by construction: markers drawn as discs and joined pieces, and rendered Voronoi foams whose film between two
whole bubbles is painted over (a gap of about 3 px) at the bubbles' brightness, so that their interiors join
through a narrow waist; the mesh's own bubbles are the truth.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import pixel_foam, render_foam
from analysis.reconstruction.waists import WAIST_PART, WAIST_PIECE, split_waists


def _disc(shape, x, y, r):
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return np.hypot(xx - x, yy - y) <= r


def _markers(pieces, shape=(60, 200)):
    m = np.zeros(shape, np.int32)
    for k, piece in enumerate(pieces, start=1):
        m[piece] = k
    return m


def test_two_discs_joined_by_a_narrow_neck_get_a_marker_each():
    shape = (60, 200)
    plain = [_disc(shape, 20 + 25 * k, 45, 8) for k in range(4)]  # the median marker
    pair = _disc(shape, 130, 15, 8) | _disc(shape, 150, 15, 8)
    pair[14:17, 135:146] = True  # a neck 3 px wide
    m = _markers([*plain, pair])
    n, cut = split_waists(m, 5)
    assert n == 6 and cut.tolist() == [False, False, False, False, False, True]
    # one marker in each disc, none in the neck
    assert m[15, 130] == 5 and m[15, 150] == 6 and m[15, 140] == 0
    assert ((m == 5) & _disc(shape, 130, 15, 8)).sum() == (m == 5).sum()
    assert ((m == 6) & _disc(shape, 150, 15, 8)).sum() == (m == 6).sum()
    assert all((m == k).sum() == plain[k - 1].sum() for k in range(1, 5))  # the others as they were


def test_convex_markers_holes_tips_and_large_regions_stay_whole():
    shape = (60, 200)
    plain = [_disc(shape, 20 + 25 * k, 45, 8) for k in range(4)]
    holed = _disc(shape, 130, 15, 9) & ~_disc(shape, 133, 15, 2)  # a dark spot inside: a hole, no waist
    tip = _disc(shape, 160, 15, 8) | _disc(shape, 174, 15, 4)  # a small lobe: its core under WAIST_PART
    tip[14:17, 166:172] = True
    chain = np.zeros(shape, bool)  # four bubbles' worth joined by necks: over WAIST_PIECE, a region, not bubbles
    for k in range(4):
        chain |= _disc(shape, 20 + 16 * k, 15, 8)
    chain[14:17, 20:70] = True
    assert chain.sum() > WAIST_PIECE * plain[0].sum() and _disc(shape, 0, 0, 2).sum() < WAIST_PART * plain[0].sum()
    m = _markers([*plain, holed, tip, chain])
    before = m.copy()
    n, cut = split_waists(m, 7)
    assert n == 7 and not cut.any() and (m == before).all()


@pytest.mark.parametrize(("diameter", "film_width", "seed"), [(26.0, 2.0, 1), (26.0, 3.0, 2), (13.0, 1.2, 2)])
def test_a_film_faded_along_3_px_parts_its_two_bubbles(diameter, film_width, seed):
    mesh, size = pixel_foam(80, bubble_diameter=diameter, margin=8.0, seed=seed)
    img = render_foam(mesh, (size, size), film_width=film_width, seed=seed)
    # the film nearest the frame's centre between two bubbles, painted over at its midpoint
    sides, ends = mesh.he_bubble.reshape(-1, 2), mesh.film_ends()
    films = [f for f in mesh.film_ids() if min(sides[f]) >= 0]
    mids = np.array([0.5 * (mesh.xy[ends[f][0]] + mesh.xy[ends[f][1]]) for f in films])
    f = films[int(np.argmin(np.hypot(*(mids - size / 2.0).T)))]
    mid = mids[films.index(f)]
    gap = _disc(img.shape, mid[0], mid[1], 1.6)
    centre = img[int(0.4 * size) : int(0.6 * size), int(0.4 * size) : int(0.6 * size)]
    img[gap] = np.percentile(centre, 85) + 0.03 * np.random.default_rng(0).standard_normal(int(gap.sum()))
    truth = mesh.bubble_centroids()[[int(b) for b in sides[f]]]
    res = reconstruct_frame(img)
    found = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    dist, _ = cKDTree(found).query(truth)
    assert (dist < 1.0).all(), dist  # both bubbles, each at its own centroid (merged: 5-17 px off)
    assert res.stats["n_waists"] >= 1
    # the same bubbles as the frame without the gap, nothing more
    clean = reconstruct_frame(render_foam(mesh, (size, size), film_width=film_width, seed=seed))
    d_all, _ = cKDTree(found).query(clean.mesh.bubble_centroids()[clean.mesh.bubble_ids()])
    assert res.mesh.n_bubbles == clean.mesh.n_bubbles and (d_all < 1.0).all()
