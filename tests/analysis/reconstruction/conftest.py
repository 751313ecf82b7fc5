"""Scores of a reconstruction against the mesh its synthetic frame was drawn from (the truth).

Shared by the synthetic-photograph tests: which true bubbles are found once, how far the
reconstructed vertices lie from the true three-fold vertices, and how well the fitted arc
heights match the true ones on the films both meshes put between the same two bubbles.
"""

from dataclasses import dataclass

import numpy as np
import pytest
from scipy.spatial import cKDTree


@dataclass
class Scores:
    """How a reconstruction compares with its truth mesh (pixel units)."""

    found: int  # true bubbles whose centroid lies in a mesh bubble that no other true centroid lies in
    vertex_error: np.ndarray  # px, from every reconstructed vertex to the nearest true vertex of its kind
    height_error: np.ndarray  # px, |fitted - true| arc height of the matched films
    height_true: np.ndarray  # px, |true| arc height of the matched films
    matched: float  # share of the true films between two true bubbles found between the same two
    rim: np.ndarray  # per reconstructed vertex (as vertex_error): on a film to the mesh's outside


def score(mesh, res):
    """The :class:`Scores` of ``res`` (a ``FrameResult``) against the true ``mesh``."""
    c = mesh.bubble_centroids()[mesh.bubble_ids()]
    lab = res.segmentation.labels[np.round(c[:, 1]).astype(int), np.round(c[:, 0]).astype(int)]
    uniq, counts = np.unique(lab[np.isin(lab, res.bubble_label)], return_counts=True)
    found = int(np.isin(lab, uniq[counts == 1]).sum())
    # a three-fold vertex against the true three-fold ones; a two-fold corner (the reconstruction's on its
    # outside, where a film along it is no single arc) against every true vertex, the box's corners included:
    # scored against the three-fold ones only, a box corner found within a pixel read 8-18 px off
    tid, rid = mesh.vertex_ids(), res.mesh.vertex_ids()
    three = mesh.vertex_degrees()[tid] == 3
    rv, corner = res.mesh.xy[rid], res.mesh.vertex_degrees()[rid] == 2
    verr = cKDTree(mesh.xy[tid][three]).query(rv)[0]
    verr[corner] = cKDTree(mesh.xy[tid]).query(rv[corner])[0]
    hb = res.mesh.he_bubble.reshape(-1, 2)
    fid = res.mesh.film_ids()
    outer = res.mesh.film_ends()[fid][res.mesh.exterior[hb[fid]].any(axis=1)]
    rim = np.isin(rid, outer)
    label_to_true = dict(zip(lab.tolist(), mesh.bubble_ids().tolist(), strict=True))
    face_true = np.array([label_to_true.get(int(b), -1) for b in res.bubble_label])

    def table(m, face_map):
        hb = m.he_bubble.reshape(-1, 2)
        out = {}
        for f in m.film_ids():
            a, b = (face_map(int(x)) for x in hb[f])
            if a >= 0 and b >= 0:
                out[(min(a, b), max(a, b))] = m.height[f] if a < b else -m.height[f]
        return out

    truth = table(mesh, lambda x: x if x < mesh.n_bubble_slots and not mesh.exterior[x] else -1)
    got = table(res.mesh, lambda x: int(face_true[x]) if x < res.mesh.n_bubble_slots else -1)
    common = sorted(set(truth) & set(got))
    herr = np.abs(np.array([got[k] - truth[k] for k in common]))
    htrue = np.abs(np.array([truth[k] for k in common]))
    return Scores(found, verr, herr, htrue, len(common) / len(truth), rim)


@pytest.fixture(scope="session")
def synthetic_scores():
    """The function :func:`score` (tests import nothing from this file directly)."""
    return score


def _half_depth_truth(width: float, blur: float) -> float:
    """Full width at half depth (px) of the rendered profile of a ``width`` px film blurred by ``blur`` px."""
    x = np.arange(-40.0, 40.0, 0.005)
    cover = np.clip(width / 2.0 + 0.5 - np.abs(x), 0.0, 1.0)
    t = np.arange(-8.0 * blur, 8.0 * blur, 0.005)
    k = np.exp(-0.5 * (t / blur) ** 2)
    p = np.convolve(cover, k / k.sum(), mode="same")
    inside = x[p >= 0.5 * p.max()]
    return float(inside[-1] - inside[0])


@pytest.fixture(scope="session")
def half_depth_truth():
    """The construction's own film width (px) at half depth: ``half_depth_truth(width, blur)``, from the profile
    :func:`analysis.reconstruction.synth.render_foam` draws (cover of a ``width`` px film, Gaussian blur)."""
    return _half_depth_truth
