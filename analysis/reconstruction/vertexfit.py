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
-> 0.30-0.38 px. Step 2 costs 0.06 CPU s on a 2048^2 frame of 5000 bubbles (two Gauss-Newton
steps, ten sweeps each; load 12): the derivatives are exact (six distance evaluations per pixel for
forward differences took 0.10 s with a scipy CSR matrix, a sparse LU solve 0.2-0.5 s per step), the sums
run film by film and the sweeps on 2x2 blocks gathered by vertex. Step 1 is one numba pass (0.02 s,
0.04 s with numpy's bincounts).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Largest move (px) of a vertex from its branch-point centroid; larger moves are refused.
MAX_MOVE = 2.0

#: Largest move (px) of the joint arc fit from the tangent crossing; larger moves are refused.
MAX_ARC_MOVE = 1.5


@njit(cache=True)
def _csr(owner: np.ndarray, nf: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - numba
    """Counting sort of pixel indices by film: ``order[start[f]:start[f+1]]`` are film f's pixels, stable."""
    start = np.zeros(nf + 1, np.int64)
    for i in range(owner.size):
        start[owner[i] + 1] += 1
    for f in range(nf):
        start[f + 1] += start[f]
    fill = start[:-1].copy()
    order = np.empty(owner.size, np.int64)
    for i in range(owner.size):
        f = owner[i]
        order[fill[f]] = i
        fill[f] += 1
    return order, start


@njit(cache=True)
def _tangent_sums(ref, ends, pix, owner, near, far):  # pragma: no cover - numba
    """Per vertex, the sums ``A = sum (I - t t^T)`` and ``b = sum (I - t t^T) c`` over its films' lines (centre
    ``c``, direction ``t``: the principal axis of the film's pixels between ``near`` and ``far`` px of the
    vertex, films with at least three such pixels), for :func:`tangent_crossing`."""
    nv, nf = ref.shape[0], ends.shape[0]
    acc_a = np.zeros((nv, 2, 2))
    acc_b = np.zeros((nv, 2))
    mom = np.zeros((nf, 6))
    box = far * (1.0 + 1e-7)  # a pixel this far along x or y is beyond far (hypot's rounding spared)
    for side in range(2):
        mom[:] = 0.0
        for i in range(pix.shape[0]):
            f = owner[i]
            v = ends[f, side]
            x, y = pix[i, 0], pix[i, 1]
            if abs(x - ref[v, 0]) > box or abs(y - ref[v, 1]) > box:
                continue
            r = np.hypot(x - ref[v, 0], y - ref[v, 1])
            if r >= near and r <= far:
                mom[f, 0] += 1.0
                mom[f, 1] += x
                mom[f, 2] += y
                mom[f, 3] += x * x
                mom[f, 4] += y * y
                mom[f, 5] += x * y
        for f in range(nf):
            nn = mom[f, 0]
            if nn < 3:
                continue
            cx, cy = mom[f, 1] / nn, mom[f, 2] / nn
            cxx, cyy, cxy = mom[f, 3] / nn - cx * cx, mom[f, 4] / nn - cy * cy, mom[f, 5] / nn - cx * cy
            ang = 0.5 * np.arctan2(2 * cxy, cxx - cyy)
            tx, ty = np.cos(ang), np.sin(ang)
            p00, p01, p11 = 1.0 - tx * tx, 0.0 - tx * ty, 1.0 - ty * ty
            v = ends[f, side]
            acc_a[v, 0, 0] += p00
            acc_a[v, 0, 1] += p01
            acc_a[v, 1, 0] += p01
            acc_a[v, 1, 1] += p11
            acc_b[v, 0] += p00 * cx + p01 * cy
            acc_b[v, 1] += p01 * cx + p11 * cy
    return acc_a, acc_b


def tangent_crossing(
    ref: np.ndarray, ends: np.ndarray, pix: np.ndarray, owner: np.ndarray, near: float = 1.5, far: float = 8.0
) -> np.ndarray:
    """Least-squares crossing (px) of the lines of each vertex's films (step 1 of the module docstring).

    ``ref`` (nv, 2) are the branch-point centroids, ``ends`` (nf, 2) the films' vertices,
    ``pix`` (n, 2) the film pixels and ``owner`` (n,) their films. A vertex keeps ``ref``
    where its lines are nearly parallel or the crossing is more than :data:`MAX_MOVE` px away.
    """
    out = ref.copy()
    acc_a, acc_b = _tangent_sums(
        np.ascontiguousarray(ref, dtype=np.float64), np.ascontiguousarray(ends, dtype=np.int64),
        np.ascontiguousarray(pix, dtype=np.float64), np.ascontiguousarray(owner, dtype=np.int64),
        float(near), float(far),
    )  # fmt: skip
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
    :func:`analysis.reconstruction.skeleton.fit_arcs`): the circle's centre lies ``1 / k`` px from the
    chord's midpoint (so ``k`` is the curvature of a flat arc). The formula is exact for the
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
def _normal_blocks(xy, ends, k, pix, order, start, scale, init):  # pragma: no cover - numba
    """Per film, the 5x5 Gauss-Newton normal matrix and gradient of (u_x, u_y, v_x, v_y, k), Cauchy-weighted,
    from the exact derivatives of :func:`_dist`; film ``f``'s pixels are ``pix[order[start[f]:start[f + 1]]]``.

    With the chord's unit tangent ``t``, normal ``n = (t_y, -t_x)``, half length ``a`` and a pixel's chord
    coordinates ``u = (x - m).t``, ``w = (x - m).n`` about the chord's midpoint ``m``:
    ``du/dp = -t/2 - n w/c``, ``du/dq = -t/2 + n w/c``, ``dw/dp = -n/2 + n u/c``, ``dw/dq = -n/2 - n u/c``,
    ``da/dp = -t/2``, ``da/dq = t/2``; the distance is ``N / D`` with ``N = k (u^2 + w^2 - a^2) - 2 w``,
    ``D = sqrt((k u)^2 + (k w - 1)^2) + sqrt(1 + k^2 a^2)``.
    With ``init`` only the curvature entries are used (the curvature of the arc through fixed ends).
    """
    nf = ends.shape[0]
    a = np.zeros((nf, 5, 5))
    g = np.zeros((nf, 5))
    jac = np.empty(5)
    acc = np.empty((5, 5))
    gacc = np.empty(5)
    for f in range(nf):
        e0, e1 = ends[f, 0], ends[f, 1]
        if e0 == e1 or start[f + 1] == start[f]:
            continue
        px, py, qx, qy, kk = xy[e0, 0], xy[e0, 1], xy[e1, 0], xy[e1, 1], k[f]
        dx, dy = qx - px, qy - py
        c = max(np.sqrt(dx * dx + dy * dy), 1e-9)
        tx, ty = dx / c, dy / c
        nx, ny = ty, -tx
        mx, my = 0.5 * (px + qx), 0.5 * (py + qy)
        ha = 0.5 * c
        aa = ha * ha
        s2 = np.sqrt(1.0 + kk * kk * aa)
        is2 = 1.0 / s2
        ic = 1.0 / c
        acc[:] = 0.0
        gacc[:] = 0.0
        for m in range(start[f], start[f + 1]):
            i = order[m]
            rx, ry = pix[i, 0] - mx, pix[i, 1] - my
            u = rx * tx + ry * ty
            w = rx * ty - ry * tx
            kw1 = kk * w - 1.0
            s1 = max(np.sqrt((kk * u) ** 2 + kw1 * kw1), 1e-300)
            is1 = 1.0 / s1
            iden = 1.0 / (s1 + s2)
            uw = u * u + w * w - aa
            r0 = (kk * uw - 2.0 * w) * iden
            jac[4] = (uw - r0 * ((kk * u * u + kw1 * w) * is1 + kk * aa * is2)) * iden
            if init:
                acc[4, 4] += jac[4] * jac[4]
                gacc[4] += jac[4] * r0
                continue
            du = (2.0 * kk * u - r0 * (kk * kk * u * is1)) * iden
            dw = (2.0 * kw1 - r0 * (kk * kw1 * is1)) * iden
            da = (-2.0 * kk * ha - r0 * (kk * kk * ha * is2)) * iden
            wc, uc = w * ic, u * ic
            st, sn = -0.5 * (du + da), dw * (uc - 0.5) - du * wc  # along t and n, for p
            qt, qn = 0.5 * (da - du), du * wc - dw * (uc + 0.5)  # for q
            jac[0], jac[1] = st * tx + sn * nx, st * ty + sn * ny
            jac[2], jac[3] = qt * tx + qn * nx, qt * ty + qn * ny
            wt = 1.0 / (1.0 + (r0 / scale) ** 2)
            for s in range(5):
                ws = wt * jac[s]
                gacc[s] += ws * r0
                for t in range(s, 5):
                    acc[s, t] += ws * jac[t]
        for s in range(5):
            g[f, s] = gacc[s]
            for t in range(s, 5):
                a[f, s, t] = acc[s, t]
                a[f, t, s] = acc[s, t]
    return a, g


@njit(cache=True)
def _vertex_gauss_seidel(ends, schur, rhs, prior, b0, x, sweeps):  # pragma: no cover - numba
    """Symmetric Gauss-Seidel sweeps, in place, on the vertices' system: unknown ``2 v + i`` is coordinate ``i``
    of vertex ``v``; the matrix is the sum of each film's 4x4 block ``schur[f]`` on the unknowns of its two
    ends plus ``prior[v]`` on vertex v's diagonal, the right-hand side ``b0`` minus each film's ``rhs[f]`` on its ends'
    unknowns (symmetric positive definite). Films whose two ends are one vertex take no part. The blocks are
    first gathered by vertex: its 2x2 diagonal block and one 2x2 block per film to the film's other end."""
    nf = ends.shape[0]
    nv = x.size // 2
    cnt = np.zeros(nv + 1, np.int64)
    for f in range(nf):
        if ends[f, 0] != ends[f, 1]:
            cnt[ends[f, 0] + 1] += 1
            cnt[ends[f, 1] + 1] += 1
    start = np.cumsum(cnt)
    fill = start[:-1].copy()
    other = np.empty(start[-1], np.int64)
    off = np.empty((start[-1], 2, 2))
    diag = np.zeros((nv, 2, 2))
    b = b0.copy()
    for v in range(nv):
        diag[v, 0, 0] = prior[v]
        diag[v, 1, 1] = prior[v]
    for f in range(nf):
        if ends[f, 0] == ends[f, 1]:
            continue
        for e in range(2):
            v, o = ends[f, e], ends[f, 1 - e]
            m = fill[v]
            fill[v] += 1
            other[m] = o
            for i in range(2):
                b[2 * v + i] -= rhs[f, 2 * e + i]
                for j in range(2):
                    diag[v, i, j] += schur[f, 2 * e + i, 2 * e + j]
                    off[m, i, j] = schur[f, 2 * e + i, 2 * (1 - e) + j]
    n = x.size
    for it in range(2 * sweeps):
        for rr in range(n):
            r = rr if it % 2 == 0 else n - 1 - rr
            v, i = r >> 1, r & 1
            acc = b[r] - diag[v, i, 1 - i] * x[2 * v + 1 - i]
            for m in range(start[v], start[v + 1]):
                o = other[m]
                acc -= off[m, i, 0] * x[2 * o] + off[m, i, 1] * x[2 * o + 1]
            if diag[v, i, i] > 0:
                x[r] = acc / diag[v, i, i]


def joint_arc_fit(
    vxy: np.ndarray,
    ends: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    iterations: int = 2,
    scale: float = 0.5,
    prior: float | np.ndarray = 0.05,
    sweeps: int = 10,
) -> np.ndarray:
    """Vertices (px) of the joint least-squares fit of all films as arcs (step 2 of the module docstring).

    ``vxy`` (nv, 2) is the start, ``ends`` (nf, 2) the films' vertices, ``pix`` (n, 2) the
    film pixels and ``owner`` (n,) their films. ``scale`` (px) is the Cauchy weight's scale;
    ``prior`` (1/px^2, per unit weight; one for all or (nv,) per vertex) ties each vertex weakly to its
    start, so a vertex that its films do not fix (parallel films) stays put. Each Gauss-Newton step eliminates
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
    tie = np.broadcast_to(np.asarray(prior, dtype=np.float64), (nv,)).copy()
    order, start = _csr(owner, nf)
    a, g = _normal_blocks(xy, ends, k, pix, order, start, scale, True)
    k = np.where(a[:, 4, 4] > 0, -g[:, 4] / np.where(a[:, 4, 4] > 0, a[:, 4, 4], 1.0), 0.0)
    idx = np.column_stack([2 * ends[:, 0], 2 * ends[:, 0] + 1, 2 * ends[:, 1], 2 * ends[:, 1] + 1])
    for _ in range(int(iterations)):
        a, g = _normal_blocks(xy, ends, k, pix, order, start, scale, False)
        akk = a[:, 4, 4] + 1e-9
        avk = a[:, :4, 4]
        schur = a[:, :4, :4] - avk[:, :, None] * avk[:, None, :] / akk[:, None, None]
        rhs = g[:, :4] - avk * (g[:, 4] / akk)[:, None]
        dx = np.zeros(2 * nv)
        _vertex_gauss_seidel(ends, schur, rhs, tie, -(tie[:, None] * (xy - vxy)).ravel(), dx, int(sweeps))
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
