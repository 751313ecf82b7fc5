"""The paper's three-film, single-mobile-vertex model (five coupled second-order ODEs).

One mobile vertex joined by three circular-arc films to three pinned distal
vertices; the three bubbles between the films have prescribed pressures. At
``t = 0`` bubble 0's pressure steps up by ``dp``; after ``hold`` seconds it steps
back, and the run continues another ``hold``. Forces are the paper's (see
:mod:`solvers.dynamics.forces`): vertex ``lambda g sum t_i - beta_v v``, film
``g [dP c - 2 lambda sin theta] - D(dh/dt)`` with the Galilean correction
``-a_mid . n`` (the chord's midpoint moves with half the vertex acceleration),
integrated by classic RK4 in one compiled loop. Geometry is
:mod:`foammesh.arcs`' (``half_angle``).

Film ``i`` runs from the mobile vertex to distal vertex ``i`` at angle ``phi_i``
(counter-clockwise order); bubble ``i`` lies between films ``i`` and ``i + 1``,
i.e. on the left of film ``i`` and on the right of film ``i + 1``.
"""

from __future__ import annotations

from typing import TypedDict, Unpack

import numpy as np
from numba import njit

from foammesh import arcs
from solvers.dynamics.params import Params


@njit(cache=True)
def _rate(s, distal, pres, lam, gap, bv, bf, expo, u0, mv, mf, out):
    x, y = s[0], s[1]
    fx, fy = 0.0, 0.0
    lg = lam * gap
    # Vertex: tensions along the arc tangents at the mobile vertex.
    for i in range(3):
        dx, dy = distal[i, 0] - x, distal[i, 1] - y
        c = np.hypot(dx, dy)
        th = arcs.half_angle(c, s[2 + i])
        ux, uy = dx / c, dy / c
        cs, sn = np.cos(th), np.sin(th)
        fx += lg * (cs * ux + sn * uy)
        fy += lg * (-sn * ux + cs * uy)
    ax = (fx - bv * s[5]) / mv
    ay = (fy - bv * s[6]) / mv
    out[0], out[1] = s[5], s[6]
    out[5], out[6] = ax, ay
    for i in range(3):
        dx, dy = distal[i, 0] - x, distal[i, 1] - y
        c = np.hypot(dx, dy)
        th = arcs.half_angle(c, s[2 + i])
        dp = pres[i] - pres[(i + 2) % 3]  # left (bubble i) minus right (bubble i - 1)
        w = s[7 + i]
        drag = bf * c * w * (w * w + u0 * u0) ** (0.5 * (expo - 1.0))
        nx, ny = dy / c, -dx / c  # right normal of the chord
        a_mid = 0.5 * (ax * nx + ay * ny)
        out[2 + i] = w
        out[7 + i] = (gap * (dp * c - 2.0 * lam * np.sin(th)) - drag) / mf - a_mid


@njit(cache=True)
def _run(distal, p_base, dp, hold, dt, lam, gap, bv, bf, expo, u0, mv, mf, every):
    n = int(np.ceil(2.0 * hold / dt))
    s = np.zeros(10)
    k1, k2, k3, k4 = np.zeros(10), np.zeros(10), np.zeros(10), np.zeros(10)
    pres = np.empty(3)
    m = n // every + 1
    path = np.empty((m, 6))  # t, x, y, h0, h1, h2
    j = 0
    for step in range(n + 1):
        t = step * dt
        if step % every == 0 and j < m:
            path[j, 0] = t
            path[j, 1], path[j, 2] = s[0], s[1]
            path[j, 3], path[j, 4], path[j, 5] = s[2], s[3], s[4]
            j += 1
        if step == n:
            break
        pres[:] = p_base
        if t < hold:
            pres[0] += dp
        _rate(s, distal, pres, lam, gap, bv, bf, expo, u0, mv, mf, k1)
        _rate(s + 0.5 * dt * k1, distal, pres, lam, gap, bv, bf, expo, u0, mv, mf, k2)
        _rate(s + 0.5 * dt * k2, distal, pres, lam, gap, bv, bf, expo, u0, mv, mf, k3)
        _rate(s + dt * k3, distal, pres, lam, gap, bv, bf, expo, u0, mv, mf, k4)
        s += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return path[:j]


def loop_area(x: np.ndarray, y: np.ndarray) -> float:
    """Signed area (m^2) enclosed by a path closed by its end-to-start chord; positive counter-clockwise."""
    return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def three_film(
    lengths: tuple[float, float, float] = (3e-3, 3e-3, 3e-3),
    *,
    dp: float = 5.0,
    hold: float = 3.0,
    dt: float = 5e-4,
    vertex_mass: float = 1e-4,
    film_mass: float = 1e-4,
    params: Params | None = None,
    return_path: bool = False,
) -> dict[str, float | np.ndarray]:
    """Run the three-film model and summarise the mobile vertex's path.

    Parameters
    ----------
    lengths : three floats
        Film lengths (m) to the distal vertices, at 90, 210 and 330 degrees
        (straight films meeting at 120 degrees: an equilibrium at equal pressures).
    dp : float
        Pressure step (Pa) in bubble 0 (between films 0 and 1), on for ``hold`` s, then off for ``hold`` s.
    hold : float
        Duration (s) of each half; shorter than the relaxation time gives a non-closing path.
    dt : float
        RK4 time step (s).
    vertex_mass, film_mass : float
        Masses (kg); the paper finds the paths robust to them.
    params : Params, optional
        Tension, gap, drags (default the paper's).
    return_path : bool
        Also return the path array ``(n, 6)``: t, x, y, h0, h1, h2.

    Returns
    -------
    dict
        ``enclosed_area`` (m^2, signed, CCW positive), ``non_closure`` (m, distance from the
        start at the end), ``max_displacement`` (m), ``aspect`` (minor / major axis of the
        path's spread), ``disorder`` (std / mean of the lengths).
    """
    p = params or Params()
    L = np.asarray(lengths, dtype=float)
    if L.shape != (3,) or not np.all(L > 0):
        raise ValueError(f"three_film needs three positive lengths (m), got {lengths!r}")
    # RK4 is stable for dt * rate < 2.78; the stiffest rate is the film drag's linear regime.
    rate = max(p.film_drag * L.max() * p.film_drag_crossover ** (p.film_drag_exponent - 1) / film_mass,
               p.vertex_drag / vertex_mass)  # fmt: skip
    if dt * rate > 2.5:
        raise ValueError(
            f"three_film: dt = {dt:g} s is above RK4's stability limit {2.5 / rate:.3g} s for these masses"
        )
    phi = np.radians([90.0, 210.0, 330.0])
    distal = np.column_stack([L * np.cos(phi), L * np.sin(phi)])
    path = _run(distal, np.full(3, p.p_ext), float(dp), float(hold), float(dt), p.tension, p.gap, p.vertex_drag,
                p.film_drag, p.film_drag_exponent, p.film_drag_crossover, float(vertex_mass), float(film_mass),
                max(1, int(round(1e-3 / dt))))  # fmt: skip
    if not np.all(np.isfinite(path)):
        from solvers.dynamics.errors import SimulationError

        raise SimulationError("three-film model went non-finite (reduce dt)", element="vertex 0")
    x, y = path[:, 1], path[:, 2]
    ev = np.linalg.eigvalsh(np.cov(np.vstack([x, y]))) if len(x) > 2 else np.zeros(2)
    out: dict[str, float | np.ndarray] = {
        "enclosed_area": loop_area(x, y),
        "non_closure": float(np.hypot(x[-1], y[-1])),
        "max_displacement": float(np.hypot(x, y).max()),
        "aspect": float(np.sqrt(max(ev[0], 0.0) / ev[1])) if ev[1] > 0 else 0.0,
        "disorder": float(L.std() / L.mean()),
    }
    if return_path:
        out["path"] = path
    return out


class ThreeFilmOptions(TypedDict, total=False):
    """Keyword options of :func:`three_film` passed on by :func:`three_film_monte_carlo` (see there)."""

    dp: float
    hold: float
    dt: float
    vertex_mass: float
    film_mass: float
    params: Params | None


def three_film_monte_carlo(
    disorders: tuple[float, ...] = (0.0, 0.1, 0.2, 0.3, 0.4),
    n: int = 1000,
    *,
    mean_length: float = 3e-3,
    seed: int = 0,
    **kwargs: Unpack[ThreeFilmOptions],
) -> dict[str, np.ndarray]:
    """Enclosed path area against disorder over random structures (the paper's Fig. 3e,f).

    For each disorder ``d``, ``n`` structures with lengths ``mean_length * (1 + d * N(0,1))``
    (clipped to >= 0.2 mean) are run; returns ``disorder``, ``mean_abs_area``,
    ``std_abs_area`` (m^2) per disorder and all ``abs_area`` values ``(len(disorders), n)``.
    """
    rng = np.random.default_rng(seed)
    areas = np.zeros((len(disorders), n))
    for i, d in enumerate(disorders):
        for k in range(n):
            L = mean_length * np.clip(1 + d * rng.standard_normal(3), 0.2, None)
            area = three_film((float(L[0]), float(L[1]), float(L[2])), **kwargs)["enclosed_area"]
            areas[i, k] = abs(float(area))
    return {
        "disorder": np.asarray(disorders, dtype=float),
        "mean_abs_area": areas.mean(1),
        "std_abs_area": areas.std(1),
        "abs_area": areas,
    }
