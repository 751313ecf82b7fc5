"""Relaxation to equilibrium, at fixed gas content or at fixed areas, with T1s on the way.

``relax(mesh)`` finds the nearest minimum of the free energy
``lambda g L + sum U(gas, V) + p_ext V`` over vertex positions and arc heights by
Newton's method on the exact Hessian of the arc geometry
(:mod:`solvers.dynamics.newton`, ``method="newton"``, the default), flipping films
that shrink below ``t1_length`` as Surface Evolver's pop does (boundary films of a
free cluster included: the bubble leaves the boundary). ``relax(mesh, areas=...)``
or ``fixed="area"`` minimises the film length at fixed bubble areas instead, the
pressures being the areas' Lagrange multipliers (Evolver's volume constraints).
The older ``"flow"`` (overdamped gradient flow with the implicit solver) and
``"continuation"`` (pseudo-transient continuation) methods remain, at fixed gas.
Every equilibrium obeys Plateau's 120 degrees at every free vertex and Laplace's
law on every film.

Units: ``relax`` works in the mesh's units with the tension, gap and outside
pressure of ``params``, so a foam in metres takes the SI defaults, and a
dimensionless one (Evolver's unit-area bubbles, energy = length) takes
``Params(tension=1, gap=1, p_ext=...)`` and ``fixed="area"``. The atmosphere
enters only through ``p_ext``: at fixed gas it sets the bubbles' compressibility
(``P = gas / V^gamma`` against ``p_ext``); at fixed areas it does not change the
shapes, only the gas written back (``gas = (p_ext + lambda mu) (g A)^gamma``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from tqdm import tqdm

from foammesh import FoamMesh
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.newton import minimise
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
        Minimised energy before minus after (J): >= 0 at fixed gas and at the current
        areas; at other target areas the length may grow.
    newton_iterations : int
        Newton iterations (``method="newton"``; multiplier updates included).
    factorisations : int
        Sparse factorisations of Newton's matrix (inertia corrections included).
    boundary_t1_count : int
        Of ``t1_count`` (Newton), the T1s of films facing the outside of a free cluster.
    t2_count : int
        Three-sided bubbles removed (fixed gas, a short film of a three-sided bubble).
    energy : float
        The minimised energy at the end (J): the free energy
        ``lambda g L + sum U + p_ext V`` at fixed gas, ``lambda g L`` at fixed areas.
    max_angle_error_deg : float
        Largest deviation (degrees) from 120 of an angle at a free trivalent vertex.
    max_laplace_error : float
        Largest ``|P_L - P_R - lambda kappa|`` over the films, in units of a typical
        bubble's Laplace pressure ``lambda / R`` (``R = sqrt(mean area / pi)``).
    max_area_error : float
        Fixed areas: largest ``|A - target| / target``; NaN at fixed gas.
    """

    converged: bool
    residual: float
    time: float
    steps: int
    t1_count: int
    energy_drop: float
    newton_iterations: int = 0
    factorisations: int = 0
    boundary_t1_count: int = 0
    t2_count: int = 0
    energy: float = float("nan")
    max_angle_error_deg: float = float("nan")
    max_laplace_error: float = float("nan")
    max_area_error: float = float("nan")
    overpressure: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)


def relax(
    mesh: FoamMesh,
    params: Params | None = None,
    *,
    ftol: float = 1e-10,
    max_time: float = 1e4,
    t1: bool = True,
    method: str = "newton",
    areas: np.ndarray | None = None,
    fixed: str = "gas",
    max_iter: int = 500,
    progress: bool = False,
) -> RelaxReport:
    """Relax ``mesh`` in place to mechanical equilibrium, at its fixed gas content or at fixed areas.

    Parameters
    ----------
    mesh : FoamMesh
        The foam; positions, heights and (through T1s) topology change in place.
    params : Params, optional
        Tension, gap, gas exponent, outside pressure, T1 threshold and new length
        (in the mesh's units). For the flow methods the force model is forced to
        ``"variational"`` with linear drags (a gradient flow) and the tolerances
        are tightened to reach ``ftol``.
    ftol : float
        Stop when the largest force on a vertex or film is below
        ``ftol * tension * gap`` (dimensionless, relative to a film's tension force),
        or below the round-off floor :func:`roundoff_force` if that is larger.
    max_time : float
        Flow methods: largest pseudo-time (s) to integrate before giving up (``converged=False``).
    t1 : bool
        Do T1s on films shorter than ``params.t1_length``.
    method : {"newton", "flow", "continuation"}
        ``"newton"`` (default): Newton's method on the exact Hessian with an inertia
        correction, a trust radius and a line search (:mod:`solvers.dynamics.newton`);
        tens of iterations per topology, every film that shrinks below the T1 length
        on the way flips. ``"flow"``: follow the overdamped gradient flow with the adaptive implicit
        solver (the physical path: every film that the flow shrinks away flips),
        then polish with Newton steps. ``"continuation"``: backward-Euler steps
        whose length doubles while the energy falls (pseudo-transient continuation),
        ~3x faster on 10^3 bubbles; it reaches the nearest equilibrium, which may
        keep short films that the flow would have flipped (fewer T1s, a slightly
        higher energy). Either ends at Plateau's and Laplace's laws; the flow
        takes over if the continuation has not converged. Both at fixed gas only.
    areas : array_like, optional
        Target area of every bubble (mesh units squared), one per bubble slot
        (indexed by bubble id) or one per live bubble (in id order): minimise the
        film length at these areas (implies ``fixed="area"``). Every area ends
        within 1e-9 relative of its target (``max_area_error``), and the gas is
        rewritten so the mesh's pressures are the multipliers:
        ``gas = (p_ext + lambda mu) (g A)^gamma``.
    fixed : {"gas", "area"}
        What is held: the gas content (default) or, with ``"area"`` and no
        ``areas``, the current areas.
    max_iter : int
        Newton iterations before giving up (``converged=False``).
    progress : bool
        Show a progress bar (tqdm) of the Newton iterations.

    Returns
    -------
    RelaxReport

    Raises
    ------
    ValueError
        An unknown method or ``fixed``, a target area that is not positive and
        finite (named by bubble), fixed areas with a flow method; nothing changed.
    SimulationError
        No equilibrium: a film that cannot flip shrinks to nothing (named), or a
        pressure that would not be positive; the mesh is left valid, at the last iterate.
    """
    if method not in ("newton", "flow", "continuation"):
        raise ValueError(f"relax method must be 'newton', 'flow' or 'continuation', got {method!r}")
    if fixed not in ("gas", "area"):
        raise ValueError(f"relax: fixed must be 'gas' or 'area', got {fixed!r}")
    base = params or Params()
    targets = _targets(mesh, areas) if areas is not None or fixed == "area" else None
    if method == "newton":
        return _relax_newton(mesh, base, targets, ftol=ftol, t1=t1, max_iter=max_iter, progress=progress)
    if targets is not None:
        raise ValueError(f"relax: fixed areas need method='newton', not {method!r}")
    return _relax_flow(mesh, base, ftol=ftol, max_time=max_time, t1=t1, method=method)


def _targets(mesh: FoamMesh, areas: np.ndarray | None) -> np.ndarray:
    """Target areas per bubble slot (NaN on dead slots), validated; the current areas if ``areas`` is None."""
    nb = mesh.n_bubble_slots
    bub = mesh.bubble_ids()
    if areas is None:
        return mesh.bubble_areas()
    a = np.asarray(areas, dtype=float).ravel()
    out = np.full(nb, np.nan)
    if a.size == nb:
        out[bub] = a[bub]
    elif a.size == bub.size:
        out[bub] = a
    else:
        raise ValueError(f"relax: areas must have one value per bubble slot ({nb}) or live bubble ({bub.size}), "
                         f"got {a.size}")  # fmt: skip
    bad = bub[~(np.isfinite(out[bub]) & (out[bub] > 0))]
    if bad.size:
        raise ValueError(f"relax: target area of bubble {bad[0]} must be positive and finite, got {out[bad[0]]!r}")
    return out


def _relax_newton(mesh: FoamMesh, p: Params, targets: np.ndarray | None, *, ftol: float, t1: bool, max_iter: int,
                  progress: bool) -> RelaxReport:  # fmt: skip
    e0 = _energy(mesh, p, targets)
    t1_count = t2_count = b1_count = iters = facts = 0
    with quiet_blas(), tqdm(total=max_iter, desc="relax", unit="it", disable=not progress, leave=False) as bar:

        def tick(it: int, residual: float) -> None:
            bar.update(it - bar.n)
            bar.set_postfix(residual=f"{residual:.2e}", refresh=False)

        stages = [None] if targets is None else _target_stages(mesh, targets)
        for k, tg in enumerate(stages):
            last = k == len(stages) - 1
            r = minimise(mesh, p, targets=tg, ftol=ftol if last else max(ftol, 1e-6), area_rtol=1e-11 if last else 1e-6,
                         max_iter=max_iter, t1=t1, progress=tick)  # fmt: skip
            if not last:
                t1_count, t2_count, b1_count = (
                    t1_count + r.t1_count,
                    t2_count + r.t2_count,
                    b1_count + r.boundary_t1_count,
                )
                iters, facts = iters + r.iterations, facts + r.factorisations
        r.t1_count += t1_count
        r.t2_count += t2_count
        r.boundary_t1_count += b1_count
        r.iterations += iters
        r.factorisations += facts
    area_err = float("nan")
    if targets is not None:
        bub = mesh.bubble_ids()
        a = mesh.bubble_areas()[bub]
        area_err = float(np.max(np.abs(a - targets[bub]) / targets[bub], initial=0.0))
        pres = p.p_ext + r.overpressure[bub]
        if not np.all(pres > 0):
            b = int(bub[np.flatnonzero(~(pres > 0))[0]])
            msg = f"relax: bubble {b} would need pressure {p.p_ext + r.overpressure[b]:.6g} Pa (p_ext {p.p_ext})"
            raise SimulationError(msg, element=f"bubble {b}", last_good=mesh.copy())
        mesh.gas[bub] = pres * (p.gap * a) ** p.gamma
    return RelaxReport(
        converged=r.converged,
        residual=r.residual,
        time=0.0,
        steps=0,
        t1_count=r.t1_count,
        energy_drop=float(e0 - _energy(mesh, p, targets)),
        newton_iterations=r.iterations,
        factorisations=r.factorisations,
        boundary_t1_count=r.boundary_t1_count,
        t2_count=r.t2_count,
        energy=_energy(mesh, p, targets),
        max_angle_error_deg=max_angle_error_deg(mesh),
        max_laplace_error=max_laplace_error(mesh, p),
        max_area_error=area_err,
        overpressure=r.overpressure,
    )


def _target_stages(mesh: FoamMesh, targets: np.ndarray, step: float = 1.1) -> list[np.ndarray]:
    """Target areas in stages (a homotopy) so that no stage changes an area by more than ``step`` times.

    Far targets drive Newton's path through strongly bulged boundary films (the
    outside does not push back), which can squeeze a three-sided bubble's film to
    nothing; so the mesh is first dilated about its centroid by the common factor
    ``sqrt(sum T / sum A)`` (exact for uniformly scaled targets), and what is left is
    approached geometrically, ``A (T / A)^(s / n)``, ``s = 1 .. n``.
    """
    bub = mesh.bubble_ids()
    a = mesh.bubble_areas()[bub]
    c = float(np.sqrt(targets[bub].sum() / a.sum()))
    if abs(c - 1.0) > 1e-12:
        live = mesh.vertex_ids()
        centre = mesh.xy[live].mean(axis=0)
        free = live[~mesh.pinned[live]]
        if free.size == live.size:  # a free cluster: dilate it (a container's walls cannot move)
            mesh.xy[live] = centre + c * (mesh.xy[live] - centre)
            mesh.height[mesh.film_ids()] *= c
            a = mesh.bubble_areas()[bub]
    ratio = targets[bub] / a
    n = max(1, int(np.ceil(np.max(np.abs(np.log(ratio))) / np.log(step))))
    out = []
    for s in range(1, n + 1):
        t = targets.copy()
        t[bub] = a * ratio ** (s / n)
        out.append(t)
    return out


def _energy(mesh: FoamMesh, p: Params, targets: np.ndarray | None) -> float:
    """The minimised energy (J): the free energy at fixed gas, ``lambda g L`` at fixed areas."""
    from solvers.dynamics.energy import mesh_free_energy

    if targets is not None:
        return float(p.tension * p.gap * mesh.total_film_length())
    return mesh_free_energy(mesh, p)


def max_angle_error_deg(mesh: FoamMesh) -> float:
    """Largest ``|angle - 120|`` (degrees) over the angles at free (unpinned) trivalent vertices; 0 if none."""
    ang = np.degrees(mesh.vertex_angles())
    ang[mesh.pinned] = np.nan
    return float(np.nanmax(np.abs(ang - 120.0), initial=0.0))


def max_laplace_error(mesh: FoamMesh, params: Params | None = None) -> float:
    """Largest Laplace residual (:func:`laplace_residuals`) in units of ``lambda / R``, ``R = sqrt(mean area / pi)``."""
    p = params or Params()
    r = float(np.sqrt(np.nanmean(mesh.bubble_areas()) / np.pi))
    return float(np.nanmax(np.abs(laplace_residuals(mesh, p)), initial=0.0) * r / p.tension)


def _relax_flow(mesh: FoamMesh, base: Params, *, ftol: float, max_time: float, t1: bool, method: str) -> RelaxReport:
    """The flow and continuation methods (fixed gas)."""
    from solvers.dynamics.energy import mesh_free_energy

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
        t2_count=ev.t2_count,
        energy=mesh_free_energy(mesh, p),
        max_angle_error_deg=max_angle_error_deg(mesh),
        max_laplace_error=max_laplace_error(mesh, p),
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
