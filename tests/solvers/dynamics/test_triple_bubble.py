"""Relaxation of three rhombi tiling a hexagon reaches the standard 2D triple bubble.

The standard triple bubble (three circular-arc films from a central vertex,
Plateau's 120 degrees at all four vertices) is the least-perimeter enclosure of
three areas in the plane (W. Wichiramala, J. reine angew. Math. 567, 2004). The
bubbles start at atmospheric pressure (``from_polygons``); the unequal case
also scales their gas content.

Every check is against geometry computed here from the mesh arrays and closed
forms, not against the solver's own diagnostics: arc tangents from chords and
heights (sign convention of :mod:`foammesh.arcs`), Laplace's law
``P[bubble[2f]] - P[bubble[2f + 1]] = tension * kappa[f]``, and for equal areas
the closed-form minimal perimeter and pressures.
"""

import numpy as np
import pytest
from scipy.optimize import brentq

import foammesh as fm
from solvers import Params, relax

PARAMS = Params()
LAM = PARAMS.tension
SIDE = 5e-3  # hexagon circumradius (m): three rhombi of side 5 mm


def hexagon_rhombi(centre=(0.0, 0.0)):
    """Three quadrilaterals ``centre, V_2i, V_2i+1, V_2i+2`` tiling a regular hexagon (rhombi if centred)."""
    v = [(SIDE * np.cos(k * np.pi / 3), SIDE * np.sin(k * np.pi / 3)) for k in range(6)]
    return [[tuple(centre), v[2 * i], v[2 * i + 1], v[(2 * i + 2) % 6]] for i in range(3)]


def relaxed_triple_bubble(centre=(0.0, 0.0), gas_factors=(1.0, 1.0, 1.0), fixed="gas"):
    m = fm.from_polygons(hexagon_rhombi(centre), boundary="free")
    assert (m.n_bubbles, m.n_films, m.n_vertices) == (3, 6, 4)  # the free boundary merged the two-film corners
    m.gas[: m.n_bubble_slots] *= np.asarray(gas_factors)
    a0 = m.bubble_areas()
    rep = relax(m, PARAMS, fixed=fixed)
    assert rep.converged
    if fixed == "area":  # the areas held, the gas rewritten so the pressures are the multipliers
        assert m.bubble_areas() == pytest.approx(a0, rel=1e-9)
    m.check(geometry=True)
    return m


def halfedge_tangents(m):
    """Unit tangent of every half-edge's arc at its origin, from chord and signed height.

    ``height[f] > 0`` bulges right of half-edge ``2f``; for half-edge ``h`` the
    bulge to its right is ``+height`` (h even) or ``-height`` (h odd), and the
    tangent at the origin is the chord direction turned clockwise by the
    half-angle ``theta = 2 atan(2 h / c)``.
    """
    h = np.arange(m.he_origin.size)
    ch = m.xy[m.he_origin[h ^ 1]] - m.xy[m.he_origin[h]]
    c = np.hypot(*ch.T)
    sag = np.where(h % 2 == 0, m.height[h >> 1], -m.height[h >> 1])
    th = -2 * np.arctan2(2 * sag, c)
    u = ch / c[:, None]
    return np.column_stack([np.cos(th) * u[:, 0] - np.sin(th) * u[:, 1], np.sin(th) * u[:, 0] + np.cos(th) * u[:, 1]])


def outgoing(m, v):
    """The half-edges leaving vertex ``v``."""
    return np.flatnonzero(m.he_origin == v)


def curvatures(m):
    """Signed curvature of every film from its chord and height: ``2 sin(theta) / c``, > 0 away from bubble[2f]."""
    a, b = m.he_origin[0::2], m.he_origin[1::2]
    c = np.hypot(*(m.xy[b] - m.xy[a]).T)
    return 2 * np.sin(2 * np.arctan2(2 * m.height, c)) / c


def pressures(m):
    """Pressure of every face (Pa): ideal gas ``gas / (gap * area)`` in bubbles, ``p_ext`` outside."""
    nb = m.n_bubble_slots
    area = m.bubble_areas()
    return np.r_[m.gas[:nb] / (PARAMS.gap * area), np.full(m.b_halfedge.size - nb, PARAMS.p_ext)]


def assert_plateau(m, tol_deg=0.1):
    t = halfedge_tangents(m)
    for v in m.vertex_ids():
        hs = outgoing(m, v)
        assert hs.size == 3
        ang = np.sort(np.mod(np.arctan2(t[hs, 1], t[hs, 0]), 2 * np.pi))
        gaps = np.degrees(np.diff(np.r_[ang, ang[0] + 2 * np.pi]))
        assert np.abs(gaps - 120).max() < tol_deg, (v, gaps)


def assert_laplace(m, rel=1e-3):
    P = pressures(m)
    kappa = curvatures(m)
    r_typ = np.sqrt(np.nanmean(m.bubble_areas()) / np.pi)
    for f in m.film_ids():
        dp = P[m.he_bubble[2 * f]] - P[m.he_bubble[2 * f + 1]]
        scale = max(abs(LAM * kappa[f]), LAM / r_typ)  # straight films: relative to a typical lambda / R
        assert abs(dp - LAM * kappa[f]) <= rel * scale, (f, dp, LAM * kappa[f])


def assert_curvatures_sum_to_zero_at_vertices(m, rel=1e-3):
    """At a triple junction in equilibrium the curvatures, each taken from the face left of an outgoing half-edge
    to the face on its right (going round the vertex, faces A -> B -> C -> A), sum to zero."""
    kappa = curvatures(m)
    r_typ = np.sqrt(np.nanmean(m.bubble_areas()) / np.pi)
    for v in m.vertex_ids():
        hs = outgoing(m, v)
        # Left face of h is he_bubble[h]; the film's curvature points away from he_bubble[2f].
        k = np.where(hs % 2 == 0, kappa[hs >> 1], -kappa[hs >> 1])
        # The three (left, right) face pairs form one loop around v.
        left, right = m.he_bubble[hs], m.he_bubble[hs ^ 1]
        assert sorted(left.tolist()) == sorted(right.tolist()) and len(set(left.tolist())) == 3
        assert abs(k.sum()) <= rel / r_typ, (v, k)


def standard_triple_bubble(area):
    """Closed form of the symmetric triple bubble of three equal areas ``area``: (perimeter, outer radius).

    By the three-fold symmetry the three inner films are straight segments of
    length ``L`` from the centre at 120 degrees, ending at ``P_k = L (cos 120k, sin 120k)``;
    bubble ``k`` is the sector between two of them closed by one circular arc
    from ``P_k`` to ``P_k+1`` (chord ``c = sqrt(3) L``). At ``P_k`` the chord makes
    30 degrees with the inner film (pointing back to the centre), and the arc's
    tangent turns away from the chord by its half-angle ``theta``; Plateau's 120
    degrees between arc and inner film give ``30 + theta = 120``, ``theta = 90`` degrees
    (consistently with Gauss-Bonnet: three 60-degree exterior corners plus the
    arc's turning ``2 theta`` make 360 degrees). The arc's radius is
    ``R = c / (2 sin theta)`` and the bubble's area the triangle plus the segment,
    ``A(L) = sqrt(3) / 4 L^2 + R^2 (theta - sin theta cos theta)``, increasing in
    ``L``: ``A(L) = area`` is solved for ``L`` with brentq. The total perimeter is
    ``3 L + 3 * 2 R theta``, and each bubble's excess pressure is ``tension / R``
    (the inner films are straight: all three pressures are equal).
    """
    theta = np.radians(120.0 - 30.0)
    assert 2 * theta + 3 * np.radians(60.0) == pytest.approx(2 * np.pi)

    def radius(L):
        return np.sqrt(3.0) * L / (2 * np.sin(theta))

    def bubble_area(L):
        R = radius(L)
        return np.sqrt(3.0) / 4 * L**2 + R**2 * (theta - np.sin(theta) * np.cos(theta))

    L = brentq(lambda x: bubble_area(x) - area, 1e-9, 1.0, xtol=1e-16, rtol=1e-15)
    R = radius(L)
    return 3 * L + 3 * 2 * R * theta, R


@pytest.mark.parametrize("fixed", ["gas", "area"])
def test_equal_triple_bubble_is_the_standard_one(fixed):
    m = relaxed_triple_bubble(fixed=fixed)
    a = m.bubble_areas()
    assert a == pytest.approx(np.full(3, a.mean()), rel=1e-9)  # the symmetry keeps the areas equal
    perimeter, R = standard_triple_bubble(a.mean())
    # (a) Plateau: three tangents at 120 degrees at every vertex.
    assert_plateau(m)
    # (b) Laplace on every film.
    assert_laplace(m)
    assert_curvatures_sum_to_zero_at_vertices(m)
    # (c) The minimal perimeter of three equal areas.
    assert m.total_film_length() == pytest.approx(perimeter, rel=1e-4)
    # The three inner films are straight and of equal length; the outer arcs have radius R.
    kappa = curvatures(m)
    nb = m.n_bubble_slots
    faces = m.he_bubble.reshape(-1, 2)
    inner = [f for f in m.film_ids() if (faces[f] < nb).all()]
    outer = [f for f in m.film_ids() if (faces[f] >= nb).any()]
    assert len(inner) == 3 and len(outer) == 3
    assert np.abs(kappa[inner]).max() * R < 1e-6
    assert np.abs(kappa[outer]) * R == pytest.approx(np.ones(3), rel=1e-4)
    # (d) Pressures: P_i - P_ext = tension / R for every bubble.
    P = pressures(m)[:nb]
    assert P - PARAMS.p_ext == pytest.approx(np.full(3, LAM / R), rel=1e-4)


@pytest.mark.parametrize("fixed", ["gas", "area"])
def test_unequal_triple_bubble_obeys_plateau_and_laplace(fixed):
    m = relaxed_triple_bubble(centre=(1.2e-3, 0.7e-3), gas_factors=(1.0, 1.3, 0.8), fixed=fixed)
    a = m.bubble_areas()
    assert a.max() / a.min() > 1.5  # genuinely unequal
    assert_plateau(m)
    assert_laplace(m)
    assert_curvatures_sum_to_zero_at_vertices(m)
    # The inner films are curved now, towards the lower-pressure bubbles.
    kappa = curvatures(m)
    nb = m.n_bubble_slots
    inner = [f for f in m.film_ids() if (m.he_bubble[2 * f : 2 * f + 2] < nb).all()]
    R_typ = np.sqrt(a.mean() / np.pi)
    assert np.abs(kappa[inner]).max() * R_typ > 0.05
    P = pressures(m)
    for f in inner:
        hi, lo = m.he_bubble[2 * f], m.he_bubble[2 * f + 1]
        assert np.sign(kappa[f]) == np.sign(P[hi] - P[lo])
