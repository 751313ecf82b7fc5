"""Two films of a vertex pressed through each other zip together up to their crossing
(:func:`solvers.dynamics.contact.zip_films`): the vertex moves to the point where the two arcs meet,
each film keeps the rest of its own arc (points of the new arc on the old circle, to round-off), the
third film of the vertex reaches the new point, the topology is untouched and the two films no
longer cross (the exact per-face test and shapely's sampled one, :func:`foammesh.check.check_geometry`)."""

import numpy as np
import pytest

import foammesh as fm
from foammesh.crossings import first_crossing
from foammesh.errors import TopologyError
from solvers.dynamics.contact import pressed_film, zip_films


def _circle(a, b, h):
    c = np.hypot(*(b - a))
    r = (0.25 * c * c + h * h) / (2 * abs(h))
    right = np.array([b[1] - a[1], a[0] - b[0]]) / c
    return 0.5 * (a + b) + right * np.sign(h) * (abs(h) - r), r


def _folded(seed):
    """A relaxed foam and an interior vertex whose two films on one bubble are bent into that bubble until they cross."""
    m = fm.voronoi_foam(30, seed=seed, shape="disk", boundary="free", lloyd=2, numbering="seeds")
    nb = m.n_bubble_slots
    for b in m.bubble_ids():
        hs = list(m.bubble(int(b)).halfedges())
        for h0, h1 in zip(hs, hs[1:] + hs[:1], strict=True):
            f, g = h0 >> 1, h1 >> 1
            v = int(m.he_origin[h1])
            faces = {int(m.he_bubble[h]) for h in (2 * f, 2 * f + 1, 2 * g, 2 * g + 1)}
            if any(x >= nb or m.exterior[x] for x in faces):
                continue
            keep = m.height.copy()
            for h, e in ((h0, f), (h1, g)):
                c = np.hypot(*(m.xy[m.he_origin[2 * e + 1]] - m.xy[m.he_origin[2 * e]]))
                m.height[e] = 0.42 * c * (-1.0 if h % 2 == 0 else 1.0)  # bulge into bubble b (left of h)
            if first_crossing(m) in ((f, g), (g, f)):
                return m, int(b), (f, g), v
            m.height[:] = keep
    return None


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_zip_moves_the_vertex_to_the_crossing_along_both_arcs(seed):
    made = _folded(seed)
    assert made is not None, "the bent films cross"
    m, b, pair, v = made
    with pytest.raises(TopologyError, match="cross"):
        m.check(geometry=True)  # the independent test sees the crossing
    assert pressed_film(m, pair, 1e-4 * np.sqrt(np.nanmean(m.bubble_areas()))) is None  # both films long: no T1
    ends = {e: tuple(int(x) for x in m.he_origin[[2 * e, 2 * e + 1]]) for e in pair}
    circles = {e: _circle(m.xy[ends[e][0]], m.xy[ends[e][1]], m.height[e]) for e in pair}
    (third,) = [int(h) >> 1 for h in m.vertex(v).halfedges() if int(h) >> 1 not in pair]
    ratio = m.height[third] / np.hypot(*np.subtract(*m.xy[m.he_origin[[2 * third, 2 * third + 1]]]))
    topo = (m.he_origin.copy(), m.he_next.copy(), m.he_bubble.copy())
    old = m.xy[v].copy()
    assert zip_films(m, pair) == v
    assert np.hypot(*(m.xy[v] - old)) > 0
    for e in pair:
        centre, r = circles[e]
        pts = m.sample_films(33)[e]  # the new arc, 33 points from end to end
        assert np.abs(np.hypot(*(pts - centre).T) / r - 1).max() < 1e-9
    c3 = np.hypot(*np.subtract(*m.xy[m.he_origin[[2 * third, 2 * third + 1]]]))
    assert m.height[third] / c3 == pytest.approx(ratio, rel=1e-12)
    assert all(np.array_equal(a, b) for a, b in zip(topo, (m.he_origin, m.he_next, m.he_bubble), strict=True))
    assert first_crossing(m) is None
    m.check(geometry=True)


def test_zip_refuses_films_that_share_no_vertex():
    m = fm.voronoi_foam(30, seed=0, shape="disk", boundary="free", lloyd=2)
    f = int(m.film_ids()[0])
    ends = set(m.he_origin[[2 * f, 2 * f + 1]].tolist())
    g = next(int(x) for x in m.film_ids() if not ends & set(m.he_origin[[2 * x, 2 * x + 1]].tolist()))
    xy, h = m.xy.copy(), m.height.copy()
    assert zip_films(m, (f, g)) is None
    assert np.array_equal(np.nan_to_num(m.xy), np.nan_to_num(xy)) and np.array_equal(m.height, h)
