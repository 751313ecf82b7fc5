"""A hand-made foam in a container: the wall holds the relaxed foam's outline, the inside is at equilibrium.

``initial_foam(..., "polydisperse", boundary="pinned")`` relaxes the log-normal areas as a free cluster,
pins every outer vertex where it stands (:func:`solvers.dynamics.initial.pin_outline`) and relaxes again.
Independent truths: every vertex on the outside is pinned and no other one is, at the free cluster's outline
exactly; every bubble at its drawn target area (the log-normal draw of its id); Plateau's 120 degrees at every
unpinned vertex and Laplace's law on every film; and the container holds: a bubble inflated at fixed areas
moves no pinned vertex by a single bit (where the same change moves a free cluster's outline).
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params
from solvers.dynamics.initial import initial_foam, pin_outline
from solvers.dynamics.relax import laplace_residuals, relax

N, SEED, CV = 40, 3, 0.8


def _targets():
    """The builder's law: bubble i of the Poisson-Voronoi disk in its seeds' order gets the i-th log-normal
    draw, the total kept, and keeps it when the foam is renumbered along the Hilbert curve."""
    m = fm.voronoi_foam(N, seed=SEED, shape="disk", boundary="free", lloyd=0, numbering="seeds")
    a = m.bubble_areas()[m.bubble_ids()]
    s2 = np.log1p(CV**2)
    w = np.random.default_rng([SEED, 1]).lognormal(-s2 / 2, np.sqrt(s2), a.size)
    new = fm.order.renumber(m)["bubble"][m.bubble_ids()]
    out = np.empty(a.size)
    out[new] = a.sum() * w / w.sum()
    return out


def _outer(m):
    live = m.he_origin >= 0
    return np.unique(m.he_origin[live & m.exterior[np.maximum(m.he_bubble, 0)]])


def _equilibrium(m, p):
    ang = np.degrees(m.vertex_angles())[~m.pinned & (m.v_halfedge >= 0)]
    assert np.nanmax(np.abs(ang - 120)) < 1e-6
    r = np.sqrt(np.mean(m.bubble_areas()[m.bubble_ids()]) / np.pi)
    assert np.nanmax(np.abs(laplace_residuals(m, p))) < 1e-6 * p.tension / r


@pytest.fixture(scope="module")
def foams():
    return initial_foam(N, "polydisperse", seed=SEED, area_cv=CV), initial_foam(
        N, "polydisperse", seed=SEED, area_cv=CV, boundary="pinned"
    )


def test_the_container_is_the_relaxed_outline_and_the_inside_at_equilibrium(foams):
    free, box = foams
    p = Params()
    box.check(geometry=True)
    assert box.boundary == "pinned"
    outer = _outer(box)
    np.testing.assert_array_equal(np.flatnonzero(box.pinned), outer)  # the outside's vertices, and only those
    np.testing.assert_array_equal(outer, _outer(free))
    np.testing.assert_array_equal(box.xy[outer], free.xy[outer])  # where the free cluster put them, to the bit
    a = box.bubble_areas()[box.bubble_ids()]
    np.testing.assert_allclose(a, _targets(), rtol=1e-8)
    _equilibrium(box, p)


def test_the_wall_holds_when_a_bubble_grows(foams):
    free, box = foams
    p = Params()
    c = box.bubble_centroids()[box.bubble_ids()]
    b = int(box.bubble_ids()[np.argmin(np.hypot(*(c - c.mean(0)).T))])  # the central bubble
    moved = {}
    for name, m in (("free", free.copy()), ("pinned", box.copy())):
        outer = _outer(m)
        xy0 = m.xy[outer].copy()
        target = m.bubble_areas()
        target[b] *= 1.5
        relax(m, p, areas=target)
        m.check(geometry=True)
        np.testing.assert_allclose(m.bubble_areas()[m.bubble_ids()], target[m.bubble_ids()], rtol=1e-8)
        _equilibrium(m, p)
        moved[name] = float(np.abs(m.xy[outer] - xy0).max())
    assert moved["pinned"] == 0.0
    assert moved["free"] > 1e-6  # the same growth pushes a free outline out (m)


def test_pinning_twice_is_refused_and_changes_nothing(foams):
    _, box = foams
    m = box.copy()
    with pytest.raises(ValueError, match="pin_outline: needs a free cluster"):
        pin_outline(m)
    np.testing.assert_array_equal(m.pinned, box.pinned)
    assert m.boundary == "pinned"
