"""Junctions of four or more films split into three-fold vertices: the new zero-length film lies between
the two closest opposite bubbles, its vertices straddle the junction 1 px apart, every vertex ends
three-fold, and the opposite pairs are reported uncertain."""

import numpy as np
import pytest

from analysis.reconstruction.junctions import split_junctions


def star(k, labels):
    """A junction at the origin with ``k`` straight films of 10 px; region ``labels[i]`` lies between film
    ``i`` (at angle 2 pi i / k) and film ``i + 1``. Returns the network arrays split_junctions takes."""
    ang = 2 * np.pi * np.arange(k) / k
    xy = np.vstack([[0.0, 0.0], 10.0 * np.column_stack([np.cos(ang), np.sin(ang)])])
    ends = np.array([[0, i + 1] for i in range(k)])
    pairs = np.sort(np.array([[labels[i - 1], labels[i]] for i in range(k)]), axis=1)
    t = np.arange(1.0, 10.0)
    pix = np.vstack([np.column_stack([t * np.cos(a), t * np.sin(a)]) for a in ang])
    owner = np.repeat(np.arange(k), t.size)
    fold = np.bincount(ends.ravel(), minlength=k + 1)
    return xy, ends, pairs, fold, pix, owner


def sector_centroids(k, labels, radius):
    """Centroid of each region at ``radius[i]`` px along the bisector of its sector."""
    cen = np.full((max(labels) + 1, 2), np.nan)
    for i, lab in enumerate(labels):
        a = 2 * np.pi * (i + 0.5) / k
        cen[lab] = radius[i] * np.array([np.cos(a), np.sin(a)])
    return cen


@pytest.mark.parametrize("near", [(2, 4), (1, 3)])
def test_four_fold_junction_gets_the_film_between_the_closest_opposite_bubbles(near):
    labels = [1, 2, 3, 4]
    xy, ends, pairs, fold, pix, owner = star(4, labels)
    radius = [2.0 if lab in near else 6.0 for lab in labels]
    out_xy, out_ends, out_pairs, parents, uncertain, regions = split_junctions(
        xy, ends, pairs, fold, pix, owner, sector_centroids(4, labels, radius)
    )
    assert out_xy.shape[0] == xy.shape[0] + 1 and out_ends.shape[0] == ends.shape[0] + 1
    assert parents.tolist() == [0]
    assert tuple(out_pairs[-1]) == near  # the new film is shared by the two close bubbles
    u, v = out_ends[-1]
    assert np.hypot(*(out_xy[u] - out_xy[v])) == pytest.approx(1.0)
    assert np.allclose(0.5 * (out_xy[u] + out_xy[v]), [0.0, 0.0])
    # the new film separates the two far bubbles: it runs along the line through their centroids
    far = [lab for lab in labels if lab not in near]
    cen = sector_centroids(4, labels, radius)
    d = cen[far[1]] - cen[far[0]]
    e = out_xy[u] - out_xy[v]
    assert abs(e[0] * d[1] - e[1] * d[0]) < 1e-9 * np.hypot(*d)
    assert np.bincount(out_ends.ravel()).tolist() == [3, 1, 1, 1, 1, 3]
    # each new vertex holds the two close bubbles and one far one
    assert sorted(map(tuple, (regions[u], regions[v]))) == sorted(tuple(sorted([*near, f])) for f in far)
    assert uncertain == {(1, 3), (2, 4)}


def test_five_fold_junction_becomes_three_three_fold_vertices():
    labels = [1, 2, 3, 4, 5]
    xy, ends, pairs, fold, pix, owner = star(5, labels)
    out_xy, out_ends, out_pairs, parents, uncertain, regions = split_junctions(
        xy, ends, pairs, fold, pix, owner, sector_centroids(5, labels, [3.0, 4.0, 5.0, 6.0, 7.0])
    )
    assert out_xy.shape[0] == 8 and out_ends.shape[0] == 7
    assert parents.tolist() == [0, 0]
    deg = np.bincount(out_ends.ravel(), minlength=8)
    assert deg[[0, 6, 7]].tolist() == [3, 3, 3] and (deg[1:6] == 1).all()
    # every region around the junction still meets the films of its two original neighbours' sides,
    # and each new film separates two regions that were not neighbours
    for a, b in out_pairs[5:]:
        assert (b - a) % 5 not in (1, 4)
    # the five non-neighbouring pairs of the original junction are uncertain
    assert uncertain == {(1, 3), (1, 4), (2, 4), (2, 5), (3, 5)}
    assert all(len(regions[j]) == 3 for j in (0, 6, 7))


def test_three_fold_network_is_left_alone():
    xy, ends, pairs, fold, pix, owner = star(3, [1, 2, 3])
    out_xy, out_ends, out_pairs, parents, uncertain, regions = split_junctions(xy, ends, pairs, fold, pix, owner, None)
    assert np.array_equal(out_xy, xy) and np.array_equal(out_ends, ends) and np.array_equal(out_pairs, pairs)
    assert parents.size == 0 and uncertain == set() and regions == {}
