"""Crossing films of a reconstructed mesh, and flattening their arcs until they no longer cross.

Arc fits on short or noisy pixel chains can bulge a film across a neighbouring
film (two films leaving a vertex at a small angle, a sliver bubble), which
``FoamMesh.check(geometry=True)`` rejects. Every film is sampled as the same
polyline the check uses (points equally spaced in arc length); a crossing is a
point shared by two polylines other than a vertex they share. Only pairs of films
on one face (bubble or outside) can be first to cross: a film that crosses any other film
first crosses one bounding a face it borders or one meeting it at a vertex, and
those bound one of its faces too (vertices are at most three-fold), so a mesh with
no crossing among these pairs has none at all. Pairs that provably cannot cross
(disjoint wedges at their shared vertex, disjoint boxes) are skipped before the
polylines are compared segment by segment. Films of crossing pairs get their
heights scaled down (towards the straight chord) until no pair crosses.
"""

from __future__ import annotations

import numpy as np
from numba import njit

import foammesh as fm


@njit(cache=True)
def _sample(xy, ends, h, n):  # pragma: no cover - numba
    """``(nf, n, 2)`` points along each film, as :func:`foammesh.arcs.sample_arc`."""
    nf = ends.shape[0]
    out = np.empty((nf, n, 2))
    for f in range(nf):
        ax, ay = xy[ends[f, 0], 0], xy[ends[f, 0], 1]
        dx, dy = xy[ends[f, 1], 0] - ax, xy[ends[f, 1], 1] - ay
        c = np.sqrt(dx * dx + dy * dy)
        theta = 2.0 * np.arctan2(2.0 * h[f], c) if c > 0 else 0.0
        phi = np.arctan2(dy, dx)
        for i in range(n):
            s = i / (n - 1)
            r = c * s if abs(theta) < 1e-12 else c * np.sin(theta * s) / np.sin(theta)
            ang = phi - theta + theta * s
            out[f, i, 0] = ax + r * np.cos(ang)
            out[f, i, 1] = ay + r * np.sin(ang)
    return out


@njit(cache=True)
def _near_shared(x, y, v0, v1, xy, tol):  # pragma: no cover - numba
    near0 = v0 >= 0 and (x - xy[v0, 0]) ** 2 + (y - xy[v0, 1]) ** 2 <= tol * tol
    return near0 or (v1 >= 0 and (x - xy[v1, 0]) ** 2 + (y - xy[v1, 1]) ** 2 <= tol * tol)


@njit(cache=True)
def _crossing(pts, ends, xy, pairs, tol):  # pragma: no cover - numba
    """For each candidate pair ``(i, j)`` of film rows: do their polylines meet away from a shared vertex?"""
    n = pts.shape[1]
    out = np.zeros(pairs.shape[0], np.bool_)
    for k in range(pairs.shape[0]):
        i, j = pairs[k, 0], pairs[k, 1]
        lo_i = np.empty(2)
        hi_i = np.empty(2)
        lo_j = np.empty(2)
        hi_j = np.empty(2)
        for d in range(2):
            lo_i[d], hi_i[d] = pts[i, :, d].min(), pts[i, :, d].max()
            lo_j[d], hi_j[d] = pts[j, :, d].min(), pts[j, :, d].max()
        if lo_i[0] > hi_j[0] + tol or lo_j[0] > hi_i[0] + tol or lo_i[1] > hi_j[1] + tol or lo_j[1] > hi_i[1] + tol:
            continue
        s0 = -1
        s1 = -1
        for a in range(2):
            for b in range(2):
                if ends[i, a] == ends[j, b]:
                    if s0 < 0:
                        s0 = ends[i, a]
                    else:
                        s1 = ends[i, a]
        hit = False
        for a in range(n - 1):
            px, py = pts[i, a, 0], pts[i, a, 1]
            rx, ry = pts[i, a + 1, 0] - px, pts[i, a + 1, 1] - py
            if (
                min(px, px + rx) > hi_j[0] + tol
                or max(px, px + rx) < lo_j[0] - tol
                or min(py, py + ry) > hi_j[1] + tol
                or max(py, py + ry) < lo_j[1] - tol
            ):
                continue
            for b in range(n - 1):
                qx, qy = pts[j, b, 0], pts[j, b, 1]
                sx, sy = pts[j, b + 1, 0] - qx, pts[j, b + 1, 1] - qy
                if (
                    min(qx, qx + sx) > max(px, px + rx) + tol
                    or max(qx, qx + sx) < min(px, px + rx) - tol
                    or min(qy, qy + sy) > max(py, py + ry) + tol
                    or max(qy, qy + sy) < min(py, py + ry) - tol
                ):
                    continue
                den = rx * sy - ry * sx
                wx, wy = qx - px, qy - py
                if abs(den) > 1e-14 * (rx * rx + ry * ry + sx * sx + sy * sy):
                    t = (wx * sy - wy * sx) / den
                    u = (wx * ry - wy * rx) / den
                    inside = -1e-12 <= t <= 1 + 1e-12 and -1e-12 <= u <= 1 + 1e-12
                    if inside and not _near_shared(px + t * rx, py + t * ry, s0, s1, xy, tol):
                        hit = True
                        break
                elif abs(wx * ry - wy * rx) <= 1e-12 * (rx * rx + ry * ry + wx * wx + wy * wy):
                    # collinear: overlapping away from a shared vertex is a crossing
                    rr = rx * rx + ry * ry
                    if rr <= 0:
                        continue
                    t0 = (wx * rx + wy * ry) / rr
                    t1 = ((wx + sx) * rx + (wy + sy) * ry) / rr
                    lo, hi = max(min(t0, t1), 0.0), min(max(t0, t1), 1.0)
                    if hi >= lo:
                        mx, my = px + 0.5 * (lo + hi) * rx, py + 0.5 * (lo + hi) * ry
                        if hi - lo > 1e-9 or not _near_shared(mx, my, s0, s1, xy, tol):
                            hit = True
                            break
            if hit:
                break
        out[k] = hit
    return out


@njit(cache=True)
def _wedge(xy, ends, h, f, v):  # pragma: no cover - numba
    """Start angle and (positive) width of the wedge at end ``v`` of film ``f`` that holds the whole arc.

    Seen from an end, the points of a circular arc sweep monotonically from the tangent
    direction to the chord direction, so the arc (and any polyline through its points) lies
    in the wedge between them (the tangent deviates from the chord by the half angle).
    """
    a, b = ends[f, 0], ends[f, 1]
    dx, dy = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
    c = np.sqrt(dx * dx + dy * dy)
    theta = 2.0 * np.arctan2(2.0 * h[f], c) if c > 0 else 0.0
    phi = np.arctan2(dy, dx)
    if v == a:
        lo, hi = phi - theta, phi
    else:
        lo, hi = phi + np.pi, phi + np.pi + theta
    if lo > hi:
        lo, hi = hi, lo
    return lo, hi - lo


@njit(cache=True)
def _may_cross(xy, ends, h, pairs, margin):  # pragma: no cover - numba
    """False for pairs that provably cannot cross: disjoint wedges at their one shared vertex, or disjoint boxes.

    The box of an arc with |height| <= chord / 2 is that of its chord swept by the height (the circular
    segment lies in that rectangle); taller arcs and films sharing both ends are always tested.
    """
    out = np.ones(pairs.shape[0], np.bool_)
    two_pi = 2.0 * np.pi
    for k in range(pairs.shape[0]):
        i, j = pairs[k, 0], pairs[k, 1]
        shared = -1
        n_shared = 0
        for a in range(2):
            for b in range(2):
                if ends[i, a] == ends[j, b]:
                    shared = ends[i, a]
                    n_shared += 1
        if n_shared == 2:
            continue
        if n_shared == 1:
            si, wi = _wedge(xy, ends, h, i, shared)
            sj, wj = _wedge(xy, ends, h, j, shared)
            if wi < np.pi - margin and wj < np.pi - margin:
                d = (sj - si) % two_pi
                if d > wi + margin and d + wj < two_pi - margin:
                    out[k] = False
            continue
        lo = np.empty((2, 2))
        hi = np.empty((2, 2))
        tall = False
        for m in range(2):
            f = i if m == 0 else j
            a, b = ends[f, 0], ends[f, 1]
            dx, dy = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
            c = np.sqrt(dx * dx + dy * dy)
            if c <= 0 or abs(h[f]) > 0.5 * c:
                tall = True
                break
            ox, oy = h[f] * dy / c, -h[f] * dx / c  # the bulge: height times the unit normal to the right
            for d in range(2):
                o = ox if d == 0 else oy
                va, vb = xy[a, d], xy[b, d]
                lo[m, d] = min(va, vb, va + o, vb + o)
                hi[m, d] = max(va, vb, va + o, vb + o)
        if tall:
            continue
        apart_x = lo[0, 0] > hi[1, 0] + margin or lo[1, 0] > hi[0, 0] + margin
        apart_y = lo[0, 1] > hi[1, 1] + margin or lo[1, 1] > hi[0, 1] + margin
        if apart_x or apart_y:
            out[k] = False
    return out


def candidate_pairs(mesh: fm.FoamMesh) -> np.ndarray:
    """Pairs ``(f, g)`` (f < g) of live films that border one face, as an ``(k, 2)`` int array."""
    fids = mesh.film_ids()
    face = np.concatenate([mesh.he_bubble[2 * fids], mesh.he_bubble[2 * fids + 1]])
    film = np.concatenate([fids, fids])
    order = np.lexsort((film, face))
    face, film = face[order], film[order]
    # within each run of one face, pair every film with the films after it
    first = np.r_[0, np.flatnonzero(face[1:] != face[:-1]) + 1]
    size = np.diff(np.r_[first, face.size])
    end = np.repeat(first + size, size)
    pos = np.arange(face.size)
    cnt = end - pos - 1
    left = np.repeat(pos, cnt)
    right = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt) + np.repeat(pos + 1, cnt)
    pairs = np.column_stack([film[left], film[right]]).astype(np.int64)
    return pairs[pairs[:, 0] != pairs[:, 1]]  # two films on two common faces appear twice: harmless


def crossing_films(mesh: fm.FoamMesh, pairs: np.ndarray | None = None, points_per_film: int = 24) -> np.ndarray:
    """The pairs of films (ids) of ``mesh`` that cross, as an ``(k, 2)`` int array (see the module docstring)."""
    if pairs is None:
        pairs = candidate_pairs(mesh)
    if pairs.size == 0:
        return pairs.reshape(0, 2)
    ends = mesh.he_origin.reshape(-1, 2)
    pairs = pairs[_may_cross(mesh.xy, ends, mesh.height, pairs.astype(np.int64), 1e-9)]
    if pairs.size == 0:
        return pairs.reshape(0, 2)
    films, rows = np.unique(pairs, return_inverse=True)
    pts = _sample(mesh.xy, ends[films], mesh.height[films], points_per_film)
    v = mesh.vertex_ids()
    scale = max(float(np.ptp(mesh.xy[v], axis=0).max()), 1e-300) if v.size else 1.0
    hit = _crossing(pts, ends[films], mesh.xy, rows.reshape(-1, 2).astype(np.int64), 1e-9 * scale)
    return pairs[hit]


def untangle(mesh: fm.FoamMesh, *, factor: float = 0.5, rounds: int = 12) -> dict[str, int]:
    """Flatten crossing films of ``mesh`` in place until none cross; returns counts for reports.

    Each round scales the heights (px) of the films of every crossing pair by ``factor``;
    after ``rounds`` rounds, films still crossing are made straight (height 0). Returns
    ``n_flattened`` (films whose height was reduced) and ``n_still_crossing`` (pairs that
    cross even as straight chords: vertex positions, not arcs, are then at fault).
    """
    pairs = candidate_pairs(mesh)
    touched: set[int] = set()
    bad = crossing_films(mesh, pairs)
    for k in range(rounds + 1):
        if bad.size == 0:
            break
        films = np.unique(bad)
        touched.update(films.tolist())
        mesh.height[films] = 0.0 if k == rounds else mesh.height[films] * factor
        near = np.isin(pairs, films).any(axis=1)
        bad = crossing_films(mesh, pairs[near])
    return {"n_flattened": len(touched), "n_still_crossing": int(bad.shape[0])}
