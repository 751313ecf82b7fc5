"""Quasi-static relaxation to equilibrium at fixed gas content, with T1s on the way.

``relax(mesh)`` runs the overdamped gradient flow of the free energy
(``model="variational"``, linear drags: minus the exact gradient of
``lambda g L + sum U(gas, V) + p_ext V``) with the implicit solver until the
largest force falls below ``ftol``, flipping films that shrink below
``t1_length`` as Surface Evolver's pop does. Its fixed points are the
equilibria of both force models: Plateau's 120 degrees at every vertex and
Laplace's law on every film.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from foammesh import FoamMesh
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.params import Params
from solvers.dynamics.pardiso import quiet_blas
from solvers.dynamics.stiff import StructuredFoam, _Identity, _lu, _solve
from solvers.dynamics.system import FoamSystem


@dataclass
class RelaxReport:
    """What :func:`relax` did.

    Attributes
    ----------
    converged : bool
        The largest force fell below ``ftol``.
    residual : float
        Largest force (N) on a moving vertex or a film at the end.
    time : float
        Pseudo-time (s) integrated.
    steps : int
        Implicit steps taken.
    t1_count : int
        T1s done on the way.
    energy_drop : float
        Free energy before minus after (J), >= 0.
    """

    converged: bool
    residual: float
    time: float
    steps: int
    t1_count: int
    energy_drop: float


def relax(
    mesh: FoamMesh,
    params: Params | None = None,
    *,
    ftol: float = 1e-10,
    max_time: float = 1e4,
    t1: bool = True,
    method: str = "flow",
) -> RelaxReport:
    """Relax ``mesh`` in place to mechanical equilibrium at its fixed gas content.

    Parameters
    ----------
    mesh : FoamMesh
        The foam; positions, heights and (through T1s) topology change in place.
    params : Params, optional
        Tension, gap, gas exponent, outside pressure, T1 threshold; the force
        model is forced to ``"variational"`` with linear drags (a gradient flow),
        and tolerances are tightened to reach ``ftol``.
    ftol : float
        Stop when the largest force on a vertex or film is below
        ``ftol * tension * gap`` (dimensionless, relative to a film's tension force),
        or below the round-off floor :func:`roundoff_force` if that is larger.
    max_time : float
        Largest pseudo-time (s) to integrate before giving up (``converged=False``).
    t1 : bool
        Do T1s on films shorter than ``params.t1_length``.
    method : {"flow", "continuation"}
        ``"flow"``: follow the overdamped gradient flow with the adaptive implicit
        solver (the physical path: every film that the flow shrinks away flips),
        then polish with Newton steps. ``"continuation"``: backward-Euler steps
        whose length doubles while the energy falls (pseudo-transient continuation),
        ~3x faster on 10^3 bubbles; it reaches the nearest equilibrium, which may
        keep short films that the flow would have flipped (fewer T1s, a slightly
        higher energy). Either ends at Plateau's and Laplace's laws; the flow
        takes over if the continuation has not converged.

    Returns
    -------
    RelaxReport
    """
    from solvers.dynamics.energy import mesh_free_energy

    if method not in ("flow", "continuation"):
        raise ValueError(f"relax method must be 'flow' or 'continuation', got {method!r}")
    base = params or Params()
    p = replace(base, model="variational", film_drag_exponent=1.0, film_drag=base.vertex_drag,
                rtol=1e-4, atol=1e-9, max_step=max_time, max_speed=1e12)  # fmt: skip
    ev = Evolver(mesh, p, t1=t1)
    e0 = mesh_free_energy(mesh, p)
    target = max(ftol * p.tension * p.gap, roundoff_force(mesh, p))
    with quiet_blas():
        t, steps = _continuation(ev, target) if method == "continuation" else (0.0, 0)
    span = 0.5
    res = ev.system.residual()
    while res > target and t < max_time:
        # Flow (with T1s) until the forces are small, then polish with damped Newton steps.
        with quiet_blas():
            polished = res < 1e-4 * p.tension * p.gap and _polish(ev, target)
        if polished:
            res = ev.system.residual()
            break
        t = ev.advance(t, t + span)
        res = ev.system.residual()
        span = min(2.0 * span, max_time - t) if t < max_time else span
    return RelaxReport(
        converged=bool(res <= target),
        residual=float(res),
        time=float(t),
        steps=steps + ev.stats.steps,
        t1_count=ev.t1_count,
        energy_drop=float(e0 - mesh_free_energy(mesh, p)),
    )


def roundoff_force(mesh: FoamMesh, params: Params) -> float:
    """The force (N) below which a residual is round-off, not disequilibrium.

    The pressure forces ``P g dA/dx`` on a film are ~``P0 g c`` (~0.3 N at 1 atm)
    and cancel across it to leave the ~1e-5 N of tension; a position known to
    ``eps |x|`` shifts them by ``eps |x| P g``. The floor is 64 times that, with
    ``|x|`` the largest coordinate and ``P`` the largest pressure (~1e-13 N for
    1000 bubbles of 5 mm at 1 atm, 2e-9 of a film's tension force).
    """
    extent = float(np.nanmax(np.abs(mesh.xy))) if mesh.xy.size else 0.0
    nb = mesh.n_bubble_slots
    live = mesh.b_halfedge[:nb] >= 0
    pmax = max(params.p_ext, float(np.nanmax(mesh.bubble_pressures(params.gamma)[live], initial=0.0)))
    return 64.0 * np.finfo(float).eps * extent * pmax * params.gap


def _backward_euler(system: FoamSystem, foam: StructuredFoam, eye: _Identity, y: np.ndarray, h: float) -> np.ndarray:
    """The linearised backward-Euler step ``dy`` of the flow: ``(I - h J) dy = h rate(y)``.

    Raises RuntimeError if the matrix is singular or not finite.
    """
    r = system.rate(0.0, y)
    return _solve(_lu(eye - h * foam.jacobian(0.0, y)), h * r)


def _continuation(ev: Evolver, target: float, h0: float = 0.1, max_iter: int = 400):
    """Pseudo-transient continuation: backward-Euler steps of the gradient flow, growing while the energy falls.

    Each step solves ``(I - h J) dy = h rate`` (structured Jacobian, augmented LU).
    A step is kept if the free energy did not rise (it is the flow's Lyapunov
    function; the largest force is not, it grows while a film shrinks towards a
    T1), and ``h`` then doubles (up to 1e4 s); otherwise it is retaken with ``h / 4``.
    The first steps follow the flow, flipping films that shrink below the T1
    threshold on the way; the last ones are Newton's, so it lands in the nearest
    equilibrium, which can be a metastable one with fewer T1s than the flow would
    do. Returns the pseudo-time reached (s) and the steps taken.
    """
    from solvers.dynamics.energy import mesh_free_energy

    system, p = ev.system, ev.params
    foam = ev.structured_foam()
    eye = _Identity(system.n)
    y = system.state()
    res = system.residual()
    energy = mesh_free_energy(system.mesh, p)
    t, h, steps = 0.0, h0, 0
    for _ in range(max_iter):
        if res <= target:
            break
        try:
            y_new = y + _backward_euler(system, foam, eye, y, h)
        except RuntimeError:
            y_new = np.full_like(y, np.nan)
        e_new = np.inf
        if np.all(np.isfinite(y_new)):
            system.load(y_new)
            e_new = mesh_free_energy(system.mesh, p)
        if not e_new <= energy + 1e-14 * abs(energy):
            system.load(y)
            h /= 4.0
            if h < 1e-8:
                break
            continue
        t += h
        steps += 1
        y, energy = y_new, e_new
        if ev._t1s(y, t):
            foam = ev.structured_foam()  # the pattern changed with the topology
            y = system.state()
            energy = mesh_free_energy(system.mesh, p)
        res = system.residual()
        h = min(2.0 * h, 1e4)
    return t, steps


def _polish(ev: Evolver, target: float, iters: int = 30) -> bool:
    """Backward-Euler steps with a long pseudo-time step (a regularised Newton) until the forces < ``target``.

    The free cluster's rigid motions make the force Jacobian singular; the
    ``I / h`` term of the implicit step regularises them. Each step solves
    ``(I - h J) dy = h rate`` with the structured Jacobian and its augmented LU
    (:mod:`solvers.dynamics.stiff`). Returns success; on failure the mesh is left at its
    state before polishing.
    """
    system = ev.system
    y0 = system.state()
    y = y0.copy()
    foam = ev.structured_foam()  # the evolver's, kept while the topology is the same
    eye = _Identity(y.size)
    h = 1e3
    for _ in range(iters):
        try:
            y = y + _backward_euler(system, foam, eye, y, h)
        except RuntimeError:
            break
        if not np.all(np.isfinite(y)):
            break
        system.load(y)
        if system.residual() <= target:
            return True
    system.load(y0)
    return False


def laplace_residuals(mesh: FoamMesh, params: Params | None = None) -> np.ndarray:
    """``(P_L - P_R) - lambda * kappa`` (Pa) of every live film (NaN for dead films)."""
    p = params or Params()
    P = np.r_[mesh.bubble_pressures(p.gamma), np.full(mesh.b_halfedge.size - mesh.n_bubble_slots, p.p_ext)]
    f = mesh.film_ids()
    out = np.full(mesh.height.size, np.nan)
    out[f] = P[mesh.he_bubble[2 * f]] - P[mesh.he_bubble[2 * f + 1]] - p.tension * mesh.film_curvatures()[f]
    return out
