"""The film-local derivatives Newton's method uses are the derivatives of the arc geometry.

Independent truths: central differences of the arc length and segment area computed
by :mod:`foammesh.arcs` (the gradient), central differences of the gradient (the
complex-step Hessian), and the variational force model of
:mod:`solvers.dynamics.forces` (an independent kernel: minus the free energy's gradient).
"""

import numpy as np
import pytest

import foammesh as fm
from foammesh import arcs
from solvers import Params
from solvers.dynamics.forces import VARIATIONAL, forces
from solvers.dynamics.hessian import film_derivatives
from solvers.dynamics.newton_blocks import ScaledFoam


def arc_length_and_area(q):
    """Arc length and signed area (shoelace + segment) of one film from foammesh.arcs' factors."""
    xa, ya, xb, yb, h = q
    c = np.hypot(xb - xa, yb - ya)
    th = 2 * np.arctan2(2 * h, c)
    return c * arcs.length_factor(th), 0.5 * (xa * yb - xb * ya) + c * c * arcs.area_factor(th)


def derivatives(q):
    out = [np.zeros((1, 5)), np.zeros((1, 5)), np.zeros((1, 5, 5)), np.zeros((1, 5, 5))]
    film_derivatives(q[:4].reshape(2, 2).copy(), np.array([0, 1]), q[4:].copy(), np.array([0]), *out)
    return [o[0] for o in out]


@pytest.mark.parametrize("h", [0.0, 1e-3, 0.049, 0.051, 0.3, -0.9, 2.5])  # flat, series, both sides of its edge, bulged
def test_gradient_and_hessian_match_central_differences(h):
    q = np.array([0.1, 0.2, 1.1, 0.5, h])
    gl, gs, hl, hs = derivatives(q)
    e = 1e-6
    eye = np.eye(5)
    fd_g = np.array([[(arc_length_and_area(q + e * eye[j])[k] - arc_length_and_area(q - e * eye[j])[k]) / (2 * e)
                      for j in range(5)] for k in range(2)])  # fmt: skip
    fd_h = [np.array([(derivatives(q + e * eye[j])[k] - derivatives(q - e * eye[j])[k]) / (2 * e) for j in range(5)])
            for k in range(2)]  # fmt: skip
    assert np.abs(gl - fd_g[0]).max() < 1e-8 and np.abs(gs - fd_g[1]).max() < 1e-8
    assert np.abs(hl - fd_h[0].T).max() < 1e-8 and np.abs(hs - fd_h[1].T).max() < 1e-8
    assert np.abs(hl - hl.T).max() < 1e-12 and np.abs(hs - hs.T).max() < 1e-12  # exact to round-off


@pytest.mark.parametrize("boundary", ["pinned", "free"])
def test_assembled_gradient_is_minus_the_variational_forces(boundary):
    m = fm.voronoi_foam(20, seed=5, boundary=boundary)
    m.height[m.film_ids()] = 3e-4 * np.sin(np.arange(m.film_ids().size))  # curved films
    m.gas[: m.n_bubble_slots] *= 1.0 + 1e-3 * np.cos(np.arange(m.n_bubble_slots))  # unequal pressures
    p = Params(model="variational")
    foam = ScaledFoam(m, p, np.zeros(2), 1.0, None)  # unscaled: l0 = 1, no shift
    grad = foam.assemble(np.zeros(foam.lay.nb))[0] * p.tension * p.gap  # N
    nv, nf = m.xy.shape[0], m.height.size
    fxy, fh = np.zeros((nv, 2)), np.zeros(nf)
    nfc = m.b_halfedge.size
    forces(m.xy, m.he_origin, m.he_bubble, m.height, m.b_halfedge, m.exterior, m.pinned, m.gas, p.tension, p.gap,
           p.gamma, p.p_ext, VARIATIONAL, fxy, fh, np.zeros(nf), np.zeros(nf), np.zeros(nfc), np.zeros(nfc))  # fmt: skip
    lay = foam.lay
    expect = np.r_[-fxy[lay.free].ravel(), -fh[lay.films]]
    assert np.abs(grad - expect).max() <= 1e-9 * np.abs(expect).max()
