"""Reconstruction of rendered foams matches the known foam: bubbles, vertices, arc heights.

The truth is the mesh the frame was drawn from (films 2-4 px wide, blurred, noisy,
unevenly lit); the reconstruction never sees it.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from analysis.reconstruction.reconstruct import reconstruct_frame
from analysis.reconstruction.synth import curve_films, pixel_foam, render_foam


def _truth_and_result(width, seed):
    mesh, size = pixel_foam(120, bubble_diameter=30.0, margin=10.0, seed=seed)
    curve_films(mesh, 0.08, seed)
    img = render_foam(mesh, (size, size), film_width=width, blur=0.8, noise=0.04, gradient=0.35, seed=seed)
    return mesh, reconstruct_frame(img)


@pytest.fixture(scope="module", params=[(2.0, 1), (3.0, 2), (4.0, 3)], ids=["w2", "w3", "w4"])
def case(request):
    return _truth_and_result(*request.param)


def _true_to_label(mesh, res):
    c = mesh.bubble_centroids()[mesh.bubble_ids()]
    return res.segmentation.labels[np.round(c[:, 1]).astype(int), np.round(c[:, 0]).astype(int)]


def test_at_least_99_percent_of_bubbles_are_found_once(case):
    mesh, res = case
    lab = _true_to_label(mesh, res)
    in_mesh = np.isin(lab, res.bubble_label)
    # found = the true bubble's centre lies in a mesh bubble that no other true bubble's centre lies in
    uniq, counts = np.unique(lab[in_mesh], return_counts=True)
    found = np.isin(lab, uniq[counts == 1]).sum()
    assert found >= 0.99 * mesh.n_bubbles
    assert res.mesh.n_bubbles <= mesh.n_bubbles  # no invented bubbles


def test_vertex_positions_within_one_pixel_median(case):
    mesh, res = case
    tv = mesh.xy[mesh.vertex_ids()]
    inner = mesh.vertex_degrees()[mesh.vertex_ids()] == 3  # the container's corners are not junctions
    rv = res.mesh.xy[res.mesh.vertex_ids()]
    d, _ = cKDTree(tv[inner]).query(rv)
    assert np.median(d) < 1.0
    assert np.percentile(d, 90) < 2.5


def test_arc_heights_within_one_pixel(case):
    mesh, res = case
    lab = _true_to_label(mesh, res)
    label_to_true = dict(zip(lab.tolist(), mesh.bubble_ids().tolist(), strict=True))
    face_true = np.array([label_to_true.get(int(b), -1) for b in res.bubble_label])

    def table(m, face_map):
        hb = m.he_bubble.reshape(-1, 2)
        out = {}
        for f in m.film_ids():
            a, b = (face_map(x) for x in hb[f])
            if a >= 0 and b >= 0:
                out[(min(a, b), max(a, b))] = m.height[f] if a < b else -m.height[f]
        return out

    nb, nr = mesh.n_bubble_slots, res.mesh.n_bubble_slots
    truth = table(mesh, lambda x: int(x) if x < nb else -1)
    got = table(res.mesh, lambda x: int(face_true[x]) if x < nr else -1)
    common = sorted(set(truth) & set(got))
    assert len(common) >= 0.95 * len(truth)
    err = np.abs(np.array([got[k] - truth[k] for k in common]))
    assert np.median(err) < 0.5
    assert np.mean(err < 1.0) >= 0.9
