"""Eliminating the arc heights (a film-local Schur complement) gives Newton's step and inertia of the full matrix.

Independent truths: the dense solve of the whole augmented matrix ``K`` (numpy's LU),
its residual, and the signs of its eigenvalues (Sylvester's law of inertia), on free and
pinned foams off a minimum, also with the heights' pivots pushed negative.
"""

import functools

import numpy as np
import pytest

import foammesh as fm
from solvers import Params
from solvers.dynamics.newton_blocks import ScaledFoam
from solvers.dynamics.pardiso import quiet_blas
from solvers.dynamics.relax import relax


@functools.cache
def minimum(boundary):
    m = fm.voronoi_foam(40, seed=3, boundary=boundary)
    relax(m, Params())  # a minimum: the reduced Hessian is positive definite there
    return m


def setup(boundary):
    m = minimum(boundary).copy()
    m.height[m.film_ids()] += 2e-9 * np.sin(np.arange(m.film_ids().size))  # and off it, films bent
    bub = m.bubble_ids()
    l0 = float(np.sqrt(np.nanmean(m.bubble_areas()[bub])))
    foam = ScaledFoam(m, Params(), np.nanmean(m.xy[m.vertex_ids()], axis=0), l0, None)
    grad, data, *_ = foam.assemble(np.zeros(foam.lay.nb))
    return foam.lay, grad, data


def dense(lay, data):
    k = np.zeros((lay.size, lay.size))
    rows = np.repeat(np.arange(lay.size), np.diff(lay.indptr))
    k[rows, lay.indices] = data
    return k + np.triu(k, 1).T


@pytest.mark.parametrize("boundary", ["free", "pinned"])
def test_eliminated_system_gives_the_full_systems_step(boundary):
    lay, grad, data = setup(boundary)
    assert lay.rptr.size - 1 == lay.size - lay.films.size  # the heights are out of the factored matrix
    rhs = np.r_[-grad, np.zeros(lay.nb)]
    rhs[lay.unit_rows] = 0.0
    x, ok = lay.solve(data, rhs)
    k = dense(lay, data)
    b = np.r_[np.zeros(lay.n), np.linspace(-1e-6, 1e-6, lay.nb)]  # as the area corrector's solves
    with quiet_blas():
        exact, exact_b = np.linalg.solve(k, np.column_stack([rhs, b])).T
    assert x is not None and ok
    assert np.abs(x - exact).max() <= 1e-9 * np.abs(exact).max()
    assert np.abs(k @ x - rhs).max() <= 1e-11 * np.abs(k).max() * np.abs(x).max()
    y = lay.resolve(b)
    assert y is not None
    assert np.abs(y - exact_b).max() <= 1e-9 * np.abs(y).max()


@pytest.mark.parametrize("boundary", ["free", "pinned"])
@pytest.mark.parametrize("shift", [0.0, -3.0, -30.0])
def test_inertia_counts_the_height_pivots(boundary, shift):
    lay, grad, data = setup(boundary)
    d = data.copy()
    d[lay.pos_d[lay.nx : lay.n]] += shift  # pushes heights' pivots below zero
    rhs = np.r_[-grad, np.zeros(lay.nb)]
    rhs[lay.unit_rows] = 0.0
    x, ok = lay.solve(d, rhs)
    with quiet_blas():  # one BLAS thread: a small dense matrix
        eig = np.linalg.eigvalsh(dense(lay, d))
    assert np.abs(eig).min() > 1e-6 * np.abs(eig).max()  # no zero eigenvalue: the inertia is well defined
    assert ok == (int(np.sum(eig < 0)) == lay.nb and int(np.sum(eig > 0)) == lay.n)
    if shift == 0.0:
        assert ok and x is not None  # near a minimum
    if shift == -30.0:
        assert not ok and np.any(lay._piv < 0)
    if (boundary, shift) == ("pinned", -3.0):
        # negative height pivots, yet K has the inertia of a minimum: only the Sylvester count tells
        assert ok and np.any(lay._piv < 0)
