"""Side statistics of a coarsening foam on foams whose counts are known exactly.

A honeycomb has only six-sided interior bubbles (mu2 = 0, m(6) = 6). One T1 on an interior
film of it makes the 5-7-5-7 quartet: the two bubbles that lose the film have five sides,
each with the two seven-sided ones and three hexagons around it, so m(5) = (7 + 7 + 3 * 6) / 5;
each seven-sided one has both fives, the other seven and four hexagons.
"""

import numpy as np
import pytest

import foammesh as fm
from analysis.measure.coarsening import aboav_weaire, frame_sides, lewis, side_distribution
from foammesh.trajectory import Trajectory


def _traj(mesh):
    return Trajectory.from_meshes([mesh], [0.0])


def test_honeycomb_interior_is_all_hexagons():
    mesh = fm.honeycomb(7, 7)
    tr = _traj(mesh)
    sides, inner, _ = frame_sides(tr, 0)
    assert inner.sum() == 5 * 5
    d = side_distribution(sides[inner])
    assert d["p"] == {6: 1.0} and d["mu2"] == 0.0
    aw = aboav_weaire(tr, 0)
    assert aw["n"] == [6] and aw["m"] == [6.0]
    assert lewis(tr, 0)["ratio"] == pytest.approx([1.0])


def test_one_t1_makes_the_5757_quartet():
    mesh = fm.honeycomb(9, 9)
    c = mesh.bubble_centroids()
    centre = int(np.argmin(np.hypot(*(c - c.mean(0)).T)))
    film = next(int(h >> 1) for h in mesh.bubble(centre).halfedges() if mesh.can_t1(int(h >> 1)))
    ev = mesh.t1(film)
    tr = _traj(mesh)
    sides, inner, _ = frame_sides(tr, 0)
    assert list(sides[list(ev.lost)]) == [5, 5] and list(sides[list(ev.gained)]) == [7, 7]
    d = side_distribution(sides[inner])
    n_in = int(inner.sum())
    assert d["p"][5] == pytest.approx(2 / n_in) and d["p"][7] == pytest.approx(2 / n_in)
    assert d["mu2"] == pytest.approx(4 / n_in)
    aw = aboav_weaire(tr, 0)
    m = dict(zip(aw["n"], aw["m"], strict=True))
    assert m[5] == pytest.approx((7 + 7 + 3 * 6) / 5)
    assert m[7] == pytest.approx((5 + 5 + 7 + 4 * 6) / 7)  # the two sevens now share the flipped film
