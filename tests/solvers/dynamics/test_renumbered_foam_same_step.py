"""A foam renumbered (its vertices, films and bubbles permuted) moves as the same foam.

Independent truth: a permutation of the ids is no change of the physics. A relaxed
free cluster and the same cluster with its ids scattered at random give the same
rates, energies and pressures up to the permutation, and the same driven run: the
central bubble inflated to five times its volume over 2 s, with the same T1s (the
same films, at the same times) and the same final positions, heights and areas.
"""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import foammesh as fm
from foammesh import order
from solvers import Params, RampHold, relax
from solvers.dynamics.drive import Drive
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.simulation import central_bubble
from solvers.dynamics.system import FoamSystem


@pytest.fixture(scope="module")
def pair():
    m = fm.voronoi_foam(40, seed=8, boundary="free", lloyd=2)
    assert relax(m).converged
    rng = np.random.default_rng(11)
    nb = m.n_bubble_slots
    maps = {
        "vertex": rng.permutation(m.n_vertices),
        "film": rng.permutation(m.n_films),
        "bubble": np.r_[rng.permutation(nb), np.arange(nb, m.b_halfedge.size)],
    }
    r = m.copy()
    order.renumber(r, maps)
    return m, r, maps


def state_map(m, maps):
    """Index array ``p`` with ``y_renumbered[p] == y_original`` over the state (x, y per vertex, then heights)."""
    v, f = maps["vertex"], maps["film"]
    nv = m.n_vertices
    return np.r_[np.column_stack([2 * v, 2 * v + 1]).ravel(), 2 * nv + f]


def test_same_rates_energy_and_pressures(pair):
    m, r, maps = pair
    m, r = m.copy(), r.copy()
    m.height[m.film_ids()] *= 1.3  # off the minimum, so the rates are not zero
    r.height[maps["film"]] = m.height
    p = state_map(m, maps)
    sm, sr = FoamSystem(m, Params()), FoamSystem(r, Params())
    ym, yr = sm.state(), sr.state()
    np.testing.assert_array_equal(yr[p], ym)
    fm_, fr = sm.rate(0.0, ym), sr.rate(0.0, yr)
    assert np.abs(fm_).max() > 0
    np.testing.assert_allclose(fr[p], fm_, rtol=1e-10, atol=1e-12 * np.abs(fm_).max())
    assert fm.energy.energy(r, 0.03) == pytest.approx(fm.energy.energy(m, 0.03), rel=1e-13)
    b = maps["bubble"][: m.n_bubble_slots]
    np.testing.assert_allclose(r.bubble_pressures()[b], m.bubble_pressures(), rtol=1e-13)


def driven(m):
    drive = Drive(m, RampHold(period=8.0), [central_bubble(m)], fraction=4.0)
    log = []
    Evolver(m, Params(), drive.gas_at, on_t1=lambda ev, t: log.append((t, ev.film))).advance(0.0, 2.0)
    return log


def test_same_driven_run_and_t1s(pair):
    m, r, maps = pair
    m, r = m.copy(), r.copy()
    b = maps["bubble"]
    assert b[central_bubble(m)] == central_bubble(r)
    log_m, log_r = driven(m), driven(r)
    assert len(log_m) >= 1  # the inflation flips a film
    assert [int(maps["film"][f]) for _, f in log_m] == [f for _, f in log_r]
    np.testing.assert_allclose([t for t, _ in log_r], [t for t, _ in log_m], rtol=1e-6)
    # A T1 keeps its film's two vertex ids but which end goes where follows the half-edges' labels:
    # compare the foams as geometry, vertices matched by position and films by the bubbles they part.
    d = np.sqrt(np.nanmean(m.bubble_areas()))
    dist, _ = cKDTree(r.xy).query(m.xy)
    assert dist.max() < 1e-6 * d
    nb = m.n_bubble_slots
    np.testing.assert_allclose(r.bubble_areas()[b[:nb]], m.bubble_areas(), rtol=1e-6)
    fr, fo = films_by_faces(r), films_by_faces(m, b)
    assert fr.keys() == fo.keys()  # the same neighbours: the same topology after the T1s
    for k in fo:
        np.testing.assert_allclose(fr[k], fo[k], rtol=0, atol=1e-6 * d)
    r.check(geometry=True)


def films_by_faces(m, b=None):
    """``{(face, face): arc lengths}`` of the live films, faces renamed by ``b`` (exterior as -1)."""
    nb = m.n_bubble_slots
    faces = m.he_bubble.reshape(-1, 2)
    if b is not None:
        faces = b[faces]
    faces = np.where(faces >= nb, -1, faces)
    out = {}
    for f, length in zip(m.film_ids(), m.film_lengths()[m.film_ids()], strict=True):
        out.setdefault(tuple(sorted(faces[f].tolist())), []).append(float(length))
    return {k: sorted(v) for k, v in sorted(out.items())}
