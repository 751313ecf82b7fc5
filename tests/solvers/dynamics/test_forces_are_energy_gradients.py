"""Forces are minus the gradient of the free energy; tensions of lambda g L, pressures the work of P dV."""

import numpy as np
import pytest

import foammesh as fm
from foammesh import arcs
from solvers.dynamics.forces import PAPER, VARIATIONAL, forces, free_energy, tension_forces
from solvers.dynamics.params import Params


@pytest.fixture(scope="module")
def foam():
    m = fm.voronoi_foam(30, seed=3, boundary="free", numbering="seeds")
    rng = np.random.default_rng(0)
    c = m.film_arcs()[0]
    m.height[:] = rng.normal(0, 0.15, m.height.size) * c  # curved films, both signs
    m.gas[: m.n_bubble_slots] *= 1 + 1e-3 * rng.normal(size=m.n_bubble_slots)
    return m


def _eval(m, p, model, xy=None, h=None):
    xy = m.xy if xy is None else xy
    h = m.height if h is None else h
    fxy = np.zeros_like(m.xy)
    fh = np.zeros(m.height.size)
    n = m.b_halfedge.size
    out = [fxy, fh, np.zeros(m.height.size), np.zeros(m.height.size), np.zeros(n), np.zeros(n)]
    forces(xy, m.he_origin, m.he_bubble, h, m.b_halfedge, m.exterior, m.pinned, m.gas, p.tension, p.gap, p.gamma,
           p.p_ext, model, *out)  # fmt: skip
    return out


def _energy(m, p, xy, h, tension=None, p_ext=None):
    return free_energy(xy, m.he_origin, m.he_bubble, h, m.b_halfedge, m.exterior, m.gas,
                       p.tension if tension is None else tension, p.gap, p.gamma, p.p_ext if p_ext is None else p_ext)  # fmt: skip


def _fd_grad(fun, m, eps=1e-9):
    gx = np.zeros_like(m.xy)
    for v in range(m.xy.shape[0]):
        for k in range(2):
            xp, xm = m.xy.copy(), m.xy.copy()
            xp[v, k] += eps
            xm[v, k] -= eps
            gx[v, k] = (fun(xp, m.height) - fun(xm, m.height)) / (2 * eps)
    gh = np.zeros(m.height.size)
    for f in range(m.height.size):
        hp, hm = m.height.copy(), m.height.copy()
        hp[f] += eps
        hm[f] -= eps
        gh[f] = (fun(m.xy, hp) - fun(m.xy, hm)) / (2 * eps)
    return gx, gh


@pytest.mark.parametrize("gamma", [1.0, 1.4])
def test_variational_forces_are_minus_energy_gradient(foam, gamma):
    p = Params(gamma=gamma)
    fxy, fh, *_ = _eval(foam, p, VARIATIONAL)
    gx, gh = _fd_grad(lambda x, h: _energy(foam, p, x, h), foam)
    scale = np.abs(fh).max()
    assert np.abs(fxy + gx).max() < 1e-5 * scale
    assert np.abs(fh + gh).max() < 1e-5 * scale


def test_tension_forces_are_minus_gradient_of_lambda_g_length(foam):
    p = Params()
    fxy = np.zeros_like(foam.xy)
    fh = np.zeros(foam.height.size)
    tension_forces(foam.xy, foam.he_origin, foam.height, p.tension, p.gap, VARIATIONAL, fxy, fh)

    def lam_g_length(x, h):
        return p.tension * p.gap * arcs.film_arcs(x, foam.he_origin, h)[2].sum()

    gx, gh = _fd_grad(lam_g_length, foam, eps=1e-8)
    scale = p.tension * p.gap
    assert np.abs(fxy + gx).max() < 1e-5 * scale
    assert np.abs(fh + gh).max() < 1e-5 * scale


def test_pressure_forces_are_the_work_of_p_dv(foam):
    """Total minus tension = sum over faces of P g dA/dq (exterior at p_ext), areas by finite differences."""
    p = Params()
    fxy, fh, _, _, _, pressure = _eval(foam, p, VARIATIONAL)
    txy = np.zeros_like(foam.xy)
    th = np.zeros(foam.height.size)
    tension_forces(foam.xy, foam.he_origin, foam.height, p.tension, p.gap, VARIATIONAL, txy, th)
    nfc = foam.b_halfedge.size

    def work(x, h):
        a = arcs.face_areas(x, foam.he_origin, foam.he_bubble, h, nfc)
        return float(p.gap * (pressure * a).sum())  # pressures frozen: the virtual work P dV

    gx, gh = _fd_grad(work, foam, eps=1e-8)
    scale = np.abs(fh).max()
    assert np.abs(fxy - txy - gx).max() < 1e-6 * scale
    assert np.abs(fh - th - gh).max() < 1e-6 * scale


def test_paper_forces_are_tangents_and_chord_pressure(foam):
    """Paper model: vertex force lambda g sum of arc tangents; film g [dP c - 8 lambda c h / (c^2 + 4 h^2)]."""
    p = Params()
    fxy, fh, chord, _, _, pressure = _eval(foam, p, PAPER)
    t = arcs.halfedge_tangents(foam.xy, foam.he_origin, foam.height)
    expect = np.zeros_like(foam.xy)
    np.add.at(expect, foam.he_origin, p.tension * p.gap * t)
    assert np.allclose(fxy, expect, rtol=0, atol=1e-12 * p.tension * p.gap)
    c, h = chord, foam.height
    dp = pressure[foam.he_bubble[0::2]] - pressure[foam.he_bubble[1::2]]
    assert np.allclose(fh, p.gap * (dp * c - 8 * p.tension * c * h / (c**2 + 4 * h**2)), rtol=1e-12, atol=0)


def test_straight_films_paper_tension_equals_length_gradient():
    """For straight films the tangents are the chords, so the paper's vertex tensions are -grad(lambda g L)."""
    m = fm.voronoi_foam(20, seed=5, boundary="free")
    m.height[:] = 0.0
    p = Params()
    a = [np.zeros_like(m.xy), np.zeros(m.height.size)]
    b = [np.zeros_like(m.xy), np.zeros(m.height.size)]
    tension_forces(m.xy, m.he_origin, m.height, p.tension, p.gap, PAPER, *a)
    tension_forces(m.xy, m.he_origin, m.height, p.tension, p.gap, VARIATIONAL, *b)
    assert np.allclose(a[0], b[0], atol=1e-15)
