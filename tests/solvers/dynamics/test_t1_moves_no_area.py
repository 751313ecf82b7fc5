"""A T1 moves films, not gas: after the flip and :func:`restore_areas`, the four faces around the
film have their areas back and so has every other bubble (the T1 moves area only inside the union
of the four faces, so films among the four and their neighbours, held at their areas, suffice);
no film farther away bends, and the bends stay a small fraction of the chords."""

import numpy as np
import pytest

import foammesh as fm
from solvers import relax
from solvers.dynamics.conserve import restore_areas


@pytest.fixture(scope="module")
def relaxed():
    m = fm.voronoi_foam(60, seed=3, boundary="free", lloyd=1)
    m.set_gas_from_pressure()
    relax(m, method="continuation")
    return m


def _flip_and_restore(m, f):
    a0, h0, g0 = m.bubble_areas(), m.height.copy(), m.gas.copy()
    ev = m.t1(f, length=3e-4)
    nb = m.n_bubble_slots
    four = [b for b in (*ev.lost, *ev.gained) if b < nb]
    moved = np.abs(m.bubble_areas()[four] / a0[four] - 1).max()
    err = restore_areas(m, four, a0[four], within=(*ev.lost, *ev.gained))
    return ev, four, a0, h0, g0, moved, err


def _films_among(m, faces):
    f = np.flatnonzero(m.he_origin[0::2] >= 0)
    return f[np.isin(m.he_bubble[2 * f], faces) & np.isin(m.he_bubble[2 * f + 1], faces)]


@pytest.mark.parametrize("where", ["interior", "boundary"])
def test_t1_restores_the_four_and_leaves_every_other_bubble_alone(relaxed, where):
    m = relaxed.copy()
    nb = m.n_bubble_slots
    films = [int(f) for f in m.film_ids() if m.can_t1(f)]
    outside = [f for f in films if max(m.he_bubble[2 * f], m.he_bubble[2 * f + 1]) >= nb]
    inside = [f for f in films if f not in outside]
    # the shortest film of the kind (the dynamics flip films of ~0.1 mm)
    f = min(inside if where == "interior" else outside, key=lambda k: m.film_lengths()[k])
    ev, four, a0, h0, g0, moved, err = _flip_and_restore(m, f)
    assert moved > 1e-3  # the flip itself moves area (else this checks nothing)
    assert err < 1e-12
    a1 = m.bubble_areas()
    assert np.abs(a1[four] / a0[four] - 1).max() < 1e-12
    others = np.setdiff1d(np.flatnonzero(np.isfinite(a0)), four)
    assert np.abs(a1[others] / a0[others] - 1).max() < 1e-12  # no neighbour's pressure jumps
    assert np.array_equal(m.gas, g0)  # gas is never touched
    near = np.flatnonzero(np.isin(m.he_bubble[0::2], four) | np.isin(m.he_bubble[1::2], four))
    ring = set(m.he_bubble[2 * near].tolist()) | set(m.he_bubble[2 * near + 1].tolist()) | {*ev.lost, *ev.gained}
    bent = np.flatnonzero(m.height != h0)
    assert bent.size and set(bent) <= set(_films_among(m, sorted(ring)))
    # the bend is a fraction of the chord (films stay shallow arcs), not a re-shaping
    c = np.hypot(*(m.xy[m.he_origin[2 * bent + 1]] - m.xy[m.he_origin[2 * bent]]).T)
    # (the new film takes the largest: 0.09 of its chord inside, 0.22 on the boundary, where the
    # shortest film of this cluster is 1.7 mm, so the flip moves ~6x the area of a 0.1 mm one)
    assert np.abs((m.height[bent] - h0[bent]) / c).max() < 0.25
    m.check(geometry=True)
