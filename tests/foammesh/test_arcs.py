"""Arc geometry against closed forms: circles, lenses, segments, tangents."""

import numpy as np
import pytest

import foammesh as fm
from foammesh import arcs


def circle_bubble(radius: float, n: int, centre=(0.3, -0.2)) -> fm.FoamMesh:
    """A single bubble whose n films are arcs of one circle."""
    phi = np.linspace(0, 2 * np.pi, n, endpoint=False) + 0.1
    xy = np.column_stack([np.cos(phi), np.sin(phi)]) * radius + centre
    sagitta = radius * (1 - np.cos(np.pi / n))
    return fm.FoamMesh.from_cycles(xy, [list(range(n))], heights=[[sagitta] * n])


@pytest.mark.parametrize("n", [2, 3, 7])
def test_circle_area_and_perimeter_from_arcs(n):
    r = 2.5e-3
    m = circle_bubble(r, n)
    assert m.bubble_areas()[0] == pytest.approx(np.pi * r**2, rel=1e-13)
    assert m.bubble_perimeters()[0] == pytest.approx(2 * np.pi * r, rel=1e-13)
    assert m.bubble_centroids()[0] == pytest.approx([0.3, -0.2], abs=1e-16)
    # Every film has the circle's curvature; positive: it bulges away from the bubble.
    assert m.film_curvatures()[m.film_ids()] * np.sign(m.height) == pytest.approx(np.full(n, 1 / r), rel=1e-12)


def test_lens_area_two_arcs():
    # Two arcs of radius R over a chord c: a symmetric lens of twice the segment.
    c, h = 2.0, 0.4
    xy = np.array([[0.0, 0.0], [c, 0.0]])
    m = fm.FoamMesh.from_cycles(xy, [[0, 1]], heights=[[h, h]])
    radius = (c**2 / 4 + h**2) / (2 * h)
    half = np.arcsin(c / (2 * radius))
    segment = radius**2 * (half - np.sin(half) * np.cos(half))
    assert m.bubble_areas()[0] == pytest.approx(2 * segment, rel=1e-14)
    assert m.film_lengths()[m.film_ids()] == pytest.approx([2 * radius * half] * 2, rel=1e-14)


@pytest.mark.parametrize("theta", [1e-8, 1e-3, 0.0999999, 0.1, 0.1000001, 0.5, 1.5, 2.5, 3.0])
def test_series_and_closed_forms_agree(theta):
    # Direct formulas in extended precision-free form, evaluated where they are accurate.
    t = np.longdouble(theta)
    s, c = np.sin(t), np.cos(t)
    area = (t - s * c) / (4 * s * s)
    length = t / s
    moment = (2 * s**3 / 3 - t * c + s * c * c) / (8 * s**3)
    tol = 1e-12 if theta > 1e-2 else 1e-6  # the references themselves cancel at small theta
    assert arcs.area_factor(theta) == pytest.approx(float(area), rel=tol)
    assert arcs.length_factor(theta) == pytest.approx(float(length), rel=1e-12)
    if theta > 1e-2:
        assert arcs.moment_factor(theta) == pytest.approx(float(moment), rel=tol)
    # Small-angle limits: parabola area (2/3) c h with h = c theta / 4.
    if theta < 1e-3:
        assert arcs.area_factor(theta) == pytest.approx(theta / 6, rel=1e-6)


def test_segment_area_to_height_inverts():
    chord = np.array([1.0, 2.0, 0.5, 3.0])
    h = np.array([0.1, -0.7, 0.25, 2.9])  # up to more than a semicircle
    area = chord**2 * np.array([arcs.area_factor(arcs.half_angle(c, x)) for c, x in zip(chord, h, strict=True)])
    assert arcs.segment_area_to_height(chord, area) == pytest.approx(h, rel=1e-10)


def test_sample_arc_passes_through_sagitta_on_the_right():
    a, b = np.array([0.0, 0.0]), np.array([2.0, 0.0])
    p = arcs.sample_arc(a, b, 0.5, 101)
    assert p[0] == pytest.approx(a)
    assert p[-1] == pytest.approx(b)
    assert p[50] == pytest.approx([1.0, -0.5], abs=1e-12)  # right of a -> b is -y
    radius = (1 + 0.25) / 1.0
    centre = np.array([1.0, -0.5 + radius])
    assert np.hypot(*(p - centre).T) == pytest.approx(np.full(101, radius), rel=1e-12)


def test_tangents_turn_by_the_half_angle():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]])
    m = fm.FoamMesh.from_cycles(xy, [[0, 1, 2]], heights=[[0.2, 0.0, 0.0]])
    f = [f for f in m.film_ids() if m.height[f] != 0][0]
    theta = 2 * np.arctan2(2 * abs(m.height[f]), 1.0)
    t = m.halfedge_tangents()
    h = 2 * f
    a, b = m.he_origin[h], m.he_origin[h ^ 1]
    u = (m.xy[b] - m.xy[a]) / np.hypot(*(m.xy[b] - m.xy[a]))
    # Angle between chord and tangent at each end is theta; both unit.
    assert np.dot(t[h], u) == pytest.approx(np.cos(theta))
    assert np.dot(t[h ^ 1], -u) == pytest.approx(np.cos(theta))
    assert np.hypot(*t[[h, h ^ 1]].T) == pytest.approx([1, 1])
