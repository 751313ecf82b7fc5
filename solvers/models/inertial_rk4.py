"""The paper's integrator for its small models: fixed-step classic RK4 of the inertial foam.

The SI integrates the four-bubble model's second-order force balance (vertex
``m_v a = F_v - beta_v v``; film ``m_f (d2h/dt2 + a_mid . n) = F_f - D(dh/dt)``, the
Galilean-corrected height equation, :mod:`solvers.dynamics.system`) "using a Fourth
Order Runge-Kutta method". :func:`rk4_sine` does that for a small mesh whose active
bubbles follow the :class:`solvers.dynamics.drive.Sine` drive (the gas law of
:class:`solvers.dynamics.drive.Drive`), in one compiled loop: at the default masses
(``Params.vertex_mass = film_mass = 1e-7`` kg) the stiffest mode, the film drag's linear
regime below the crossover speed, needs steps of ~1 us. The step is chosen from the
spectral radius of the rate's Jacobian at the start (RK4 is stable for ``dt |lambda|``
up to ~2.8 on the real and imaginary axes; the step keeps ``dt rho <= 2``). There are no
T1s on this path: a film shorter than ``params.t1_length`` stops the run with an error.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from foammesh import FoamMesh
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.forces import forces
from solvers.dynamics.params import Params
from solvers.dynamics.system import FoamSystem, inertial_rate


@njit(cache=True)
def _rate(t, y, out, origin, face, b_halfedge, exterior, pinned, gas, bubbles, p0, v0, dv, period, gamma, tension,
          gap, p_ext, model, vdrag, fdrag, expo, u0, mv, mf, active_v, film_alive, fxy, fh, chord, theta, area,
          pressure):  # fmt: skip
    nv = fxy.shape[0]
    nf = fh.shape[0]
    s = np.sin(2.0 * np.pi * t / period)
    for k in range(bubbles.shape[0]):
        gas[bubbles[k]] = p0[k] * (v0[k] + s * dv[k]) ** gamma
    xy = y[: 2 * nv].reshape(nv, 2)
    h = y[2 * nv : 2 * nv + nf]
    forces(xy, origin, face, h, b_halfedge, exterior, pinned, gas, tension, gap, gamma, p_ext, model, fxy, fh, chord,
           theta, area, pressure)  # fmt: skip
    inertial_rate(xy, origin, fxy, fh, chord, y[2 * nv + nf :], active_v, film_alive, vdrag, fdrag, expo, u0, mv, mf,
                  out)  # fmt: skip


@njit(cache=True)
def _run(y, n_steps, dt, every, t1_length, origin, face, b_halfedge, exterior, pinned, gas, bubbles, p0, v0, dv,
         period, gamma, tension, gap, p_ext, model, vdrag, fdrag, expo, u0, mv, mf, active_v, film_alive):  # fmt: skip
    nv = active_v.shape[0]
    nf = film_alive.shape[0]
    fxy = np.zeros((nv, 2))
    fh = np.zeros(nf)
    chord = np.zeros(nf)
    theta = np.zeros(nf)
    area = np.zeros(b_halfedge.shape[0])
    pressure = np.zeros(b_halfedge.shape[0])
    k1, k2, k3, k4 = np.empty_like(y), np.empty_like(y), np.empty_like(y), np.empty_like(y)
    rec = np.empty((n_steps // every + 1, y.shape[0]))
    rec[0] = y
    j = 1
    status = 0
    bad = -1
    for step in range(n_steps):
        t = step * dt
        _rate(t, y, k1, origin, face, b_halfedge, exterior, pinned, gas, bubbles, p0, v0, dv, period, gamma, tension,
              gap, p_ext, model, vdrag, fdrag, expo, u0, mv, mf, active_v, film_alive, fxy, fh, chord, theta, area,
              pressure)  # fmt: skip
        for f in range(nf):
            if film_alive[f] and chord[f] < t1_length:
                status = 2
                bad = f
        if status:
            break
        _rate(t + 0.5 * dt, y + 0.5 * dt * k1, k2, origin, face, b_halfedge, exterior, pinned, gas, bubbles, p0, v0,
              dv, period, gamma, tension, gap, p_ext, model, vdrag, fdrag, expo, u0, mv, mf, active_v, film_alive,
              fxy, fh, chord, theta, area, pressure)  # fmt: skip
        _rate(t + 0.5 * dt, y + 0.5 * dt * k2, k3, origin, face, b_halfedge, exterior, pinned, gas, bubbles, p0, v0,
              dv, period, gamma, tension, gap, p_ext, model, vdrag, fdrag, expo, u0, mv, mf, active_v, film_alive,
              fxy, fh, chord, theta, area, pressure)  # fmt: skip
        _rate(t + dt, y + dt * k3, k4, origin, face, b_halfedge, exterior, pinned, gas, bubbles, p0, v0, dv, period,
              gamma, tension, gap, p_ext, model, vdrag, fdrag, expo, u0, mv, mf, active_v, film_alive, fxy, fh, chord,
              theta, area, pressure)  # fmt: skip
        y = y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(y)):
            status = 1
            break
        if (step + 1) % every == 0:
            rec[j] = y
            j += 1
    return rec[:j], status, bad


def stable_step(system: FoamSystem, y: np.ndarray, *, courant: float = 2.0) -> float:
    """Largest stable RK4 step (s): ``dt * rho <= courant``, ``rho`` (1/s) the spectral radius of ``d rate / dy``.

    The Jacobian is taken by central differences (steps 1e-9 m on positions and heights,
    1e-9 of the film-drag crossover speed on velocities, where the drag is stiffest).
    """
    n = y.size
    half = n // 2
    eps = np.where(np.arange(n) < half, 1e-9, 1e-9 * system.params.film_drag_crossover)
    jac = np.empty((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = eps[i]
        jac[:, i] = (system.rate(0.0, y + e) - system.rate(0.0, y - e)) / (2 * eps[i])
    rho = float(np.abs(np.linalg.eigvals(jac)).max())
    return courant / rho


def rk4_sine(
    mesh: FoamMesh,
    params: Params,
    *,
    period: float,
    active: list[int],
    fraction: float,
    samples: int = 200,
    dt: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """One sine cycle of the inertial foam by fixed-step RK4, starting at rest; ``mesh`` is left at the end state.

    Parameters
    ----------
    mesh : FoamMesh
        The foam (relaxed, for a start at rest); its gas is the drive's reference.
    params : Params
        Forces, drags and the masses ``vertex_mass``, ``film_mass`` (kg).
    period : float
        Period (s) of ``s(t) = sin(2 pi t / period)``; the active bubbles' gas is
        ``P0 (V0 + s fraction V0)`` (J), as :class:`solvers.dynamics.drive.Drive`.
    active : list of int
        Driven bubble ids.
    fraction : float
        Amplitude as a fraction of each active bubble's volume.
    samples : int
        Frames recorded over the cycle (plus the start).
    dt : float, optional
        Step (s); default the largest that keeps RK4 stable (:func:`stable_step`),
        shortened so that a whole number of steps falls between frames. A given
        ``dt`` above the stable step is refused.

    Returns
    -------
    times : ndarray (samples + 1,)
        Frame times (s).
    states : ndarray (samples + 1, 2 (2 nv + nf))
        ``[xy.ravel(), height, vxy.ravel(), vheight]`` per frame (m, m/s).

    Raises
    ------
    ValueError
        For a non-positive period, fraction out of (-1, 1), or a ``dt`` above the stable step.
    SimulationError
        If the state goes non-finite or a film's chord falls below ``params.t1_length``
        (this path does no T1s).
    """
    if not period > 0:
        raise ValueError(f"rk4_sine: period must be positive (s), got {period!r}")
    if not -1 < fraction < 1:
        raise ValueError(f"rk4_sine: fraction must be in (-1, 1), got {fraction!r}")
    if samples < 2:
        raise ValueError(f"rk4_sine: samples must be at least 2, got {samples!r}")
    system = FoamSystem(mesh, params, inertial=True)
    y0 = system.state()
    limit = stable_step(system, y0)
    if dt is not None and dt > limit:
        raise ValueError(f"rk4_sine: dt = {dt:g} s is above RK4's stable step {limit:.3g} s for these masses")
    h = limit if dt is None else float(dt)
    every = int(np.ceil(period / samples / h))
    step = period / (samples * every)
    bubbles = np.asarray(active, dtype=np.int64)
    v0 = mesh.gap * mesh.face_areas()[bubbles]
    p0 = mesh.gas[bubbles] / v0**params.gamma
    gas = mesh.gas.astype(float).copy()
    p = params
    rec, status, bad = _run(
        y0, samples * every, step, every, p.t1_length, mesh.he_origin, mesh.he_bubble, mesh.b_halfedge,
        mesh.exterior, mesh.pinned, gas, bubbles, p0, v0, fraction * v0, float(period), p.gamma, p.tension, p.gap,
        p.p_ext, system.model, p.vertex_drag, p.film_drag, p.film_drag_exponent, p.film_drag_crossover,
        p.vertex_mass, p.film_mass, system.active_v, system.film_alive,
    )  # fmt: skip
    system.load(rec[-1])
    if status:
        t = (len(rec) - 1) * every * step
        why = "went non-finite" if status == 1 else f"shortened film {bad} below t1_length = {p.t1_length:g} m"
        raise SimulationError(f"rk4_sine: the inertial foam {why} within {every * step:.3g} s after t = {t:.4g} s"
                              " (this path does no T1s)", element=f"film {bad}" if bad >= 0 else "",
                              time=t, last_good=mesh.copy())  # fmt: skip
    return np.arange(len(rec)) * every * step, rec
