"""Exact geometry of circular-arc films, vectorised over films.

One implementation serves the energy calculator, the reconstruction and the
solver's force kernels: every function here is a numba kernel over flat arrays.

Sign convention (the only one in foammesh)
------------------------------------------
Film ``f`` owns half-edges ``2f`` (from vertex ``a = origin[2f]`` to
``b = origin[2f+1]``) and ``2f+1`` (back). ``height[f]`` is the signed sagitta
of the arc over the chord ``a -> b``: **positive means the arc bulges to the
right of half-edge 2f**, i.e. away from ``bubble[2f]`` (the bubble on the left of
``2f``), so that bubble gains the circular segment and ``bubble[2f+1]`` loses
it. The signed half-angle ``theta = 2 atan(2 h / c)`` and the signed curvature
``kappa = 2 sin(theta) / c`` carry the same sign, and Laplace's law reads
``P[bubble[2f]] - P[bubble[2f+1]] = lambda * kappa[f]``.

All lengths are in the mesh's units (metres for physics, pixels for images).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Below this |theta| the closed forms lose digits to cancellation; the series
# (to theta**9) is exact to ~1e-12 relative there.
_SERIES_THETA = 0.1


@njit(cache=True, inline="always")
def half_angle(chord: float, height: float) -> float:
    """Signed half-angle ``2 atan(2h/c)`` (rad) subtended at the arc's centre."""
    return 2.0 * np.arctan2(2.0 * height, chord)


@njit(cache=True, inline="always")
def length_factor(theta: float) -> float:
    """Arc length over chord, ``theta / sin(theta)``."""
    if abs(theta) < _SERIES_THETA:
        t2 = theta * theta
        return 1.0 + t2 * (1 / 6 + t2 * (7 / 360 + t2 * (31 / 15120 + t2 * 127 / 604800)))
    return theta / np.sin(theta)


@njit(cache=True, inline="always")
def area_factor(theta: float) -> float:
    """Signed segment area over chord squared, ``(theta - sin cos) / (4 sin^2)``."""
    if abs(theta) < _SERIES_THETA:
        t2 = theta * theta
        return theta * (1 / 6 + t2 * (1 / 45 + t2 * (1 / 315 + t2 * (2 / 4725 + t2 / 18711))))
    s = np.sin(theta)
    return (theta - s * np.cos(theta)) / (4.0 * s * s)


@njit(cache=True, inline="always")
def moment_factor(theta: float) -> float:
    """First moment of the segment about the chord, over chord cubed (even in theta)."""
    if abs(theta) < _SERIES_THETA:
        t2 = theta * theta
        return t2 * (1 / 60 + t2 * (1 / 252 + t2 * (1 / 1350 + t2 / 8316)))
    s = np.sin(theta)
    c = np.cos(theta)
    return (2.0 * s**3 / 3.0 - theta * c + s * c * c) / (8.0 * s**3)


@njit(cache=True)
def film_arcs(xy, origin, height):
    """Chord, signed half-angle, arc length and signed curvature of every film.

    Parameters
    ----------
    xy : (nv, 2) float64
        Vertex positions.
    origin : (2 nf,) int64
        Origin vertex of every half-edge; film ``f`` runs from ``origin[2f]``
        to ``origin[2f+1]``.
    height : (nf,) float64
        Signed arc heights (see the module docstring for the sign).

    Returns
    -------
    chord, theta, length, curvature : (nf,) float64
        Chord length, signed half-angle (rad), arc length and signed curvature
        ``2 sin(theta) / chord`` (1/length). Dead films (``origin < 0``) get 0.
    """
    nf = height.shape[0]
    chord = np.zeros(nf)
    theta = np.zeros(nf)
    length = np.zeros(nf)
    curv = np.zeros(nf)
    for f in range(nf):
        a = origin[2 * f]
        b = origin[2 * f + 1]
        if a < 0 or b < 0:
            continue
        c = np.hypot(xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1])
        t = half_angle(c, height[f])
        chord[f] = c
        theta[f] = t
        length[f] = c * length_factor(t)
        curv[f] = 2.0 * np.sin(t) / c if c > 0.0 else 0.0
    return chord, theta, length, curv


@njit(cache=True)
def film_segment_areas(xy, origin, height):
    """Signed circular-segment area of every film (positive adds to ``bubble[2f]``)."""
    nf = height.shape[0]
    out = np.zeros(nf)
    for f in range(nf):
        a = origin[2 * f]
        b = origin[2 * f + 1]
        if a < 0 or b < 0:
            continue
        c = np.hypot(xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1])
        out[f] = c * c * area_factor(half_angle(c, height[f]))
    return out


@njit(cache=True)
def face_areas(xy, origin, face, height, n_faces):
    """Exact area of every face: shoelace polygon plus signed circular segments.

    Each half-edge ``h`` contributes the cross term of its chord and the
    segment area with sign ``+1`` for even ``h`` and ``-1`` for odd ``h``, to
    the face on its left, ``face[h]``. Dead half-edges (``face < 0``) are
    skipped. Returns an ``(n_faces,)`` array; exterior faces come out negative
    (clockwise) with the magnitude of the region they enclose.
    """
    area = np.zeros(n_faces)
    ref = _face_reference(xy, origin, face, n_faces)
    for h in range(origin.shape[0]):
        fc = face[h]
        if fc < 0:
            continue
        xa, ya, xb, yb, hh = _local_halfedge(xy, origin, height, ref, fc, h)
        c = np.hypot(xb - xa, yb - ya)
        area[fc] += 0.5 * (xa * yb - xb * ya) + c * c * area_factor(half_angle(c, hh))
    return area


@njit(cache=True, inline="always")
def _local_halfedge(xy, origin, height, ref, fc, h):
    # Ends relative to a point of the face (so the shoelace keeps its digits)
    # and the arc height to the right of h (outward of face fc).
    a = origin[h]
    b = origin[h ^ 1]
    f = h >> 1
    hh = height[f] if (h & 1) == 0 else -height[f]
    return xy[a, 0] - ref[fc, 0], xy[a, 1] - ref[fc, 1], xy[b, 0] - ref[fc, 0], xy[b, 1] - ref[fc, 1], hh


@njit(cache=True)
def _face_reference(xy, origin, face, n_faces):
    # The origin of the last half-edge met of each face: any point of it will do.
    ref = np.zeros((n_faces, 2))
    for h in range(origin.shape[0]):
        fc = face[h]
        if fc >= 0:
            ref[fc, 0] = xy[origin[h], 0]
            ref[fc, 1] = xy[origin[h], 1]
    return ref


@njit(cache=True)
def face_moments(xy, origin, face, height, n_faces):
    """Area and first moments ``(A, Sx, Sy)`` of every face, arcs exact.

    The centroid of face ``k`` is ``(Sx[k], Sy[k]) / A[k]``.
    """
    area = np.zeros(n_faces)
    sx = np.zeros(n_faces)
    sy = np.zeros(n_faces)
    ref = _face_reference(xy, origin, face, n_faces)
    for h in range(origin.shape[0]):
        fc = face[h]
        if fc < 0:
            continue
        xa, ya, xb, yb, hh = _local_halfedge(xy, origin, height, ref, fc, h)
        dx, dy = xb - xa, yb - ya
        c = np.hypot(dx, dy)
        t = half_angle(c, hh)
        cross = xa * yb - xb * ya
        # Polygon part (triangle with the origin).
        area[fc] += 0.5 * cross
        sx[fc] += cross * (xa + xb) / 6.0
        sy[fc] += cross * (ya + yb) / 6.0
        if c > 0.0:
            seg = c * c * area_factor(t)
            mom = c * c * c * moment_factor(t)
            # Outward normal = right of the half-edge.
            nx, ny = dy / c, -dx / c
            mx, my = 0.5 * (xa + xb), 0.5 * (ya + yb)
            area[fc] += seg
            sx[fc] += seg * mx + mom * nx
            sy[fc] += seg * my + mom * ny
    # Moments back about the coordinate origin.
    for fc in range(n_faces):
        sx[fc] += area[fc] * ref[fc, 0]
        sy[fc] += area[fc] * ref[fc, 1]
    return area, sx, sy


@njit(cache=True)
def face_perimeters(xy, origin, face, height, n_faces):
    """Sum of the arc lengths of every face's half-edges."""
    per = np.zeros(n_faces)
    nh = origin.shape[0]
    for h in range(nh):
        fc = face[h]
        if fc < 0:
            continue
        a = origin[h]
        b = origin[h ^ 1]
        c = np.hypot(xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1])
        per[fc] += c * length_factor(half_angle(c, height[h >> 1]))
    return per


@njit(cache=True)
def halfedge_tangents(xy, origin, height):
    """Unit tangent of every half-edge's arc at its origin, pointing into the film.

    For ``h = 2f`` the chord direction ``u`` is turned by ``-theta`` (clockwise
    for a positive height, towards the bulge); for ``h = 2f+1`` the reversed
    chord is turned by ``+theta``. Returns ``(2 nf, 2)``; dead half-edges get 0.
    """
    nh = origin.shape[0]
    out = np.zeros((nh, 2))
    for h in range(nh):
        a = origin[h]
        b = origin[h ^ 1]
        if a < 0 or b < 0:
            continue
        dx, dy = xy[b, 0] - xy[a, 0], xy[b, 1] - xy[a, 1]
        c = np.hypot(dx, dy)
        if c == 0.0:
            continue
        hh = height[h >> 1] if (h & 1) == 0 else -height[h >> 1]
        t = -half_angle(c, hh)
        ux, uy = dx / c, dy / c
        ct, st = np.cos(t), np.sin(t)
        out[h, 0] = ct * ux - st * uy
        out[h, 1] = st * ux + ct * uy
    return out


@njit(cache=True)
def segment_area_to_height(chord, area, iters=60):
    """Invert the signed segment area: the height whose segment has ``area``.

    The segment area is odd and strictly increasing in the height, so a
    bracketed bisection on ``theta`` in ``(-pi, pi)`` converges to machine
    precision. ``chord`` and ``area`` are ``(n,)`` arrays.
    """
    n = chord.shape[0]
    out = np.zeros(n)
    for i in range(n):
        c = chord[i]
        if c <= 0.0 or area[i] == 0.0:
            continue
        target = abs(area[i]) / (c * c)
        lo, hi = 0.0, np.pi * (1.0 - 1e-12)
        for _ in range(iters):
            mid = 0.5 * (lo + hi)
            if area_factor(mid) < target:
                lo = mid
            else:
                hi = mid
        t = 0.5 * (lo + hi)
        h = 0.5 * c * np.tan(0.5 * t)
        out[i] = h if area[i] > 0 else -h
    return out


def sample_arc(a: np.ndarray, b: np.ndarray, height: float, n: int) -> np.ndarray:
    """``n >= 2`` points along the arc from ``a`` to ``b`` with signed ``height``.

    Points are equally spaced in arc length and include both ends; positive
    height bulges to the right of ``a -> b`` (the module's convention).
    Returns an ``(n, 2)`` array. Used for output only: no physics samples arcs.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    d = b - a
    c = float(np.hypot(d[0], d[1]))
    s = np.linspace(0.0, 1.0, n)
    if c == 0.0:
        return np.repeat(a[None, :], n, axis=0)
    theta = float(2.0 * np.arctan2(2.0 * height, c))
    phi = np.arctan2(d[1], d[0])
    if abs(theta) < 1e-12:
        r = c * s
    else:
        r = c * np.sin(theta * s) / np.sin(theta)
    ang = phi - theta + theta * s
    return a + r[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
