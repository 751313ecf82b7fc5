"""Equilibrium as a minimum: Newton's method on the exact Hessian of the arc geometry, with T1s.

Unknowns ``q``: the positions of the free (live, unpinned) vertices and the arc
heights of the live films. The minimised function, in the units of the mesh,

``Phi(q) = L(q) + sum_k psi_k(A_k(q))`` (times ``lambda g``, J)

with ``L`` the total arc length and ``A_k`` the exact bubble areas
(:mod:`solvers.dynamics.hessian` gives both film by film, with exact second
derivatives), and a convex ``psi_k`` per bubble:

fixed gas
    ``psi_k = [U(gas_k, g A_k) + p_ext g A_k] / (lambda g)``: ``Phi`` is the free
    energy of :func:`solvers.dynamics.forces.free_energy` over ``lambda g``, and
    ``-psi_k' = (P_k - p_ext) / lambda`` is the bubble's Laplace curvature;
fixed areas (targets ``T_k``)
    a modified-barrier augmented Lagrangian of ``min L`` subject to ``A_k = T_k``
    (Evolver's volume constraints), ``psi_k = -mu_k (A_k - T_k) + rho T_k (A_k/T_k - 1 -
    ln(A_k/T_k))``: convex, infinite at ``A_k = 0`` (no bubble is squeezed out) and as
    stiff as a gas at ``rho`` times the Laplace pressure; each minimisation is followed
    by the multiplier update ``mu_k <- -psi_k'`` until every area is within
    ``area_rtol`` of its target; ``lambda mu_k`` is then the bubble's pressure over
    ``p_ext`` (the Lagrange multiplier of its area).

Newton's step solves the augmented (KKT-like) system

``[[W + delta I, G^T], [G, -1/psi'']] [dq; w] = [-grad Phi; 0]``

with ``W = grad^2 L + sum_k psi_k' grad^2 A_k`` (film-local), ``G = dA/dq`` and
``psi''`` the bubbles' stiffness: its Schur complement on ``dq`` is the exact
Hessian ``W + G^T diag(psi'') G`` without its dense bubble blocks. The matrix
(:class:`solvers.dynamics.saddle.SaddleLayout`) is solved with its arc heights
eliminated film by film (:mod:`solvers.dynamics.eliminate`) and the rest factored by
PARDISO as symmetric indefinite (SuperLU where MKL is absent); the
inertia tells whether the Hessian is positive definite, and if not (a saddle,
near a T1) ``delta`` grows until it is (IPOPT's inertia correction). The step is
capped by a trust radius (in bubble sizes); the films it would shrink below half the
T1 length are held there, the step being the minimiser of Newton's quadratic model with
their linearised chords fixed at that floor
(:func:`solvers.dynamics.newton_blocks.hold_chords`: one solve per held film with the
step's factorisation), so the rest of the foam takes its whole step where the first such
film used to stop all of it (10^4 bubbles: 31 -> 21 iterations; what holding leaves still
caps the whole step). Films already shorter than the T1 length that the first step
shrinks flip before it. A backtracking line search keeps ``Phi``
decreasing (evaluated in differences, so round-off does not hide a rise; a step whose
predicted fall is below ``Phi``'s round-off is kept if ``Phi`` rises by no more than
that, :func:`solvers.dynamics.newton_blocks.accepts`, the predictor's rule too) and
refuses a trial state where two films of a face cross
(:mod:`foammesh.crossings`: ``Phi`` sees signed areas only, so a tangled foam can
have a lower one). Films
whose chord falls below ``params.t1_length`` are flipped (:meth:`FoamMesh.t1`, new
chord ``params.t1_new_length``; the areas restored by bending the films among the
T1's faces and their neighbours, so no other bubble's pressure jumps), and Newton goes
on in the new topology. For two iterations after its T1 a new film's two vertices get a
local shift ``l0 / t1_new_length`` on their diagonal (the stiffness of the new short
film's bending): the quadratic model of a film just born from a four-fold vertex is poor,
and a full Newton step there shrinks it again and flips it back (measured: a boundary
film of a 50-bubble cluster flipped 490 times without it); the rest of the foam takes
its full Newton step.

The state, the step and its cap are :mod:`solvers.dynamics.newton_blocks`' (shared
with the coarsening's predictor, :mod:`solvers.dynamics.predictor`). Everything is
computed in scaled units (lengths over the mean bubble size ``l0 = sqrt(mean area)``,
energies over ``lambda g l0``), so one code serves foams in metres, pixels or
Evolver's unit-area bubbles.
"""

from __future__ import annotations

import numpy as np

from foammesh import FoamMesh, T1Error
from foammesh.crossings import first_crossing
from solvers.dynamics.conserve import restore_areas
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.newton_blocks import (
    NewtonResult,
    ScaledFoam,
    accepts,
    chord_change,
    chords,
    hold_descending,
    newton_step,
    round_off,
    step_cap,
)
from solvers.dynamics.params import Params


def minimise(
    mesh: FoamMesh,
    params: Params,
    *,
    targets: np.ndarray | None = None,
    ftol: float = 1e-10,
    area_rtol: float = 1e-11,
    max_iter: int = 500,
    t1: bool = True,
    progress=None,
) -> NewtonResult:
    """Newton's method to the nearest minimum of ``Phi`` (module docstring), in place, with T1s.

    Parameters
    ----------
    mesh : FoamMesh
        The foam; free vertices, heights and (through T1s) the topology change in place.
    params : Params
        Tension, gap, gas exponent, outside pressure, T1 lengths.
    targets : ndarray, optional
        Target area of every bubble slot (mesh units squared; ignored on dead slots):
        minimise the film length at these areas. Default: fixed gas.
    ftol : float
        Stop when the largest gradient component is below ``ftol * lambda g`` (N),
        or below the round-off floor if that is larger: a few ulps of the largest
        position and force terms, and of the gas terms ``p dA/dx``, whose round-off
        grows with the pressure and with the foam's extent (measured at its end:
        ~4e-11, 1.2e-10 and 4e-10 of ``lambda g`` at 10^3, 10^4 and 10^5 bubbles).
    area_rtol : float
        Fixed areas: largest relative area error accepted.
    max_iter : int
        Newton iterations (all topologies, multiplier updates and the unguarded pass together).
    t1 : bool
        Flip films shorter than ``params.t1_length``.
    progress : callable, optional
        Called as ``progress(iteration, residual)`` after every iteration.

    Raises
    ------
    SimulationError
        A film that cannot flip shrinks to nothing, or two films of one face are
        pressed into each other by every step (no equilibrium in this topology);
        names the film(s). The mesh is left at the last accepted iterate, which
        has no crossing films.
    """
    res = NewtonResult()
    # Two long films pressed together at every step (``pair``): the unguarded path goes through such a transient
    # and may come out untangled (it did on the 10^4 foams of foam bench coarsen). So Newton starts afresh from
    # the last untangled state (``snap``) without the crossing guard, and keeps the result only if it ends with
    # no crossing; else the mesh is restored to ``snap`` and the films named.
    pair: tuple[int, int] | None = None
    snap: FoamMesh | None = None
    failed = False  # the unguarded pass ended in an error
    try:
        for strict in (True, False):
            bub = mesh.bubble_ids()
            l0 = float(np.sqrt(np.nanmean(mesh.bubble_areas()[bub]))) if bub.size else 1.0
            x0 = np.nanmean(mesh.xy[mesh.vertex_ids()], axis=0)
            tg = None if targets is None else np.asarray(targets, dtype=float) / l0**2
            lg = params.tension * params.gap
            t1_len, t1_floor = params.t1_length / l0, 0.5 * params.t1_length / l0
            foam = ScaledFoam(mesh, params, x0, l0, tg)
            mu = np.zeros(foam.lay.nb)
            delta_last, radius, rebuilds = 0.0, 0.25, 0
            tangled, last_cross = 0, None  # iterations in a row whose step two films' crossing cut short
            fresh: dict[int, int] = {}  # films flipped lately: iterations left of a local shift on their vertices
            kick = l0 / params.t1_new_length
            stuck: dict[int, int] = {}  # films that cannot flip, held at the chord floor: how many steps in a row
            first = True
            while res.iterations < max_iter:
                grad, data, area, d1, d2 = foam.assemble(mu)
                gmax = float(np.abs(grad).max(initial=0.0))
                res.residual = gmax * lg
                eps = 64 * np.finfo(float).eps
                extent = 1.0 + np.abs(foam.X).max(initial=0.0)
                floor = eps * extent * (1.0 + np.abs(d1).max(initial=0.0))
                if tg is None:  # the gas terms p dA/dx: their round-off grows with the pressure and the foam's extent
                    pmax = np.nanmax(foam._pressure(area), initial=0.0) * l0 / params.tension
                    floor += 4 * np.finfo(float).eps * pmax * extent
                if gmax <= max(ftol, floor):
                    if tg is None:
                        res.converged = True
                        break
                    t = tg[foam.lay.bubbles]
                    if np.max(np.abs(area - t) / t) <= area_rtol:
                        res.converged = True
                        break
                    mu = -d1  # the multiplier update: the pressures at this minimum
                    res.outer += 1
                    res.iterations += 1
                    continue
                res.iterations += 1
                lay = foam.lay
                if fresh:  # a local shift on the vertices of the films flipped lately (see the module docstring)
                    ids = np.fromiter(fresh, dtype=np.int64)
                    rows = np.minimum(np.searchsorted(lay.films, ids), lay.films.size - 1)
                    dofs = lay.idx[rows[lay.films[rows] == ids], :4].ravel()
                    data[lay.pos_d[dofs[dofs >= 0]]] += kick
                step = newton_step(lay, data, grad, d2, delta_last, foam.X, res)
                if step is None:
                    break
                dq, gdq, delta_last = step
                chord0 = chords(foam)
                if t1 and first:  # the films already below the T1 length that the step shrinks flip before it
                    first = False
                    flipped: list[int] = []
                    if _flip_short(mesh, params, foam, t1_len, chord0 - chord_change(foam, dq), res, flipped,
                                   fixed_area=tg is not None):  # fmt: skip
                        fresh.update(dict.fromkeys(flipped, 2))
                        foam, mu, rebuilds = _new_topology(foam, x0, l0, tg, mu, rebuilds)
                        continue
                # The films the step would shrink below half the T1 length are held there (the rest of the foam
                # takes its step); the trust radius (bubble sizes) and, for what holding left, the first such film
                # cap the whole step.
                floor = np.minimum(t1_floor, 0.5 * chord0)
                dq, gdq, held = hold_descending(foam, grad, dq, gdq, floor, d2)
                floor[held] *= 0.99  # a held film ends at its floor: round-off must not cap the step there
                cap, limiting = step_cap(foam, dq, floor)
                alpha = min(1.0, radius / max(float(np.abs(dq).max()), 1e-300), cap)
                length0, _ = foam.values(foam.X, foam.H)
                slope = float(grad @ dq)
                # area errors whose pressure shift psi'' e is far below the next gradient need no height corrector
                fine = min(1e-10, max(1e-14, 1e-3 * gmax**2 / float(np.nanmax(d2, initial=1.0))))
                alpha0 = alpha
                crossed = None
                noise = round_off(length0)
                for k in range(30):
                    X, H, length1, area1 = foam.trial(dq, alpha, area + alpha * gdq, fine=fine)
                    dphi = float(np.sum(length1 - length0)) + foam.dpsi(area, area1, mu)
                    if accepts(dphi, slope, alpha, noise, k == 0, armijo=1e-4):
                        # Phi knows signed areas only: a step through a tangled foam can lower it. Never take one.
                        hit = foam.crossing(X, H) if strict else None
                        if hit is None:
                            break
                        crossed = hit
                    alpha *= 0.5
                else:
                    alpha = 0.0
                # The same two films cutting the step short, iteration after iteration: they are pressed together.
                tangled = tangled + 1 if crossed is not None and crossed == last_cross else int(crossed is not None)
                last_cross = crossed
                force: list[int] = []
                if crossed is not None and tangled >= 4:
                    # A short film pressed into another of its bubble flips (they meet at the Plateau borders' scale);
                    # two long ones pressed together have no way out in this topology.
                    force = _pressed_short(mesh, foam, crossed, 3.0 * t1_len) if t1 else []
                    if not force and tangled >= 12:
                        pair, snap = crossed, mesh.copy()  # the last accepted iterate: no crossing
                        break
                    if force:
                        tangled, last_cross = 0, None
                if alpha == 0.0 and not force:
                    radius *= 0.1
                    continue
                if alpha == 0.0:
                    X, H, alpha = foam.X, foam.H, 1e-300  # no step: only the flip below
                foam.X, foam.H = X, H
                foam.write()
                moved = alpha * float(np.abs(dq).max())
                # The trust radius grows while the line search takes the whole (capped) step, shrinks to what it took.
                radius = min(1.0, max(radius, 2.0 * moved)) if alpha == alpha0 else max(moved, 1e-6)
                if progress is not None:
                    progress(res.iterations, res.residual)
                # A film that cannot flip, held at its floor or limiting the step again and again (or nearly gone):
                # its topology has no equilibrium.
                blocked = [int(i) for i in np.r_[held, [limiting] if limiting >= 0 else []].astype(np.int64)
                           if not (t1 and mesh.can_t1(int(lay.films[i])))]  # fmt: skip
                stuck = {int(lay.films[i]): stuck.get(int(lay.films[i]), 0) + 1 for i in blocked}
                for i in blocked:
                    if stuck[int(lay.films[i])] >= 8 or chord0[i] < 1e-3 * t1_len:
                        _no_equilibrium(mesh, int(lay.films[i]), foam.l0 * chords(foam)[i])
                for f in list(fresh):
                    fresh[f] -= 1
                    if fresh[f] <= 0:
                        del fresh[f]
                flipped = []
                if t1 and _flip_short(mesh, params, foam, t1_len, chord0, res, flipped, fixed_area=tg is not None,
                                      force=force):  # fmt: skip
                    fresh.update(dict.fromkeys(flipped, 2))
                    foam, mu, rebuilds = _new_topology(foam, x0, l0, tg, mu, rebuilds)
            if snap is None or not strict:  # the guarded pass ended, or the unguarded one
                break
    except SimulationError:
        if snap is None:
            raise
        failed = True
    if pair is not None and snap is not None and (failed or first_crossing(mesh, near=params.t1_length) is not None):
        for name in FoamMesh.ARRAYS:
            setattr(mesh, name, getattr(snap, name))
        _tangle(mesh, *pair)
    if tg is not None:
        _, area = foam.values(foam.X, foam.H)
        d1, _ = foam.psi(area, mu)
        res.overpressure = np.full(mesh.n_bubble_slots, np.nan)
        res.overpressure[foam.lay.bubbles] = -d1 * params.tension / l0
    return res


def _new_topology(foam: ScaledFoam, x0: np.ndarray, l0: float, tg: np.ndarray | None, mu: np.ndarray,
                  rebuilds: int) -> tuple[ScaledFoam, np.ndarray, int]:  # fmt: skip
    """The scaled state of ``foam``'s mesh after T1s (the pattern and analysis kept where they hold it, a new
    METIS order every 8th analysis), the multipliers ``mu`` carried over by bubble, and the count of analyses."""
    mesh = foam.m
    mu_slot = np.zeros(mesh.b_halfedge.size)
    mu_slot[foam.lay.bubbles] = mu
    solver = foam.lay.solver
    perm = solver.perm if solver is not None and (rebuilds + 1) % 8 else None
    new = ScaledFoam(mesh, foam.p, x0, l0, tg, perm, previous=foam)
    return new, mu_slot[new.lay.bubbles], rebuilds + (not new.lay.reused)


def _no_equilibrium(mesh: FoamMesh, f: int, chord: float) -> None:
    from foammesh.topology import t1_refusal

    why = t1_refusal(mesh, f) or "T1s are off"
    raise SimulationError(
        f"relax: film {f} shrinks to nothing (chord {chord:.3g}) and cannot flip ({why}): "
        "no equilibrium in this topology",
        element=f"film {f}",
        last_good=mesh.copy(),
    )


def _pressed_short(mesh: FoamMesh, foam: ScaledFoam, pair: tuple[int, int], below: float) -> list[int]:
    """The shorter of two pressed films if its (scaled) chord is below ``below`` and it can flip, else []."""
    ends = mesh.he_origin.reshape(-1, 2)
    chord = {e: float(np.hypot(*(foam.X[ends[e, 1]] - foam.X[ends[e, 0]]))) for e in pair}
    e = min(pair, key=lambda x: chord[x])
    return [e] if chord[e] < below and mesh.can_t1(e) else []


def _tangle(mesh: FoamMesh, f: int, g: int) -> None:
    """Raise the error for two films of one face that every step would push through each other."""
    faces = sorted(
        {int(mesh.he_bubble[h]) for h in (2 * f, 2 * f + 1)} & {int(mesh.he_bubble[h]) for h in (2 * g, 2 * g + 1)}
    )
    names = " and ".join("the outside" if mesh.exterior[b] else f"bubble {b}" for b in faces)
    pinned = any(mesh.pinned[mesh.he_origin[h]] for h in (2 * f, 2 * f + 1, 2 * g, 2 * g + 1))
    why = " (a film on a pinned wall cannot T1 to make way)" if pinned else ""
    raise SimulationError(
        f"relax: films {f} and {g} of {names} are pressed into each other by every step{why}: "
        "no equilibrium in this topology",
        element=f"film {f}",
        last_good=mesh.copy(),
    )


def t2_three_sided(mesh: FoamMesh, f: int, touched: set[int]) -> bool:
    """T2 of a three-sided bubble on film ``f`` (a short film that cannot flip); True if one went.

    The first of the film's two faces that is a three-sided bubble is removed
    (:meth:`foammesh.FoamMesh.t2`; a refused T2 leaves the mesh as it was and the other
    face is tried); it leaves ``touched`` (bubble ids whose areas a batch of topological
    changes moved) and its former neighbours join it.
    """
    nb = mesh.n_bubble_slots
    sides = mesh.bubble_sides()
    for b in (int(mesh.he_bubble[2 * f]), int(mesh.he_bubble[2 * f + 1])):
        if b < nb and sides[b] == 3:
            around = {int(mesh.he_bubble[h ^ 1]) for h in mesh.bubble(b).halfedges()}
            try:
                mesh.t2(b)
            except T1Error:
                continue
            touched.discard(b)
            touched.update(x for x in around if x < nb)
            return True
    return False


def _flip_short(mesh: FoamMesh, params: Params, foam: ScaledFoam, t1_len: float, before: np.ndarray, res: NewtonResult,
                flipped: list[int], *, fixed_area: bool, force: list[int] | None = None) -> bool:  # fmt: skip
    """T1 on every film whose (scaled) chord is below ``t1_len`` and shrank in the last step (chords
    ``before``); True if the topology changed. A short film that grows is left alone (a T1 on it
    would flip back and forth). Films in ``force`` flip whatever their length.

    A short film of a three-sided bubble cannot flip (the bubble would keep two sides):
    at fixed gas the bubble vanishes (T2, as :class:`solvers.dynamics.evolve.Evolver` does);
    at fixed areas it is held and, if it keeps shrinking, named in the error of
    :func:`minimise`.
    """
    chord = chords(foam)
    short = np.flatnonzero(((chord < t1_len) & (chord < before)) | np.isin(foam.lay.films, force or []))
    if not short.size:
        return False
    return flip_films(mesh, params, foam.lay.films[short[np.argsort(chord[short])]], res, flipped,
                      fixed_area=fixed_area)  # fmt: skip


def flip_films(mesh: FoamMesh, params: Params, films: np.ndarray, res: NewtonResult, flipped: list[int], *,
               fixed_area: bool) -> bool:  # fmt: skip
    """T1 on each film of ``films`` (ids, in that order: shortest first) that can flip, to ``t1_new_length``;
    one that cannot is, at fixed gas (not ``fixed_area``), the short film of a three-sided bubble, which then
    vanishes (:func:`t2_three_sided`). The areas of the bubbles around are restored after the batch (T1s and
    T2s move films, not gas). The T1s are appended to ``flipped`` and counted in ``res`` (with the boundary
    T1s and the T2s). True if the topology changed. The rule of :func:`minimise` and of the coarsening
    predictor's T1s (:mod:`solvers.dynamics.coarsen`)."""
    nb = mesh.n_bubble_slots
    areas = mesh.bubble_areas()  # every T1 and T2 of the batch moves films, not gas: restored after them
    touched: set[int] = set()
    quads: set[int] = set()  # every face of the batch's T1s, the outside included
    for f in (int(x) for x in films):
        if mesh.he_origin[2 * f] < 0:
            continue
        if mesh.can_t1(f):
            outside = bool(mesh.exterior[mesh.he_bubble[2 * f]] or mesh.exterior[mesh.he_bubble[2 * f + 1]])
            ev = mesh.t1(f, length=params.t1_new_length)
            touched.update(int(x) for x in ev.bubbles if 0 <= x < nb)
            quads.update(int(x) for x in ev.bubbles)
            flipped.append(f)
            res.t1_count += 1
            res.boundary_t1_count += outside
        elif not fixed_area:
            res.t2_count += t2_three_sided(mesh, f, touched)
    done = bool(touched)
    if done:
        faces = sorted(b for b in touched if mesh.b_halfedge[b] >= 0)
        restore_areas(mesh, faces, areas[faces], within=sorted(quads))
    return done
