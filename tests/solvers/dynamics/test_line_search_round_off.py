"""A Newton step whose predicted fall is below the energy's round-off is kept unless the energy rises beyond it.

Independent truths: the step's directional derivative ``grad Phi . dq`` (the exact
first-order change of ``Phi``, negative for a descent direction) and ``Phi``'s
round-off ``1e-13 (1 + total length)`` (a sum of ~10^2 film lengths each known to a few
ulps). Near convergence the step's fall ``~ |grad Phi . dq| / 2`` can be far below that
round-off while the forces are still above 1e-6 film tensions (stiff gas, or 10^4
bubbles): the old rule, which excused a rise only below forces of 1e-6, then halved the
step until nothing was left and Newton ran into its iteration limit. Newton and the
coarsening predictor share the rule (``solvers.dynamics.newton_blocks.accepts``).
"""

import functools

import numpy as np

import foammesh as fm
from solvers import Params
from solvers.dynamics.newton import minimise
from solvers.dynamics.newton_blocks import NewtonResult, ScaledFoam, accepts, newton_step, round_off
from solvers.dynamics.relax import relax


@functools.cache
def equilibrium():
    m = fm.voronoi_foam(40, seed=3, boundary="free", bubble_diameter=0.5)  # 0.5 m bubbles: stiff gas
    relax(m, Params())
    return m


def near_equilibrium():
    """The equilibrium with every bubble's gas changed by ~3e-12: forces of ~4e-6 film tensions."""
    m = equilibrium().copy()
    b = m.bubble_ids()
    m.gas[b] *= 1 + 3e-12 * np.sin(7.0 * np.arange(b.size))
    return m


def test_a_step_below_round_off_is_kept():
    m = near_equilibrium()
    p = Params()
    bub = m.bubble_ids()
    l0 = float(np.sqrt(np.nanmean(m.bubble_areas()[bub])))
    foam = ScaledFoam(m, p, np.nanmean(m.xy[m.vertex_ids()], axis=0), l0, None)
    mu = np.zeros(foam.lay.nb)
    grad, data, area, _, d2 = foam.assemble(mu)
    step = newton_step(foam.lay, data, grad, d2, 0.0, foam.X, NewtonResult())
    assert step is not None
    dq, gdq, _ = step
    slope = float(grad @ dq)
    length0, _ = foam.values(foam.X, foam.H)
    noise = round_off(length0)
    gmax = float(np.abs(grad).max())
    assert gmax > 1e-6  # forces above the old rule's bound ...
    assert -noise <= slope < 0  # ... a descent direction whose predicted fall is below the round-off
    _, _, length1, area1 = foam.trial(dq, 1.0, area + gdq)
    dphi = float(np.sum(length1 - length0)) + foam.dpsi(area, area1, mu)
    assert abs(dphi) <= noise  # the step's change of Phi cannot be told from zero
    assert accepts(dphi, slope, 1.0, noise, True, armijo=1e-4)
    # Whatever sign the round-off gives the change: a rise within the round-off is kept on the first trial
    # (the old rule, Armijo's test alone at these forces, refused it) ...
    for rise in (0.5 * noise, noise):
        assert accepts(rise, slope, 1.0, noise, True, armijo=1e-4)
        assert accepts(rise, slope, 1.0, noise, True)  # the predictor's form (any fall)
    # ... but not on a later, shortened trial, nor beyond the round-off, nor for a step that should show a fall.
    assert not accepts(0.5 * noise, slope, 0.5, noise, False, armijo=1e-4)
    assert not accepts(2.0 * noise, slope, 1.0, noise, True, armijo=1e-4)
    assert not accepts(0.5 * noise, -10.0 * noise, 1.0, noise, True, armijo=1e-4)
    assert accepts(-10.0 * noise, -100.0 * noise, 1.0, noise, False, armijo=1e-4)


def test_newton_converges_from_a_state_below_round_off():
    m = near_equilibrium()
    r = minimise(m, Params(), max_iter=10)
    assert r.converged and r.iterations <= 2
