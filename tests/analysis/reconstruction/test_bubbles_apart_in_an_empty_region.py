"""Bubbles apart from the foam, in an empty region, are bubbles: bounded by films all round, they are in the mesh.

A round raft of a Voronoi foam's bubbles (those within 0.3 of the frame's side of its centre, the raft's outline the
films of its outer bubbles) lies in an empty frame with double and triple bubbles round it, each a few bubble diameters
from the raft and from each other (the truth: the meshes drawn). Each double or triple bubble is a cluster of its own
whose bubbles all have a film facing the empty background: the cluster rule, which keeps a cluster holding a bubble
bounded by the cluster's bubbles alone (and drops the few cells that only walls or excluded regions join to a foam),
dropped them all (0 of 22 on three renders; 170-178 raft bubbles found). A cluster whose every film is shared within it
or faces an empty region (flagged ``oversize``: no film crosses it), none a wall's, is now kept, with the region found
and over the whole frame: each is a separate foam of the mesh (``n_foams``).

A lone single bubble, one closed film without a junction, has no vertex in the film network and is not in the mesh
(the mesh's topology could hold it, as three two-fold vertices on its film): it is reported as rejected, with its reason
(``rejected_lone`` of the quality report), not among the boundaries that are not one closed chain of films
(``rejected_open_boundary``, where it was counted before).
"""

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import cKDTree

import foammesh as fm
from analysis import reconstruct_frame
from analysis.reconstruction.reconstruct import lone_bubbles
from analysis.reconstruction.synth import pixel_foam, render_foam

SIDE, D = 700, 26.0


def _cover(mesh):
    return 1.0 - render_foam(mesh, (SIDE, SIDE), film_width=3.0, blur=0, noise=0, gradient=0, contrast=1.0, seed=None)


def _raft(seed):
    """A round raft of a Voronoi foam's bubbles at the frame's centre, and its radius (px)."""
    foam, size = pixel_foam(600, bubble_diameter=D, margin=0.0, seed=seed)
    ctr, radius = np.array([size / 2, size / 2]), 0.3 * size
    cen = foam.bubble_centroids()
    polys = [
        foam.xy[[int(v.id) for v in foam.bubble(int(b)).vertices()]] - ctr + SIDE / 2
        for b in foam.bubble_ids()
        if np.hypot(*(cen[b] - ctr)) < radius
    ]
    return fm.from_polygons(polys, boundary="free"), radius


def _scene(seed):
    raft, radius = _raft(seed)
    cover = _cover(raft)
    rng = np.random.default_rng(seed)
    clusters = []
    for k in range(10):
        t = 2 * np.pi * k / 10 + rng.uniform(-0.1, 0.1)
        rr = radius + 2.5 * D + (k % 2) * 2.2 * D
        x, y, r = SIDE / 2 + rr * np.cos(t), SIDE / 2 + rr * np.sin(t), D * rng.uniform(0.4, 0.7)
        if k % 2:  # a double bubble
            ps = [[(x - 2 * r, y - r), (x, y - r), (x, y + r), (x - 2 * r, y + r)]]
            ps.append([(x, y - r), (x + 2 * r, y - r), (x + 2 * r, y + r), (x, y + r)])
        else:  # a triple bubble
            c, e = (
                np.array([x, y]),
                [np.array([np.cos(a), np.sin(a)]) * 1.6 * r for a in np.pi / 2 + np.r_[0, 2, 4] * np.pi / 3],
            )
            ps = [np.array([c, c + e[i], c + e[i] + e[(i + 1) % 3], c + e[(i + 1) % 3]]) for i in range(3)]
        m = fm.from_polygons(ps, boundary="free")
        cover = np.maximum(cover, _cover(m))
        clusters.append(m.bubble_centroids()[m.bubble_ids()])
    noise = 0.03 * np.random.default_rng(seed).standard_normal((SIDE, SIDE))
    img = np.clip(1.0 - 0.7 * ndimage.gaussian_filter(cover, 0.8) + noise, 0.0, 1.0)
    return img, raft.bubble_centroids()[raft.bubble_ids()], clusters


@pytest.mark.parametrize(("seed", "roi"), [(1, "auto"), (3, None)])
def test_double_and_triple_bubbles_beside_a_raft_are_kept(seed, roi):
    img, raft, clusters = _scene(seed)
    res = reconstruct_frame(img, roi=roi)
    got = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    d, _ = cKDTree(got).query(raft)
    assert np.mean(d < 3.0) >= 0.98  # the raft
    apart = np.concatenate(clusters)
    d, _ = cKDTree(got).query(apart)
    assert (d < 3.0).all()  # every bubble of every double and triple bubble (before: none)
    d, _ = cKDTree(np.concatenate([raft, apart])).query(got)
    assert (d < 3.0).all()  # and nothing else
    assert res.stats["n_foams"] == 1 + len(clusters)


def test_lone_single_bubbles_are_reported_as_lone():
    raft, radius = _raft(2)
    cover = _cover(raft)
    singles = []
    for k in range(7):  # round bubbles (16-gons drawn as one closed film each), apart from the raft and each other
        t, r = 2 * np.pi * k / 7, D * (0.4 + 0.05 * k)
        x, y = SIDE / 2 + (radius + 3 * D) * np.cos(t), SIDE / 2 + (radius + 3 * D) * np.sin(t)
        a = 2 * np.pi * np.arange(16) / 16
        one = fm.from_polygons([np.column_stack([x + r * np.cos(a), y + r * np.sin(a)])], boundary="free")
        cover = np.maximum(cover, _cover(one))
        singles.append((x, y))
    noise = 0.03 * np.random.default_rng(2).standard_normal((SIDE, SIDE))
    img = np.clip(1.0 - 0.7 * ndimage.gaussian_filter(cover, 0.8) + noise, 0.0, 1.0)
    res = reconstruct_frame(img, roi=None)
    got = res.mesh.bubble_centroids()[res.mesh.bubble_ids()]
    truth = raft.bubble_centroids()[raft.bubble_ids()]
    assert np.mean(cKDTree(got).query(truth)[0] < 3.0) >= 0.98  # the raft
    assert (cKDTree(got).query(np.array(singles))[0] > 3.0).all()  # no single bubble in the mesh
    q = res.stats["quality"]
    assert q["rejected_lone"] == len(singles)  # each reported as lone, not as open boundaries (before: 8 open, now 1)
    assert q["rejected_open_boundary"] <= 1  # (the region round them)
    lone = res.segmentation.centroid[lone_bubbles(res.segmentation, res.network)]
    assert (cKDTree(np.array(singles)).query(lone)[0] < 1.0).all()  # and they are the single bubbles
