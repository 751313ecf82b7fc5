"""Displacement about the active site: power-law exponents of synthetic radial fields, and the
potential-flow pathlines against a numerical integration of u_r = a a'/r."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analysis.measure.cycles import cycle_spans
from analysis.measure.displacement import (
    cycle_displacements,
    polar_parts,
    potential_flow_pathlines,
    power_law_fit,
    ramp_hold,
)


def _radial_field(p_exp, amp=0.3, nv=300, seed=0):
    rng = np.random.default_rng(seed)
    r = rng.uniform(2.0, 30.0, nv)
    th = rng.uniform(0, 2 * np.pi, nv)
    c = np.array([1.0, -2.0])
    x0 = c + np.stack([r * np.cos(th), r * np.sin(th)], 1)
    s = ramp_hold(np.arange(32.0), 32.0, 0.0, 1.0)
    u = amp * r**p_exp
    er = (x0 - c) / r[:, None]
    xy = x0[None] + s[:, None, None] * (u[:, None] * er)[None]
    return xy, c, r, u


@pytest.mark.parametrize("p_exp", [-1.0, -0.5, -2.0])
def test_exponent_of_radial_field(p_exp):
    xy, c, r, u = _radial_field(p_exp)
    d = cycle_displacements(xy, cycle_spans(np.zeros(len(xy), int)), c)
    np.testing.assert_allclose(d.r0[0], r)
    np.testing.assert_allclose(d.peak[0], u, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(d.peak_radial[0], u, rtol=1e-9, atol=1e-14)
    assert np.all(d.peak_tangential[0] < 1e-12)
    assert np.all(d.non_closing[0] < 1e-12)
    p, k, err = power_law_fit(d.r0, d.peak)
    assert p == pytest.approx(p_exp, abs=1e-7)
    assert k == pytest.approx(0.3, rel=1e-7)


def test_noisy_exponent_within_error():
    xy, c, r, u = _radial_field(-1.0, nv=500, seed=3)
    rng = np.random.default_rng(4)
    y = u * np.exp(rng.normal(0, 0.2, len(u)))
    p, _, err = power_law_fit(r, y)
    assert abs(p + 1.0) < 4 * err + 1e-3


def test_tangential_part_is_ccw_positive():
    ref = np.array([[1.0, 0.0], [0.0, 2.0]])
    u = np.array([[0.0, 0.1], [-0.1, 0.0]])  # both counter-clockwise
    ur, ut = polar_parts(u, ref, np.zeros(2))
    np.testing.assert_allclose(ur, 0.0, atol=1e-15)
    np.testing.assert_allclose(ut, 0.1)


def test_potential_flow_pathlines_match_integrated_velocity():
    period, a0, a1 = 32.0, 1.0, 1.6
    area = lambda t: ramp_hold(t, period, np.pi * a0**2, np.pi * a1**2)  # noqa: E731 (gas volume ramps linearly)
    t = np.linspace(0, period, 321)
    a = np.sqrt(area(t) / np.pi)
    x0 = np.array([[3.0, 0.0], [0.0, -5.0], [2.0, 2.0]])
    paths = potential_flow_pathlines(x0, np.zeros(2), a)

    def rhs(tt, r):  # u_r = a a' / r with a a' = (dA/dt) / (2 pi)
        h = 1e-4
        return (area(tt + h) - area(tt - h)) / (2 * h) / (2 * np.pi) / r

    for i, p in enumerate(x0):
        r0 = np.hypot(*p)
        sol = solve_ivp(rhs, (0, period), [r0], t_eval=t, max_step=0.05, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(np.hypot(*paths[:, i].T), sol.y[0], rtol=1e-5)
        # radial pathline: direction unchanged; and the peak displacement goes as 1/r far away
        np.testing.assert_allclose(paths[:, i, 0] * p[1] - paths[:, i, 1] * p[0], 0.0, atol=1e-12)
    far = np.array([[10.0, 0], [20.0, 0], [40.0, 0], [80.0, 0]])
    pk = np.max(np.hypot(*(potential_flow_pathlines(far, np.zeros(2), a) - far).transpose(2, 0, 1)), axis=0)
    p_exp, _, _ = power_law_fit(far[:, 0], pk)
    assert p_exp == pytest.approx(-1.0, abs=0.01)
