"""Two films that share a vertex cross when their arcs meet again in both interiors, however close to the
vertex: ``check(geometry=True)`` and the solvers' exact test (:func:`foammesh.crossings.first_crossing`) give
the same verdict, the one of shapely on the two arcs sampled at 2 * 10^5 points each.

A film ``g`` of an interior vertex ``v`` is re-bent onto the circle through ``v``, its far end and a
point ``q`` of another film ``f`` of ``v`` at 50 um from ``v`` (half the solver's T1 length, less than a
24-point polyline's first segment): the two arcs cross at ``q``. With ``q`` on ``f``'s circle but beyond
``v`` (off the film) they meet nowhere but at ``v``. The shapely check at 24 points missed the first.
With the margin of a state of the dynamics, the solver's T1 length (100 um, the Plateau border's size;
``check_geometry``'s docstring), a meeting 50 um from ``v`` is inside the border and not a crossing."""

import numpy as np
import pytest
import shapely

import foammesh as fm
from foammesh.arcs import sample_arc
from foammesh.crossings import crossings_at_vertices, first_crossing, round_off


def _ends(m, f):
    return int(m.he_origin[2 * f]), int(m.he_origin[2 * f + 1])


def _centre(a, b, q):
    """Centre of the circle through three points."""
    (ax, ay), (bx, by), (qx, qy) = a, b, q
    d = 2 * (ax * (by - qy) + bx * (qy - ay) + qx * (ay - by))
    ux = ((ax**2 + ay**2) * (by - qy) + (bx**2 + by**2) * (qy - ay) + (qx**2 + qy**2) * (ay - by)) / d
    uy = ((ax**2 + ay**2) * (qx - bx) + (bx**2 + by**2) * (ax - qx) + (qx**2 + qy**2) * (bx - ax)) / d
    return np.array([ux, uy])


def _height_through(a, b, q):
    """Signed height (positive right of a -> b) of the arc from ``a`` to ``b`` through ``q``."""
    (ax, ay), (bx, by) = a, b
    centre = _centre(a, b, q)
    r = np.hypot(ax - centre[0], ay - centre[1])
    c = np.hypot(bx - ax, by - ay)
    right = np.array([by - ay, ax - bx]) / c
    side = 1.0 if (np.asarray(q) - 0.5 * (np.asarray(a) + np.asarray(b))) @ right > 0 else -1.0
    n = side * right  # toward q's side of the chord: the arc's apex is there
    return side * (r + (centre - 0.5 * (np.asarray(a) + np.asarray(b))) @ n)


def _bent(beyond, v=None):
    """The foam with a film ``g`` of vertex ``v`` re-bent (default: the first interior vertex whose bent
    film, both ways, crosses no film but the one under test)."""
    m = fm.voronoi_foam(12, seed=1, boundary="free")
    if v is None:
        return _bent(beyond, next(v for v in _interior(m) if _only_the_pair(v)))
    f, g, _ = (int(h) >> 1 for h in m.vertex(v).halfedges())
    # q: a point of f's circle 50 um from v, on the film (beyond=False) or past v (beyond=True)
    fa, fb = _ends(m, f)
    pts = sample_arc(m.xy[v], m.xy[fb if fa == v else fa], m.height[f] * (1 if fa == v else -1), 200001)
    dist = np.hypot(*(pts - m.xy[v]).T)
    q = pts[np.argmin(np.abs(dist - 5e-5))]
    if beyond:  # q mirrored through v along f's circle: on the circle (the line of a straight f), behind v
        c = _centre(pts[0], pts[len(pts) // 2], pts[-1]) if abs(m.height[f]) > 0 else None
        if c is None:
            q = 2 * m.xy[v] - q
        else:
            u = (m.xy[v] - c) / np.hypot(*(m.xy[v] - c))
            w = q - m.xy[v]
            q = m.xy[v] + 2 * (w @ u) * u - w
    ga, gb = _ends(m, g)
    m.height[g] = _height_through(m.xy[ga], m.xy[gb], q)
    return m, v, f, g


def _interior(m):
    return [v.id for v in m.vertices() if not v.on_boundary and v.degree == 3]


def _only_the_pair(v):
    """Bent toward ``f``, ``g`` crosses no film of a vertex but ``f``; bent away, it crosses nothing."""
    m, _, f, g = _bent(False, v)
    if _pairs(m, round_off(m)) - {(min(f, g), max(f, g))}:
        return False
    m, _, f, g = _bent(True, v)
    return not _pairs(m, round_off(m)) and first_crossing(m) is None


def _truth(m, v, f, g, n=200001):
    """Whether the two arcs, each sampled at ``n`` points, meet farther than 1 um from ``v`` (shapely, segment
    by segment)."""
    segs = []
    for e in (f, g):
        a, b = _ends(m, e)
        p = sample_arc(m.xy[a], m.xy[b], m.height[e], n)
        segs.append(shapely.linestrings(np.stack([p[:-1], p[1:]], axis=1)))
    i, j = shapely.STRtree(segs[0]).query(segs[1], predicate="intersects")
    meet = shapely.get_coordinates(shapely.intersection(segs[1][i], segs[0][j]))
    return bool(np.any(np.hypot(*(meet - m.xy[v]).T) > 1e-6))


def _pairs(m, near):
    at_v = crossings_at_vertices(m.xy, m.he_origin, m.he_next, m.v_halfedge, m.height, near)
    return {tuple(int(x) for x in p) for p in at_v}


@pytest.mark.parametrize("beyond", [False, True])
def test_check_geometry_and_the_exact_test_agree_with_dense_samples(beyond):
    m, v, f, g = _bent(beyond)
    truth = _truth(m, v, f, g)
    assert truth is not beyond  # the construction does what it says
    pair = (min(f, g), max(f, g))
    assert (pair in _pairs(m, round_off(m))) is truth
    assert pair not in _pairs(m, 1e-4)  # the T1 length as the margin (the evolver's contacts) leaves it alone
    if truth:
        with pytest.raises(fm.TopologyError, match="cross"):
            m.check(geometry=True)
        assert first_crossing(m) is not None
    else:
        m.check(geometry=True)
        assert first_crossing(m) is None
