"""Four-fold (and higher) junctions of the film network split into three-fold vertices.

The mesh has three-fold vertices only. A branch point where ``k >= 4`` films meet (a T1 in
progress, or two vertices closer than the film width) is split ``k - 3`` times: its films are
sorted by their direction at the vertex (the mean of their pixels within 6 px), the two
closest opposite bubbles (centroid distance) get a new zero-length film between them, and the
two films on that side move to a new vertex half a pixel away, towards them. Every pair of
non-neighbouring bubbles around the original junction is *uncertain*: one of the pairs got the
new film, another may be the true one.

One numba pass over all junctions: 0.002 CPU s for the ~490 four-fold junctions of the 2048^2
bench frame, where the same steps in Python (per-vertex sets and lists of a few films) took
0.05-0.10 s.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.vertexfit import _csr


@njit(cache=True)
def _near_angle(pix: np.ndarray, idx: np.ndarray, x: float, y: float) -> float:  # pragma: no cover - numba
    """Direction (rad) from ``(x, y)`` to the mean of the pixels ``pix[idx]`` within 6 px of it (or within
    1 px of the nearest one's distance, if farther)."""
    n = idx.size
    d = np.empty(n)
    dmin = np.inf
    for i in range(n):
        d[i] = np.hypot(pix[idx[i], 0] - x, pix[idx[i], 1] - y)
        dmin = min(dmin, d[i])
    lim = max(6.0, dmin + 1.0)
    sx = 0.0
    sy = 0.0
    for i in range(n):
        if d[i] <= lim:
            sx += pix[idx[i], 0] - x
            sy += pix[idx[i], 1] - y
    return np.arctan2(sy, sx)


@njit(cache=True)
def _common(p: np.ndarray, q: np.ndarray) -> tuple[int, int]:  # pragma: no cover - numba
    """How many distinct regions the pairs ``p`` and ``q`` share, and one of them."""
    n, v = 0, 0
    for a in range(2):
        if a == 1 and p[1] == p[0]:
            break
        for b in range(2):
            if b == 1 and q[1] == q[0]:
                break
            if p[a] == q[b]:
                n += 1
                v = p[a]
    return n, v


@njit(cache=True)
def _split(xy0, ends0, pairs0, fold, pix, owner, cen, has_cen):  # pragma: no cover - numba
    """The splitting of :func:`split_junctions` (see there); ``cen`` (n, 2) centroids if ``has_cen``.

    Returns ``xy, ends, pairs, parents, uncertain (m, 2), relabel, vlab (r, w), vlen``: the vertices whose
    regions changed (``relabel``, the split ones then the new ones), their sorted regions ``vlab[i, :vlen[i]]``.
    """
    nj = xy0.shape[0]
    n_old = ends0.shape[0]
    extra = 0
    n_many = 0
    for j in range(nj):
        if fold[j] >= 4:
            extra += fold[j] - 3
            n_many += 1
    xy = np.zeros((nj + extra, 2))
    xy[:nj] = xy0
    ends = np.zeros((n_old + extra, 2), np.int64)
    ends[:n_old] = ends0
    pairs = np.empty((n_old + extra, 2), np.int64)
    pairs[:n_old] = pairs0
    order, pstart = _csr(owner, n_old)
    # the films at each junction, ascending and once each (a loop film has both ends there)
    cnt = np.zeros(nj + 1, np.int64)
    for f in range(n_old):
        for e in range(2):
            v = ends0[f, e]
            if fold[v] >= 4 and not (e == 1 and ends0[f, 0] == v):
                cnt[v + 1] += 1
    for j in range(nj):
        cnt[j + 1] += cnt[j]
    fill = cnt[:-1].copy()
    incf = np.empty(cnt[nj], np.int64)
    for f in range(n_old):
        for e in range(2):
            v = ends0[f, e]
            if fold[v] >= 4 and not (e == 1 and ends0[f, 0] == v):
                incf[fill[v]] = f
                fill[v] += 1
    width = 3
    n_pairs = 0
    for j in range(nj):
        width = max(width, 2 * (cnt[j + 1] - cnt[j]))
        n_pairs += (cnt[j + 1] - cnt[j]) ** 2
    parents = np.empty(extra, np.int64)
    unc = np.empty((max(1, n_pairs), 2), np.int64)
    n_unc = 0
    relabel = np.empty(n_many + extra, np.int64)
    vlab = np.empty((n_many + extra, width), np.int64)
    vlen = np.zeros(n_many + extra, np.int64)
    n_rel = 0
    new_lab = np.empty((extra, 3), np.int64)
    nxt = nj
    n_ends = n_old
    for j in range(nj):
        if fold[j] < 4:
            continue
        k = cnt[j + 1] - cnt[j]
        inc = incf[cnt[j] : cnt[j + 1]].copy()
        ang = np.empty(k)
        sector = np.empty(k, np.int64)
        while k > 3:
            for i in range(k):
                f = inc[i]
                if f < n_old and pstart[f + 1] > pstart[f]:
                    ang[i] = _near_angle(pix, order[pstart[f] : pstart[f + 1]], xy[j, 0], xy[j, 1])
                else:
                    o = ends[f, 1] if ends[f, 0] == j else ends[f, 0]
                    ang[i] = np.arctan2(xy[o, 1] - xy[j, 1], xy[o, 0] - xy[j, 0])
            srt = np.argsort(ang[:k], kind="mergesort")
            inc[:k] = inc[:k][srt]
            ok = True
            for i in range(k):
                n, v = _common(pairs[inc[i]], pairs[inc[(i + 1) % k]])
                if n != 1:
                    ok = False
                    break
                sector[i] = v
            if not ok:
                break  # inconsistent around the vertex: leave it, its bubbles fail
            if k == fold[j]:  # first split here: every non-neighbouring pair of sectors is uncertain
                for i1 in range(k):
                    for i2 in range(i1 + 2, k):
                        if not (i1 == 0 and i2 == k - 1):
                            unc[n_unc, 0] = min(sector[i1], sector[i2])
                            unc[n_unc, 1] = max(sector[i1], sector[i2])
                            n_unc += 1
            best, best_d = 0, np.inf
            for i in range(k):
                a, b = sector[(i + k - 1) % k], sector[(i + 1) % k]
                d = np.inf
                if has_cen and a >= 0 and b >= 0:
                    d = np.hypot(cen[a, 0] - cen[b, 0], cen[a, 1] - cen[b, 1])
                if d < best_d or (best_d == np.inf and i == 0):
                    best, best_d = i, d
            fi, fj = inc[best], inc[(best + 1) % k]
            w = nxt
            mx, my = 0.0, 0.0
            for f in (fi, fj):
                o = ends[f, 1] if ends[f, 0] == j else ends[f, 0]
                vx, vy = xy[o, 0] - xy[j, 0], xy[o, 1] - xy[j, 1]
                s = max(np.hypot(vx, vy), 1e-9)
                mx += vx / s
                my += vy / s
            s = max(np.hypot(mx, my), 1e-9)
            mx, my = mx / s, my / s
            xy[w, 0], xy[w, 1] = xy[j, 0] + 0.5 * mx, xy[j, 1] + 0.5 * my
            xy[j, 0], xy[j, 1] = xy[j, 0] - 0.5 * mx, xy[j, 1] - 0.5 * my
            nxt += 1
            for f in (fi, fj):
                for e in range(2):
                    if ends[f, e] == j:
                        ends[f, e] = w
            a, b = sector[(best + k - 1) % k], sector[(best + 1) % k]
            pairs[n_ends, 0], pairs[n_ends, 1] = min(a, b), max(a, b)
            ends[n_ends, 0], ends[n_ends, 1] = w, j
            n_ends += 1
            new_lab[w - nj, 0], new_lab[w - nj, 1], new_lab[w - nj, 2] = a, sector[best], b
            parents[w - nj] = j
            m = 0
            for i in range(k):
                if inc[i] != fi and inc[i] != fj:
                    inc[m] = inc[i]
                    m += 1
            inc[m] = n_ends - 1
            k = m + 1
        # the regions at the junction now: those of its remaining films
        buf = np.unique(pairs[inc[:k]].ravel())
        relabel[n_rel] = j
        vlab[n_rel, : buf.size] = buf
        vlen[n_rel] = buf.size
        n_rel += 1
    for w in range(nj, nxt):
        buf = np.unique(new_lab[w - nj])
        relabel[n_rel] = w
        vlab[n_rel, : buf.size] = buf
        vlen[n_rel] = buf.size
        n_rel += 1
    return (
        xy[:nxt], ends[:n_ends], pairs[:n_ends], parents[: nxt - nj], unc[:n_unc],
        relabel[:n_rel], vlab[:n_rel], vlen[:n_rel],
    )  # fmt: skip


def split_junctions(
    jxy: np.ndarray,
    ends: np.ndarray,
    film_pair: np.ndarray,
    fold: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    centroid: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, set[tuple[int, int]], dict[int, list[int]]]:
    """Split every vertex of four or more films into three-fold vertices (see the module docstring).

    Parameters
    ----------
    jxy : (nv, 2) float
        Vertex positions (px, x = column, y = row).
    ends : (nf, 2) int
        The two vertices of each film.
    film_pair : (nf, 2) int
        The two regions each film separates (sorted; -1 the outside).
    fold : (nv,) int
        Film ends at each vertex.
    pix : (n, 2) float, owner : (n,) int
        The films' pixels (px) and the film of each.
    centroid : (nl, 2) float, optional
        Region centroids (px), which choose the pair of bubbles that gets the new film; without them
        the first pairing is used.

    Returns
    -------
    xy, ends, film_pair, parents, uncertain, regions
        The vertices (new ones appended), films (new zero-length ones appended, no pixels), the
        junction each new vertex came from, the uncertain region pairs ``(a, b)``, ``a < b``, and the
        sorted regions at every split or new vertex.
    """
    has = centroid is not None
    cen = np.ascontiguousarray(centroid, dtype=np.float64) if has else np.zeros((1, 2))
    xy, e, fp, parents, unc, relabel, vlab, vlen = _split(
        np.ascontiguousarray(jxy, dtype=np.float64), np.ascontiguousarray(ends, dtype=np.int64),
        np.ascontiguousarray(film_pair, dtype=np.int64), np.ascontiguousarray(fold, dtype=np.int64),
        np.ascontiguousarray(pix, dtype=np.float64), np.ascontiguousarray(owner, dtype=np.int64), cen, has,
    )  # fmt: skip
    uncertain = set(zip(unc[:, 0].tolist(), unc[:, 1].tolist(), strict=True))
    rows = vlab.tolist()
    regions = {j: rows[i][:n] for i, (j, n) in enumerate(zip(relabel.tolist(), vlen.tolist(), strict=True))}
    return xy, e, fp, parents, uncertain, regions
