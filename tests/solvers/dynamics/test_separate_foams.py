"""Several separate foams in one mesh relax and evolve as each would alone (they share only the outside)."""

import numpy as np
import pytest
from foamtesting import side_by_side, standard_double_bubble
from scipy.spatial.distance import pdist

import foammesh as fm
from solvers import Params, relax
from solvers.dynamics.evolve import Evolver


def square(x0, y0, w, h):
    return [(x0, y0), (x0 + w, y0), (x0 + w, y0 + h), (x0, y0 + h)]


def test_two_double_bubbles_relax_to_two_standard_double_bubbles():
    d = 5e-3
    polys = [square(0, 0, d, d), square(d, 0, d, d), square(4 * d, 0, d, d), square(5 * d, 0, 0.6 * d, 0.6 * d)]
    m = fm.from_polygons(polys, boundary="free")
    a0 = m.bubble_areas()
    assert relax(m, fixed="area").converged
    m.check(geometry=True)
    assert m.bubble_areas() == pytest.approx(a0, rel=1e-9)
    # each pair is a standard double bubble of its areas, apart from the other
    lengths = m.film_lengths()
    for pair in ([0, 1], [2, 3]):
        films = [f for f in m.film_ids() if set(m.he_bubble[2 * f : 2 * f + 2].tolist()) & set(pair)]
        assert len(films) == 3
        a = a0[pair]
        perimeter, _ = standard_double_bubble(a.max(), a.min())
        assert lengths[films].sum() == pytest.approx(perimeter, rel=1e-4)
    assert np.abs(np.degrees(m.vertex_angles()) - 120).max() < 0.1


def _shape(m, vertices, films):
    """What a free foam's equilibrium fixes, whatever its rigid motion: vertex distances, film lengths."""
    return pdist(m.xy[vertices]), m.film_lengths()[films]


def test_two_foams_relaxed_together_are_each_relaxed_alone():
    a = fm.voronoi_foam(40, seed=3, boundary="free")
    b = fm.voronoi_foam(40, seed=4, boundary="free")
    m = side_by_side(a, b, (0.05, 0.0))  # 0.05 m apart: they never meet
    for x in (m, a, b):
        assert relax(x).converged
    m.check(geometry=True)
    nv, nf = a.xy.shape[0], a.height.size
    for alone, vs, fs in (
        (a, np.arange(nv), np.arange(nf)),
        (b, nv + np.arange(b.xy.shape[0]), nf + np.arange(b.height.size)),
    ):
        d, length = _shape(m, vs, fs)
        d0, length0 = _shape(alone, np.arange(alone.xy.shape[0]), np.arange(alone.height.size))
        assert d == pytest.approx(d0, rel=1e-9, abs=1e-12)
        assert length == pytest.approx(length0, rel=1e-9, abs=1e-12)


def test_a_bubble_of_one_foam_vanishes_by_t1s_and_a_t2_and_the_other_foam_stays():
    one = fm.voronoi_foam(30, seed=3, boundary="free", lloyd=1, numbering="seeds")
    relax(one, method="continuation")
    m = side_by_side(one, one, (0.05, 0.0))
    b = 26  # four-sided, inside the first foam
    assert m.bubble(b).n_sides == 4 and not m.bubble(b).on_boundary
    g0 = m.gas[b]
    nv, nf = one.xy.shape[0], one.height.size
    second = (nv + np.arange(nv), nf + np.arange(nf))
    before = _shape(m, *second)

    def gas_at(t, gas):
        gas[b] = g0 * max(1e-3, 1 - t / 4)

    t1s, t2s = [], []
    ev = Evolver(m, Params(), gas_at, on_t1=lambda e, t: t1s.append(e), on_t2=lambda e, t: t2s.append(e),
                 prescribed=[b])  # fmt: skip
    ev.advance(0.0, 5.0)
    assert len(t1s) >= 1 and [e.bubble for e in t2s] == [b]
    assert all(e.film < nf for e in t1s)  # the T1s are the first foam's
    m.check(geometry=True)
    assert m.n_bubbles == 2 * 30 - 1 and m.exterior_ids().size == 2
    # the second foam, at equilibrium and touched by nothing, keeps its shape
    d, length = _shape(m, *second)
    assert d == pytest.approx(before[0], rel=1e-6, abs=1e-10)
    assert length == pytest.approx(before[1], rel=1e-6, abs=1e-10)
