"""An equilibrium moved rigidly anywhere is still an equilibrium: relaxing it again stops at once.

Translation and rotation invariance of the energy (an independent truth): a relaxed foam
shifted far from the origin, or rotated, is at equilibrium to round-off, so Newton's
relaxation must take it as converged within an iteration or two and leave its film
length as it was. The foam is a long free strip (3 x 240 bubbles, ~250 bubble sizes
long): the round-off of the gradient's gas terms ``p dA/dx`` grows with the foam's extent
in bubble sizes (the coordinates in them), and a stop test whose round-off floor did not
grow with it (the former fixed ``64 ulps x p``) chased that round-off here for 8 to 28
iterations per call (measured; on 10^5 bubbles to the iteration limit).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import Voronoi

import foammesh as fm
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax


def strip_polygons(rows: int, cols: int, diameter: float = 5e-3, jitter: float = 0.2, seed: int = 0) -> list:
    """Voronoi cells of a ``rows x cols`` patch of a hexagonal lattice, seeds moved by ``jitter`` spacings (m)."""
    s = np.sqrt(2 * (np.pi * diameter**2 / 4) / np.sqrt(3))  # a hexagon of the disk's area
    i, j = np.meshgrid(np.arange(-3, cols + 3), np.arange(-3, rows + 3))
    p = np.column_stack([(i + 0.5 * (j % 2)).ravel(), (np.sqrt(3) / 2 * j).ravel()]) * s
    ang = np.random.default_rng(seed).uniform(0, 2 * np.pi, len(p))
    p += jitter * s * np.column_stack([np.cos(ang), np.sin(ang)])
    vor = Voronoi(p)
    keep = np.flatnonzero(((i >= 0) & (i < cols) & (j >= 0) & (j < rows)).ravel())
    return [vor.vertices[vor.regions[vor.point_region[q]]] for q in keep]


@pytest.fixture(scope="module")
def relaxed():
    m = fm.from_polygons(strip_polygons(3, 240), boundary="free")
    rep = relax(m)
    assert rep.converged
    return m


def _rotate(xy: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return xy @ np.array([[c, s], [-s, c]])


@pytest.mark.parametrize(
    "move",
    [
        lambda xy: xy,
        lambda xy: xy + np.array([1.0, 0.5]),  # a metre away: ~200 bubble sizes
        lambda xy: xy + np.array([100.0, -30.0]),  # far from the origin
        lambda xy: _rotate(xy, np.pi / 6),
    ],
    ids=["in-place", "shifted-1m", "shifted-100m", "rotated-30deg"],
)
def test_a_moved_equilibrium_stops_at_once_with_the_same_length(relaxed, move):
    m = relaxed.copy()
    live = m.vertex_ids()
    m.xy[live] = move(m.xy[live])
    length = m.total_film_length()
    rep = relax(m, Params(), max_iter=40)
    assert rep.converged
    assert rep.newton_iterations <= 3
    assert rep.t1_count == 0
    assert abs(m.total_film_length() - length) <= 1e-12 * length
    assert rep.max_angle_error_deg < 1e-6
    assert rep.max_laplace_error < 1e-5
