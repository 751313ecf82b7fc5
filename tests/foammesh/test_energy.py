"""Film energy against closed forms: honeycomb (Hales), double bubble, circle; the local map's chords."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

import foammesh as fm
from foammesh import energy

A0 = np.pi * 5e-3**2 / 4  # default bubble area (5 mm diameter)


def _circle(rho: float, centre: tuple[float, float] = (0.0, 0.0), k: int = 3) -> fm.FoamMesh:
    """One bubble bounded by k arcs of the circle of radius rho (heights = the circle's sagitta)."""
    ang = 2 * np.pi * np.arange(k) / k + 0.3
    xy = np.column_stack([np.cos(ang), np.sin(ang)]) * rho + np.asarray(centre)
    sag = rho * (1 - np.cos(np.pi / k))
    return fm.FoamMesh.from_cycles(xy, [list(range(k))], heights=[[sag] * k])


@pytest.mark.parametrize(("nx", "ny"), [(1, 1), (4, 3), (7, 6)])
def test_honeycomb_total_length_and_hales_perimeter(nx: int, ny: int) -> None:
    m = fm.honeycomb(nx, ny)
    s = np.sqrt(2 * A0 / (3 * np.sqrt(3)))
    # Films of a pointy-top patch: first row 5 nx + 1, each further row 3 nx + 2 more.
    n_films = 5 * nx + 1 + (ny - 1) * (3 * nx + 2)
    assert energy.total_length(m) == pytest.approx(n_films * s, rel=1e-12)
    per = energy.bubble_perimeters(m)
    interior = [b.id for b in m.bubbles() if not b.on_boundary]
    # Hales: the hexagon's perimeter 2 sqrt(2) 3^(1/4) sqrt(A), each film shared in halves.
    assert np.allclose(per[interior], 2 * np.sqrt(2) * 3**0.25 * np.sqrt(A0), rtol=1e-12)
    assert np.allclose(per, 6 * s, rtol=1e-12)


def test_double_bubble_from_two_squares() -> None:
    m = fm.from_polygons([[(0, 0), (1, 0), (1, 1), (0, 1)], [(1, 0), (2, 0), (2, 1), (1, 1)]])
    # Each outer boundary became one circular arc over the unit chord x = 1 holding area 1:
    # segment area R^2 (2t - sin 2t) / 2 = 1 with chord 2 R sin t = 1.
    t = brentq(lambda t: (2 * t - np.sin(2 * t)) / (8 * np.sin(t) ** 2) - 1.0, 0.1, np.pi - 1e-9)
    R = 1 / (2 * np.sin(t))
    expected = 2 * (2 * R * t) + 1.0
    assert energy.total_length(m) == pytest.approx(expected, rel=1e-12)
    assert np.allclose(energy.bubble_perimeters(m), 2 * R * t + 1.0, rtol=1e-12)
    lam, g = 0.05, 1e-3
    assert energy.energy(m, lam) == pytest.approx(lam * m.gap * expected, rel=1e-12)
    assert energy.energy(m, lam, gap=g) == pytest.approx(lam * g * expected, rel=1e-12)
    assert energy.energy(m, lam, gap=1.0) == pytest.approx(lam * expected, rel=1e-12)


@pytest.mark.parametrize("k", [2, 3, 5])
def test_circle_from_arcs(k: int) -> None:
    rho = 2.5e-3
    m = _circle(rho, k=k)
    assert energy.total_length(m) == pytest.approx(2 * np.pi * rho, rel=1e-12)
    assert energy.bubble_perimeters(m)[0] == pytest.approx(2 * np.pi * rho, rel=1e-12)
    assert m.bubble_areas()[0] == pytest.approx(np.pi * rho**2, rel=1e-12)


def test_energy_refuses_nonfinite() -> None:
    with pytest.raises(ValueError, match="finite"):
        energy.energy(fm.honeycomb(1, 1), float("nan"))


def _big_triangle() -> fm.FoamMesh:
    """One triangular bubble of side 10: near the middle of a side only that straight film is in reach."""
    xy = np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 5 * np.sqrt(3)]])
    return fm.FoamMesh.from_cycles(xy, [[0, 1, 2]])


def test_local_map_of_a_straight_film_is_the_chord() -> None:
    m = _big_triangle()
    r = 0.5
    d = np.linspace(-0.7, 0.7, 57)
    x = np.array([4.2, 5.0, 5.3])
    mp = energy.local_energy_map(m, r, grid=(x, d), normalize="none")
    chord = 2 * np.sqrt(np.clip(r**2 - d**2, 0, None))
    assert np.allclose(mp.length, chord[:, None], rtol=1e-12, atol=1e-14)
    assert np.array_equal(mp.values, mp.length)
    # Near the film's end the disk also holds part of the neighbouring film (at 60 degrees).
    end = energy.local_energy_map(m, r, grid=(np.array([0.0]), np.array([0.0])), normalize="none")
    assert end.length[0, 0] == pytest.approx(2 * r, rel=1e-12)


def test_local_map_of_a_circle_is_the_arc_inside_the_disk() -> None:
    rho = 1.0
    m = _circle(rho, k=3)
    r = 0.6
    D = np.linspace(0.0, 2.0, 37)  # avoids the tangent disks (D = 0.4, 1.6), where a length is ~sqrt(eps)
    mp = energy.local_energy_map(m, r, grid=(D, np.array([0.0])), normalize="none")
    # Circle-circle: arc of the foam circle within r of a point at distance D from its centre.
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_a = (rho**2 + D**2 - r**2) / (2 * rho * D)
    alpha = np.where(cos_a <= -1, np.pi, np.where(cos_a >= 1, 0.0, np.arccos(np.clip(cos_a, -1, 1))))
    alpha[D == 0] = 0.0 if r < rho else np.pi
    assert np.allclose(mp.length[0], 2 * rho * alpha, rtol=1e-10, atol=1e-12)
    # A disk centred on the circle holds the arc 4 rho asin(r / (2 rho)), wherever it sits on it.
    phi = np.linspace(0, 2 * np.pi, 13)[:-1]
    on = [
        energy.local_energy_map(m, r, grid=(np.array([np.cos(p)]), np.array([np.sin(p)])), normalize="none")
        for p in phi
    ]
    assert np.allclose([o.length[0, 0] for o in on], 4 * rho * np.arcsin(r / (2 * rho)), rtol=1e-9)
    big = energy.local_energy_map(m, 1.5, grid=(np.array([0.0, 0.4]), np.array([0.0])), normalize="none")
    assert np.allclose(big.length, 2 * np.pi * rho, rtol=1e-12)


def test_local_map_translation_invariant() -> None:
    m = fm.voronoi_foam(40, seed=9, boundary="free")
    shift = np.array([0.0123, -0.0457])
    moved = m.copy()
    moved.xy = moved.xy + shift
    r = energy.default_radius(m) / 2
    a = energy.local_energy_map(m, r, resolution=40, normalize="none")
    b = energy.local_energy_map(moved, r, grid=(a.x + shift[0], a.y + shift[1]), normalize="none")
    assert np.allclose(a.length, b.length, rtol=1e-9, atol=1e-12 * a.length.max())
    # Normalisation: min-max spans [0, 1]; mean averages to 1; density is length per disk area.
    mm = energy.local_energy_map(m, r, grid=(a.x, a.y))
    assert mm.normalize == "minmax" and mm.values.min() == 0.0 and mm.values.max() == 1.0
    mean = energy.local_energy_map(m, r, grid=(a.x, a.y), normalize="mean")
    assert mean.values.mean() == pytest.approx(1.0, rel=1e-12)
    dens = energy.local_energy_map(m, r, grid=(a.x, a.y), normalize="density")
    assert np.allclose(dens.values, a.length / (np.pi * r**2), rtol=1e-14)


def test_local_map_integrates_to_pi_r2_times_length() -> None:
    # Fubini: every film element is counted at the points within r of it, an area pi r^2.
    m = fm.voronoi_foam(25, seed=4, boundary="free")
    r = energy.default_radius(m) / 3
    p = m.xy[m.vertex_ids()]
    pad = r + float(np.abs(m.height).max()) + 1e-4
    x = np.linspace(p[:, 0].min() - pad, p[:, 0].max() + pad, 500)
    y = np.linspace(p[:, 1].min() - pad, p[:, 1].max() + pad, 500)
    mp = energy.local_energy_map(m, r, grid=(x, y), normalize="none")
    integral = mp.length.sum() * (x[1] - x[0]) * (y[1] - y[0])
    assert integral == pytest.approx(np.pi * r**2 * energy.total_length(m), rel=2e-3)


def test_local_map_defaults_and_refusals(tmp_path: Path) -> None:
    m = fm.voronoi_foam(30, seed=1)
    mp = energy.local_energy_map(m, resolution=32)
    # Default radius: three mean bubble diameters, as in the paper.
    assert mp.radius == pytest.approx(3 * np.sqrt(4 * np.nanmean(m.bubble_areas()) / np.pi), rel=1e-12)
    assert max(mp.values.shape) == 32 and mp.values.shape == (mp.y.size, mp.x.size)
    assert np.allclose(np.diff(mp.x), mp.x[1] - mp.x[0]) and mp.x[1] - mp.x[0] == pytest.approx(mp.y[1] - mp.y[0])
    png = tmp_path / "map.png"
    mp.plot(mesh=m, path=str(png))
    assert png.stat().st_size > 1000
    with pytest.raises(ValueError, match="normalize"):
        energy.local_energy_map(m, 1e-3, normalize="max")
    with pytest.raises(ValueError, match="radius"):
        energy.local_energy_map(m, -1.0)
    with pytest.raises(ValueError, match="increasing"):
        energy.local_energy_map(m, 1e-3, grid=(np.array([1.0, 0.0]), np.array([0.0])))


@example(rho=0.25, r=1.0, dist=5e-324, ang=0.0, k=2)  # a subnormal distance: the centred circle
@settings(max_examples=60, deadline=None)
@given(
    rho=st.floats(0.2, 5.0),
    r=st.floats(0.05, 8.0),
    dist=st.floats(0.0, 12.0),
    ang=st.floats(0.0, 2 * np.pi),
    k=st.integers(2, 6),
)
def test_property_circle_in_disk_closed_form(rho: float, r: float, dist: float, ang: float, k: int) -> None:
    # The foam circle (k arcs, radius rho) inside a disk of radius r whose centre is dist away:
    # arc 2 rho alpha with cos(alpha) = (rho^2 + D^2 - r^2) / (2 rho D).
    # Tangent disks are ill-conditioned (a length ~ sqrt of the rounding error): keep away from them.
    assume(min(abs(abs(dist - rho) - r), abs(dist + rho - r)) > 1e-6 * rho)
    m = _circle(rho, k=k)
    p = dist * np.array([np.cos(ang), np.sin(ang)])
    got = energy.local_energy_map(m, r, grid=(p[:1], p[1:]), normalize="none").length[0, 0]
    if dist < 1e-9 * rho:  # (sub)normal distances: the centred circle, without dividing by ~0
        expected = 2 * np.pi * rho if r > rho else 0.0
    else:
        c = (rho**2 + dist**2 - r**2) / (2 * rho * dist)
        expected = 2 * rho * float(np.arccos(np.clip(c, -1.0, 1.0)))
    assert abs(got - expected) <= 1e-9 * rho
