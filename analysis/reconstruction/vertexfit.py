"""Vertex positions of a film network from its films' pixels: tangent crossings, then one joint arc fit.

Coordinates are pixels, x = column, y = row. A branch point of the one-pixel skeleton
lies about a pixel from the junction it stands for; :func:`refine_vertices` moves it.

1. The crossing of the films' lines (each film's pixels between ``near`` and ``far`` px of
   the vertex, by their principal direction). On a curved film such a line is a secant,
   not the tangent at the vertex.
2. The joint fit: every film is a circular arc through its two (free) vertices with a free
   curvature, and all vertices and curvatures together minimise the sum of squared
   distances of the films' pixels to their arcs (Gauss-Newton with a Cauchy weight of
   scale 0.5 px, so pixels that are no part of one arc count little; each step is one
   sparse linear solve). A vertex is thereby held by the whole of every film meeting at it,
   not by a few pixels near it.

Measured on rendered foams of 120 bubbles of 34 px with films bulging by Laplace's law
for an imposed pressure field (median arc height 0.93 px on 17 px chords, films 2, 3, 5 px
wide, 3 px rotated by 30 degrees): median vertex error 0.73, 0.73, 0.83, 0.69 px with
step 1 alone (0.40 px for the same foam with straight films), 0.44, 0.47, 0.55, 0.46 px
with step 2; on foams relaxed at fixed areas (``tests/data/relaxed_foams``) 0.39-0.46 px
-> 0.30-0.38 px. Step 2 costs about 0.17 CPU s on a 2048^2 frame of 5000 bubbles (two
Gauss-Newton steps, ten sweeps each; a sparse LU solve took 0.2-0.5 s per step there).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.sparse import coo_matrix, diags

#: Largest move (px) of a vertex from its branch-point centroid; larger moves are refused.
MAX_MOVE = 2.0

#: Largest move (px) of the joint arc fit from the tangent crossing; larger moves are refused.
MAX_ARC_MOVE = 1.5


def tangent_crossing(
    ref: np.ndarray, ends: np.ndarray, pix: np.ndarray, owner: np.ndarray, near: float = 1.5, far: float = 8.0
) -> np.ndarray:
    """Least-squares crossing (px) of the lines of each vertex's films (step 1 of the module docstring).

    ``ref`` (nv, 2) are the branch-point centroids, ``ends`` (nf, 2) the films' vertices,
    ``pix`` (n, 2) the film pixels and ``owner`` (n,) their films. A vertex keeps ``ref``
    where its lines are nearly parallel or the crossing is more than :data:`MAX_MOVE` px away.
    """
    nv = ref.shape[0]
    out = ref.copy()
    acc_a = np.zeros((nv, 2, 2))
    acc_b = np.zeros((nv, 2))
    nf = ends.shape[0]
    for side in (0, 1):
        d = pix - ref[ends[owner, side]]
        r = np.hypot(d[:, 0], d[:, 1])
        sel = (r >= near) & (r <= far)
        pts = pix[sel]
        key = owner[sel] * 2 + side
        n = np.bincount(key, minlength=2 * nf).astype(float)
        mx = np.bincount(key, weights=pts[:, 0], minlength=2 * nf)
        my = np.bincount(key, weights=pts[:, 1], minlength=2 * nf)
        sxx = np.bincount(key, weights=pts[:, 0] ** 2, minlength=2 * nf)
        syy = np.bincount(key, weights=pts[:, 1] ** 2, minlength=2 * nf)
        sxy = np.bincount(key, weights=pts[:, 0] * pts[:, 1], minlength=2 * nf)
        g = np.flatnonzero(n >= 3)
        g = g[g % 2 == side]
        nn = n[g]
        cx, cy = mx[g] / nn, my[g] / nn
        cxx, cyy, cxy = sxx[g] / nn - cx * cx, syy[g] / nn - cy * cy, sxy[g] / nn - cx * cy
        ang = 0.5 * np.arctan2(2 * cxy, cxx - cyy)
        t = np.column_stack([np.cos(ang), np.sin(ang)])
        proj = np.eye(2)[None] - t[:, :, None] * t[:, None, :]
        vv = ends[g // 2, side]
        np.add.at(acc_a, vv, proj)
        np.add.at(acc_b, vv, np.einsum("kij,kj->ki", proj, np.column_stack([cx, cy])))
    det = acc_a[:, 0, 0] * acc_a[:, 1, 1] - acc_a[:, 0, 1] * acc_a[:, 1, 0]
    ok = det > 0.3
    sol = np.linalg.solve(acc_a[ok] + 1e-12 * np.eye(2)[None], acc_b[ok][:, :, None])[:, :, 0]
    move = np.hypot(*(sol - ref[ok]).T)
    idx = np.flatnonzero(ok)[move <= MAX_MOVE]
    out[idx] = sol[move <= MAX_MOVE]
    return out


@njit(cache=True)
def _dist(px, py, qx, qy, k, x, y):  # pragma: no cover - numba
    """Signed distance of (x, y) from the circle through p -> q of curvature k (see :func:`arc_distance`)."""
    dx, dy = qx - px, qy - py
    c = max(np.sqrt(dx * dx + dy * dy), 1e-9)
    tx, ty = dx / c, dy / c
    rx, ry = x - 0.5 * (px + qx), y - 0.5 * (py + qy)
    u = rx * tx + ry * ty
    w = rx * ty - ry * tx
    aa = 0.25 * c * c
    den = np.sqrt((k * u) ** 2 + (k * w - 1.0) ** 2) + np.sqrt(1.0 + k * k * aa)
    return (k * (u * u + w * w - aa) - 2.0 * w) / den


def arc_distance(p: np.ndarray, q: np.ndarray, k: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Signed distance (px) of points ``x`` from the circles through ``p -> q`` of signed curvature ``k``.

    All arrays are per point: ``p, q, x`` (n, 2), ``k`` (n,) in 1/px, positive when the arc
    bulges to the left of ``p -> q`` in (x, y) (the convention of the curvature inside
    :func:`analysis.reconstruction.skeleton.fit_arcs`). The formula is exact for the
    circle and stays finite through ``k = 0`` (the chord's line).
    """
    out = np.empty(x.shape[0])
    _dist_all(p, q, np.asarray(k, dtype=np.float64), x, out)
    return out


@njit(cache=True)
def _dist_all(p, q, k, x, out):  # pragma: no cover - numba
    for i in range(x.shape[0]):
        out[i] = _dist(p[i, 0], p[i, 1], q[i, 0], q[i, 1], k[i], x[i, 0], x[i, 1])


@njit(cache=True)
def _normal_blocks(xy, ends, k, pix, owner, scale, init):  # pragma: no cover - numba
    """Per film, the 5x5 Gauss-Newton normal matrix and gradient of (u_x, u_y, v_x, v_y, k), Cauchy-weighted.

    With ``init`` only the curvature entries are used (the curvature of the arc through fixed ends).
    """
    nf = ends.shape[0]
    a = np.zeros((nf, 5, 5))
    g = np.zeros((nf, 5))
    jac = np.empty(5)
    eps = 1e-4
    for i in range(pix.shape[0]):
        f = owner[i]
        u, v = ends[f, 0], ends[f, 1]
        if u == v:
            continue
        px, py, qx, qy, kk = xy[u, 0], xy[u, 1], xy[v, 0], xy[v, 1], k[f]
        x, y = pix[i, 0], pix[i, 1]
        r0 = _dist(px, py, qx, qy, kk, x, y)
        jac[4] = (_dist(px, py, qx, qy, kk + eps, x, y) - r0) / eps
        if init:
            a[f, 4, 4] += jac[4] * jac[4]
            g[f, 4] += jac[4] * r0
            continue
        jac[0] = (_dist(px + eps, py, qx, qy, kk, x, y) - r0) / eps
        jac[1] = (_dist(px, py + eps, qx, qy, kk, x, y) - r0) / eps
        jac[2] = (_dist(px, py, qx + eps, qy, kk, x, y) - r0) / eps
        jac[3] = (_dist(px, py, qx, qy + eps, kk, x, y) - r0) / eps
        w = 1.0 / (1.0 + (r0 / scale) ** 2)
        for s in range(5):
            g[f, s] += w * jac[s] * r0
            for t in range(5):
                a[f, s, t] += w * jac[s] * jac[t]
    return a, g


@njit(cache=True)
def _gauss_seidel(indptr, indices, data, b, x, sweeps):  # pragma: no cover - numba
    """Symmetric Gauss-Seidel sweeps on the CSR system ``A x = b``, in place (A symmetric positive definite)."""
    n = b.size
    for it in range(2 * sweeps):
        for rr in range(n):
            r = rr if it % 2 == 0 else n - 1 - rr
            acc = b[r]
            diag = 0.0
            for j in range(indptr[r], indptr[r + 1]):
                c = indices[j]
                if c == r:
                    diag += data[j]
                else:
                    acc -= data[j] * x[c]
            if diag > 0:
                x[r] = acc / diag


def joint_arc_fit(
    vxy: np.ndarray,
    ends: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    iterations: int = 2,
    scale: float = 0.5,
    prior: float = 0.05,
    sweeps: int = 10,
) -> np.ndarray:
    """Vertices (px) of the joint least-squares fit of all films as arcs (step 2 of the module docstring).

    ``vxy`` (nv, 2) is the start, ``ends`` (nf, 2) the films' vertices, ``pix`` (n, 2) the
    film pixels and ``owner`` (n,) their films. ``scale`` (px) is the Cauchy weight's scale;
    ``prior`` (1/px^2, per unit weight) ties each vertex weakly to its start, so a vertex
    that its films do not fix (parallel films) stays put. Each Gauss-Newton step eliminates
    the films' curvatures (each enters its own film's pixels only) and solves the sparse
    symmetric system of the vertices by ``sweeps`` symmetric Gauss-Seidel sweeps. Films
    whose two ends are one vertex take no part.
    Returns the new positions (nv, 2).
    """
    nv, nf = vxy.shape[0], ends.shape[0]
    ends = np.ascontiguousarray(ends, dtype=np.int64)
    pix = np.ascontiguousarray(pix, dtype=np.float64)
    owner = np.ascontiguousarray(owner, dtype=np.int64)
    xy = np.ascontiguousarray(vxy, dtype=np.float64).copy()
    k = np.zeros(nf)
    a, g = _normal_blocks(xy, ends, k, pix, owner, scale, True)
    k = np.where(a[:, 4, 4] > 0, -g[:, 4] / np.where(a[:, 4, 4] > 0, a[:, 4, 4], 1.0), 0.0)
    idx = np.column_stack([2 * ends[:, 0], 2 * ends[:, 0] + 1, 2 * ends[:, 1], 2 * ends[:, 1] + 1])
    rows = np.repeat(idx, 4, axis=1).ravel()
    cols = np.tile(idx, (1, 4)).ravel()
    for _ in range(int(iterations)):
        a, g = _normal_blocks(xy, ends, k, pix, owner, scale, False)
        akk = a[:, 4, 4] + 1e-9
        avk = a[:, :4, 4]
        schur = a[:, :4, :4] - avk[:, :, None] * avk[:, None, :] / akk[:, None, None]
        rhs = g[:, :4] - avk * (g[:, 4] / akk)[:, None]
        m = coo_matrix((schur.ravel(), (rows, cols)), shape=(2 * nv, 2 * nv)).tocsr() + diags(np.full(2 * nv, prior))
        b = -np.bincount(idx.ravel(), weights=rhs.ravel(), minlength=2 * nv) - prior * (xy - vxy).ravel()
        dx = np.zeros(2 * nv)
        _gauss_seidel(m.indptr, m.indices, m.data, b, dx, sweeps)
        dv = dx[idx]
        k += -(g[:, 4] + (avk * dv).sum(axis=1)) / akk
        xy += dx.reshape(nv, 2)
    return xy


def refine_vertices(
    vxy: np.ndarray, ends: np.ndarray, pix: np.ndarray, owner: np.ndarray, near: float = 1.5, far: float = 8.0
) -> np.ndarray:
    """Vertex positions (px) of the film network: tangent crossings, then the joint arc fit.

    ``vxy`` (nv, 2) are the branch-point centroids, ``ends`` (nf, 2) the films' vertices,
    ``pix`` (n, 2) the film pixels and ``owner`` (n,) their films. A vertex the joint fit
    moves more than :data:`MAX_MOVE` px from its centroid, or more than :data:`MAX_ARC_MOVE` px
    from its tangent crossing (films that are no arcs: a drawn tissue skeleton), keeps its
    tangent crossing.
    """
    start = tangent_crossing(vxy, ends, pix, owner, near, far)
    if owner.size == 0:
        return start
    out = joint_arc_fit(start, ends, pix, owner)
    bad = ~np.isfinite(out).all(axis=1) | (np.hypot(*(out - vxy).T) > MAX_MOVE)
    bad |= np.hypot(*(out - start).T) > MAX_ARC_MOVE
    out[bad] = start[bad]
    return out
