"""The exact arc-crossing test against shapely on finely sampled arcs, and on meshes against check_geometry."""

import numpy as np
import pytest
import shapely
import shapely.affinity
from hypothesis import given, settings
from hypothesis import strategies as st

import foammesh as fm
from foammesh.arcs import sample_arc
from foammesh.crossings import arcs_cross, first_crossing

coord = st.floats(-1.0, 1.0, allow_nan=False)
point = st.tuples(coord, coord)
# Relative heights from straight to well past a semicircle (|h| / chord up to 1.5), both signs.
rel_height = st.one_of(st.just(0.0), st.floats(-1.5, 1.5, allow_nan=False))


def sampled(a, b, h, n=400):
    return shapely.LineString(sample_arc(np.asarray(a), np.asarray(b), h, n))


def robustly_meet(la, lb, eps=1e-4):
    """The samples intersect, and still do with either moved by ``eps`` any way: not a mere touch."""
    return all(la.intersects(shapely.affinity.translate(lb, dx, dy)) for dx, dy in
               ((0, 0), (eps, 0), (-eps, 0), (0, eps), (0, -eps)))  # fmt: skip


@settings(max_examples=100, deadline=None)
@given(point, point, rel_height, point, point, rel_height)
def test_two_arcs_cross_exactly_when_their_dense_samples_intersect(a0, a1, ra, b0, b1, rb):
    ca, cb = np.hypot(*np.subtract(a1, a0)), np.hypot(*np.subtract(b1, b0))
    if min(ca, cb) < 1e-2:
        return
    la, lb = sampled(a0, a1, ra * ca), sampled(b0, b1, rb * cb)
    if robustly_meet(la, lb):
        assert arcs_cross(a0, a1, ra * ca, b0, b1, rb * cb)
    elif la.distance(lb) > 1e-4:
        assert not arcs_cross(a0, a1, ra * ca, b0, b1, rb * cb)


@settings(max_examples=120, deadline=None)
@given(point, point, rel_height, point, rel_height)
def test_two_films_of_one_vertex_cross_only_if_they_meet_again(v, a, ra, b, rb):
    ca, cb = np.hypot(*np.subtract(a, v)), np.hypot(*np.subtract(b, v))
    if min(ca, cb) < 1e-2:
        return

    # Films leaving v along one tangent (tangent circles, a double root at v) are no foam: not asked.
    def tangent(end, rel):
        d = np.subtract(end, v)
        ang = np.arctan2(d[1], d[0]) - 2 * np.arctan(2 * rel)
        return np.array([np.cos(ang), np.sin(ang)])

    if np.dot(tangent(a, ra), tangent(b, rb)) > np.cos(np.radians(2.0)):
        return
    la, lb = sampled(v, a, ra * ca), sampled(v, b, rb * cb)
    # Away from the shared vertex v a clear second meeting; or none anywhere but at v (a second meeting
    # inside the buffer around v is a crossing too, though not a clear one).
    away = shapely.Point(v).buffer(0.05 * min(ca, cb))
    ra_, rb_ = la.difference(away), lb.difference(away)
    if robustly_meet(ra_, rb_):
        assert arcs_cross(v, a, ra * ca, v, b, rb * cb, shared=(0, 0))
    elif ra_.distance(rb_) > 1e-4 and la.intersection(lb).difference(shapely.Point(v).buffer(1e-9)).is_empty:
        assert not arcs_cross(v, a, ra * ca, v, b, rb * cb, shared=(0, 0))


@pytest.mark.parametrize("boundary", ["pinned", "free"])
def test_built_foams_have_no_crossing_films(boundary):
    m = fm.voronoi_foam(80, seed=3, boundary=boundary)
    m.check(geometry=True)
    assert first_crossing(m) is None


def test_a_vertex_pushed_through_a_film_is_caught_as_check_geometry_catches_it():
    m = fm.voronoi_foam(60, seed=2, boundary="free")
    v = next(v for v in m.vertices() if not v.on_boundary and v.degree == 3)
    # Push v through the far film of one of its bubbles: beyond the bubble's opposite side.
    b = v.bubbles()[0]
    far = max(b.vertices(), key=lambda u: np.hypot(*(m.xy[u.id] - m.xy[v.id])))
    xy = m.xy.copy()
    xy[v.id] = m.xy[v.id] + 1.3 * (m.xy[far.id] - m.xy[v.id])
    hit = first_crossing(m, xy=xy)
    assert hit is not None
    m.xy[:] = xy
    with pytest.raises(fm.TopologyError, match="cross|not positive"):
        m.check(geometry=True)
