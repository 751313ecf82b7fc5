"""Which films cross: an exact test of circular arcs, face by face, fast enough for every Newton step.

A film is the circular arc from its first vertex to its second with signed
sagitta ``height`` (positive bulges to the right, :mod:`foammesh.arcs`). The chord's
line cuts the arc's circle at the two ends only, so the arc is exactly the set of
the circle's points on the bulge's side of the chord: minor and major arcs alike.
Two films cross when their circles (or lines, for a straight film) meet at a point
that lies on both arcs and is not a vertex the two films share.

Only films of one face (a bubble or the outside) are compared. That is enough
for a motion that starts from a valid foam: when two films first touch, the thin
region between them next to the contact is one face, and both films bound it.
:func:`foammesh.check.check_geometry` (every pair: films of one vertex by
:func:`crossings_at_vertices`, the others by shapely on sampled arcs) remains
the exhaustive test; this one serves the solvers, which must reject a
trial step that would tangle the foam (about 2 ms per 10^4 bubbles).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit

if TYPE_CHECKING:
    from .mesh import FoamMesh

_STRAIGHT = 1e-6  # |height| / chord below which a film is its chord (off by at most 1e-6 chord)


@njit(cache=True)
def _film_geometry(xy, he_origin, height, f):
    """Film ``f`` as 16 floats: its vertex ids, ends, circle (centre, radius), bulge normal,
    1.0 if straight, and a bounding box ``(x0, x1, y0, y1)``."""
    a = he_origin[2 * f]
    b = he_origin[2 * f + 1]
    ax, ay, bx, by = xy[a, 0], xy[a, 1], xy[b, 0], xy[b, 1]
    dx, dy = bx - ax, by - ay
    c = np.hypot(dx, dy)
    h = height[f]
    nx, ny = (dy / c, -dx / c) if c > 0 else (0.0, 0.0)  # right of a -> b
    straight = c == 0.0 or abs(h) <= _STRAIGHT * c
    if straight:
        return (float(a), float(b), ax, ay, bx, by, 0.0, 0.0, 0.0, nx, ny, 1.0,
                min(ax, bx), max(ax, bx), min(ay, by), max(ay, by))  # fmt: skip
    r = (0.25 * c * c + h * h) / (2.0 * abs(h))
    s = 1.0 if h > 0 else -1.0
    mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
    cx, cy = mx + nx * s * (abs(h) - r), my + ny * s * (abs(h) - r)
    if abs(h) <= 0.5 * c:  # at most a semicircle: inside the chord-by-sagitta rectangle
        ex, ey = ax + h * nx, ay + h * ny
        fx, fy = bx + h * nx, by + h * ny
        x0, x1 = min(min(ax, bx), min(ex, fx)), max(max(ax, bx), max(ex, fx))
        y0, y1 = min(min(ay, by), min(ey, fy)), max(max(ay, by), max(ey, fy))
    else:
        x0, x1, y0, y1 = cx - r, cx + r, cy - r, cy + r
    return (float(a), float(b), ax, ay, bx, by, cx, cy, r, s * nx, s * ny, 0.0, x0, x1, y0, y1)


@njit(cache=True)
def _on(g, qx, qy, tol):
    """Whether ``q`` (a point of ``g``'s line or circle) lies on the film ``g``."""
    ax, ay, bx, by = g[2], g[3], g[4], g[5]
    if g[11]:
        dx, dy = bx - ax, by - ay
        t = ((qx - ax) * dx + (qy - ay) * dy) / max(dx * dx + dy * dy, 1e-300)
        return -tol <= t <= 1.0 + tol
    mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
    return (qx - mx) * g[9] + (qy - my) * g[10] >= -tol * (abs(bx - ax) + abs(by - ay))


@njit(cache=True)
def _meet(g, k, qx, qy, near):
    """A point of both supports counts if it is on both films and is not a vertex they share."""
    tol = 1e-12
    if not (_on(g, qx, qy, tol) and _on(k, qx, qy, tol)):
        return False
    for v, vx, vy in ((g[0], g[2], g[3]), (g[1], g[4], g[5])):
        if (v == k[0] or v == k[1]) and abs(qx - vx) <= near and abs(qy - vy) <= near:
            return False
    return True


@njit(cache=True)
def _midpoint(g):
    if g[11]:
        return 0.5 * (g[2] + g[4]), 0.5 * (g[3] + g[5])
    return g[6] + g[8] * g[9], g[7] + g[8] * g[10]


@njit(cache=True)
def _overlap(g, k):
    """Two films on one line or circle share a stretch: an end or the midpoint of one strictly inside the other."""
    for a, b in ((g, k), (k, g)):
        mx, my = _midpoint(b)
        for qx, qy in ((b[2], b[3]), (b[4], b[5]), (mx, my)):
            if _on(a, qx, qy, -1e-9) and _inside_ends(a, qx, qy):
                return True
    return False


@njit(cache=True)
def _inside_ends(a, qx, qy):
    """``q`` is not one of ``a``'s ends."""
    tol = 1e-9 * max(abs(a[4] - a[2]) + abs(a[5] - a[3]), 1e-300)
    for ex, ey in ((a[2], a[3]), (a[4], a[5])):  # noqa: SIM110 - numba compiles loops, not generators
        if abs(qx - ex) <= tol and abs(qy - ey) <= tol:
            return False
    return True


@njit(cache=True)
def _cross_at_vertex(g, k, near):
    """Films sharing one vertex ``v``: their supports meet at ``v`` and at one more point ``q``, found relative
    to ``v`` (no cancellation for nearly straight films, whose circles are huge); they cross if ``q`` is on both."""
    vx, vy = (g[2], g[3]) if g[0] == k[0] or g[0] == k[1] else (g[4], g[5])
    if g[11] and k[11]:  # two segments from v: they cross only if they leave v the same way
        gx, gy = (g[4] - vx, g[5] - vy) if g[2] == vx and g[3] == vy else (g[2] - vx, g[3] - vy)
        kx, ky = (k[4] - vx, k[5] - vy) if k[2] == vx and k[3] == vy else (k[2] - vx, k[3] - vy)
        return abs(gx * ky - gy * kx) <= 1e-12 * np.hypot(gx, gy) * np.hypot(kx, ky) and gx * kx + gy * ky > 0
    if g[11] or k[11]:
        line, circ = (g, k) if g[11] else (k, g)
        ox, oy = (line[4], line[5]) if line[2] == vx and line[3] == vy else (line[2], line[3])
        dx, dy = ox - vx, oy - vy
        ax, ay = circ[6] - vx, circ[7] - vy
        t = 2.0 * (dx * ax + dy * ay) / max(dx * dx + dy * dy, 1e-300)
        qx, qy = vx + t * dx, vy + t * dy
    else:
        ax, ay = g[6] - vx, g[7] - vy
        bx, by = k[6] - vx, k[7] - vy
        ex, ey = bx - ax, by - ay
        e2 = ex * ex + ey * ey
        if e2 == 0.0:
            return _overlap(g, k)  # one circle
        c = ax * by - ay * bx
        qx, qy = vx + 2.0 * c * ey / e2, vy - 2.0 * c * ex / e2
    return _meet(g, k, qx, qy, near)


@njit(cache=True)
def _cross(g, k, near):
    """Whether films ``g`` and ``k`` (from :func:`_film_geometry`) cross."""
    if g[13] < k[12] or k[13] < g[12] or g[15] < k[14] or k[15] < g[14]:
        return False
    n_shared = (g[0] == k[0]) + (g[0] == k[1]) + (g[1] == k[0]) + (g[1] == k[1])
    if n_shared == 2:  # two circles (or lines) through the same two points meet nowhere else
        return False
    if n_shared == 1:
        return _cross_at_vertex(g, k, near)
    if g[11] and k[11]:
        px, py, rx, ry = g[2], g[3], g[4] - g[2], g[5] - g[3]
        qx, qy, sx, sy = k[2], k[3], k[4] - k[2], k[5] - k[3]
        den = rx * sy - ry * sx
        if den == 0.0:
            if abs((qx - px) * ry - (qy - py) * rx) > 1e-12 * (rx * rx + ry * ry + sx * sx + sy * sy):
                return False  # parallel, apart
            return _overlap(g, k)  # on one line: collinear films meeting end to end touch only at the vertex
        t = ((qx - px) * sy - (qy - py) * sx) / den
        return _meet(g, k, px + t * rx, py + t * ry, near)
    if g[11] or k[11]:
        line, circ = (g, k) if g[11] else (k, g)
        px, py = line[2], line[3]
        dx, dy = line[4] - px, line[5] - py
        fx, fy = px - circ[6], py - circ[7]
        qa, qb, qc = dx * dx + dy * dy, 2.0 * (fx * dx + fy * dy), fx * fx + fy * fy - circ[8] ** 2
        disc = qb * qb - 4.0 * qa * qc
        if qa == 0.0 or disc < 0.0:
            return False
        for sg in (-1.0, 1.0):
            t = (-qb + sg * np.sqrt(disc)) / (2.0 * qa)
            if _meet(g, k, px + t * dx, py + t * dy, near):
                return True
        return False
    ux, uy = k[6] - g[6], k[7] - g[7]
    d = np.hypot(ux, uy)
    r1, r2 = g[8], k[8]
    if d == 0.0 or d > r1 + r2 or d < abs(r1 - r2):
        if d <= 1e-12 * max(r1, r2) and abs(r1 - r2) <= 1e-12 * max(r1, r2):
            return _overlap(g, k)
        return False
    along = (d * d + r1 * r1 - r2 * r2) / (2.0 * d)
    off = np.sqrt(max(r1 * r1 - along * along, 0.0))
    bx, by = g[6] + along * ux / d, g[7] + along * uy / d
    for sg in (-1.0, 1.0):  # noqa: SIM110 - numba compiles loops, not generators
        if _meet(g, k, bx - sg * off * uy / d, by + sg * off * ux / d, near):
            return True
    return False


@njit(cache=True)
def first_crossing_in_faces(xy, he_origin, he_next, b_halfedge, height, near):
    """The first pair of films of one face that cross, as ``(f, g)``; ``(-1, -1)`` if none.

    Takes the mesh's flat arrays (positions ``xy`` and ``height`` may be a trial
    state); a meeting of two films within ``near`` of a vertex they share does not count.
    """
    nf = height.shape[0]
    geo = np.zeros((nf, 16))  # _film_geometry's tuple, as floats
    for f in range(nf):
        if he_origin[2 * f] >= 0:
            g = _film_geometry(xy, he_origin, height, f)
            for c in range(16):
                geo[f, c] = g[c]
    films = np.empty(he_origin.shape[0], dtype=np.int64)
    for face in range(b_halfedge.shape[0]):
        h0 = b_halfedge[face]
        if h0 < 0:
            continue
        n = 0
        h = h0
        while True:
            films[n] = h >> 1
            n += 1
            h = he_next[h]
            if h == h0 or n >= films.shape[0]:
                break
        for i in range(n):
            fi = films[i]
            for j in range(i + 1, n):
                fj = films[j]
                # _cross's own first test, before taking the rows: most pairs of a face fail it
                if (
                    geo[fi, 13] < geo[fj, 12]
                    or geo[fj, 13] < geo[fi, 12]
                    or geo[fi, 15] < geo[fj, 14]
                    or geo[fj, 15] < geo[fi, 14]
                ):
                    continue
                if fi != fj and _cross(geo[fi], geo[fj], near):
                    return fi, fj
    return -1, -1


@njit(cache=True)
def crossings_at_vertices(xy, he_origin, he_next, v_halfedge, height, near):
    """Every pair of films that share a vertex and meet again on both arcs, as an ``(n, 2)`` array.

    The films around each live vertex (its fan, ``h -> next[twin(h)]``) are compared pair by pair,
    exactly (circle against circle, see the module docstring); a meeting within ``near`` (mesh
    units, in both coordinates) of the shared vertex does not count. Every such pair also bounds
    one face, so :func:`first_crossing_in_faces` with the same ``near`` finds them too.
    """
    nf = height.shape[0]
    found = []
    fan = np.empty(64, dtype=np.int64)
    for v in range(v_halfedge.shape[0]):
        h0 = v_halfedge[v]
        if h0 < 0:
            continue
        n = 0
        h = h0
        while n < fan.shape[0]:
            fan[n] = h >> 1
            n += 1
            h = he_next[h ^ 1]
            if h == h0:
                break
        for i in range(n):
            for j in range(i + 1, n):
                fi, fj = fan[i], fan[j]
                if fi == fj or fi >= nf or fj >= nf:
                    continue
                if _cross(_film_geometry(xy, he_origin, height, fi), _film_geometry(xy, he_origin, height, fj), near):
                    found.append((min(fi, fj), max(fi, fj)))
    res = np.empty((len(found), 2), dtype=np.int64)
    for k in range(len(found)):
        res[k, 0], res[k, 1] = found[k]
    return res


def round_off(mesh: FoamMesh, xy: np.ndarray | None = None) -> float:
    """The distance (mesh units) below which two points are one: 1e-9 of the foam's extent.

    Parameters
    ----------
    mesh : FoamMesh
        The foam.
    xy : ndarray, optional
        Vertex positions ``(nv, 2)`` to measure instead of the mesh's own.

    Returns
    -------
    float
        1e-9 times the larger side of the live vertices' bounding box (1e-9 for an empty mesh).
    """
    xy = mesh.xy if xy is None else xy
    vids = mesh.vertex_ids()
    return _extent_round_off(xy[vids]) if vids.size else 1e-9


def _extent_round_off(points: np.ndarray) -> float:
    """1e-9 times the larger side of the bounding box of ``points`` ``(n, 2)`` (their units; at least 1e-309)."""
    return 1e-9 * max(float(np.ptp(points, axis=0).max()), 1e-300)


def first_crossing(
    mesh: FoamMesh, xy: np.ndarray | None = None, height: np.ndarray | None = None, near: float | None = None
) -> tuple[int, int] | None:
    """The first two films of one face of ``mesh`` that cross, or None.

    Parameters
    ----------
    mesh : FoamMesh
        The topology (and, by default, the geometry) to test.
    xy, height : ndarray, optional
        Vertex positions ``(nv, 2)`` and signed arc heights ``(nf,)`` to test in
        the mesh's topology instead of its own (a solver's trial state), in the
        mesh's length unit.
    near : float, optional
        Meetings of two films within this distance (mesh units) of a vertex they
        share do not count (in both coordinates); default :func:`round_off`. A solver
        passes the T1 length: two films of a vertex that meet again nearer to it than the
        Plateau border's size touch inside the border and do not cross
        (:func:`foammesh.check.check_geometry`).

    Returns
    -------
    tuple of int or None
        Film ids ``(f, g)`` of a crossing pair, or None when no two films of a
        bubble or of the outside meet other than at a vertex they share.
    """
    xy = mesh.xy if xy is None else np.ascontiguousarray(xy, dtype=float)
    height = mesh.height if height is None else np.ascontiguousarray(height, dtype=float)
    if near is None:
        near = round_off(mesh, xy)
    f, g = first_crossing_in_faces(xy, mesh.he_origin, mesh.he_next, mesh.b_halfedge, height, float(near))
    return None if f < 0 else (int(f), int(g))


def arcs_cross(a0: np.ndarray, a1: np.ndarray, ha: float, b0: np.ndarray, b1: np.ndarray, hb: float,
               shared: tuple[int, int] = (-1, -1)) -> bool:  # fmt: skip
    """Whether two lone arcs cross: the arc from ``a0`` to ``a1`` with signed height ``ha`` and the one from
    ``b0`` to ``b1`` with ``hb`` (heights positive to the right, as films).

    ``shared = (i, j)`` says that end ``i`` of the first (0 or 1) is end ``j`` of the second, a vertex
    where they may meet without crossing; ``(-1, -1)`` (default) shares none.
    """
    xy = np.array([a0, a1, b0, b1], dtype=float)
    ends = np.array([0, 1, 2, 3], dtype=np.int64)
    if shared[0] >= 0:
        xy[2 + shared[1]] = xy[shared[0]]
        ends[2 + shared[1]] = shared[0]
    height = np.array([ha, hb], dtype=float)
    near = _extent_round_off(xy)
    return bool(_pair_cross(xy, ends, height, near))


@njit(cache=True)
def _pair_cross(xy, he_origin, height, near):
    return _cross(_film_geometry(xy, he_origin, height, 0), _film_geometry(xy, he_origin, height, 1), near)
