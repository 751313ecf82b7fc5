"""A free bubble (a cluster of one) loses its gas to the air through its Laplace excess pressure.

Closed form for a circle of radius R in air at P0: the film (tension lambda) holds the
excess ``lambda / R``, so the flux out is ``k (2 pi R g)(lambda / R) = 2 pi k g lambda``
whatever R, while the gas content is ``(P0 + lambda / R) g pi R^2``. Hence
``P0 (R0^2 - R^2) + lambda (R0 - R) = 2 k lambda t``. At P0 = 100 Pa the Laplace term is
a quarter of the pressure, so the test sees it (dropping it misses by ~20%).
"""

import numpy as np
import pytest

import foammesh as fm
from solvers import Params, coarsen


def radius(t, r0, k, lam, p0):
    return (-lam + np.sqrt(lam**2 + 4 * p0 * (p0 * r0**2 + lam * r0 - 2 * k * lam * t))) / (2 * p0)


def test_free_bubble_shrinks_as_laplace_pressure_drives_the_gas_out():
    ang = np.arange(6) * np.pi / 3
    p0, k = 100.0, 1e-6
    mesh = fm.from_polygons([np.c_[2.5e-3 * np.cos(ang), 2.5e-3 * np.sin(ang)]], boundary="free",
                            p_ext=p0, pressure=p0)  # fmt: skip
    params = Params(p_ext=p0, permeability=k)
    lam = params.tension
    gas0 = mesh.gas[0]
    # Relaxed, the hexagon is a circle at P0 + lambda / R: gas = P g pi R^2 fixes R0.
    r0 = float(np.roots([p0 * params.gap * np.pi, lam * params.gap * np.pi, -gas0]).max())
    t_end = 0.75 * (p0 * r0**2 + lam * r0) / (2 * k * lam)  # three quarters of the time to vanish
    traj = coarsen(mesh, params, t_end, record_every=t_end / 3, progress=False)
    r = np.sqrt(traj.bubble_area[:, 0] / np.pi)
    np.testing.assert_allclose(r, radius(traj.time, r0, k, lam, p0), rtol=1e-6)
    assert r[-1] < 0.5 * r0
    s = traj.meta["coarsen"]
    assert s["gas_outside"] == pytest.approx(gas0 - mesh.gas[0], rel=1e-12)
    assert s["gas_outside"] == pytest.approx(2 * np.pi * k * params.gap * lam * t_end, rel=1e-6)
