"""The predictor of quasi-static coarsening: local repairs, the tangent step, chord and Newton steps on one analysis.

After a gas step at fixed geometry every bubble's pressure is off by ``P0 dgas / gas``
(~1e3 Pa for a 1% change at 1 atm, against Laplace pressures of ~10 Pa): the curvature
term ``psi' grad^2 A`` of Newton's Hessian (:mod:`solvers.dynamics.newton`) is then a
hundred times too large, the Hessian is indefinite, and :func:`solvers.relax` spends its
first iterations on inertia corrections (shifts ~1e4) and crawls back from them. The
equilibrium moves smoothly with the gas, though, so the tangent step from the last
equilibrium lands close to the new one: Newton's step ``K_ref dq = -grad Phi(gas_new)``
with the matrix ``K_ref`` assembled at the reference gas ``gas_ref = P_ref g A`` (the
pressures of the last equilibrium at the current areas, at which the geometry is at
equilibrium) and the gradient at the new gas (:func:`predict`). Chord steps (the same
factorisation, the new gradient) follow while they cut the force fourfold, fresh
factorisations otherwise, all on one matrix analysis, until :func:`solvers.relax`'s own
force criterion holds; if no film is then below the T1 length, relax would stop at once.

Where a bubble vanished (T1s and a T2 within the step) the geometry is far from
equilibrium in a small patch (angles off by tens of degrees): there the linearisation
is wrong, and a globally shifted Newton step would damp the whole foam for one patch.
So first the vertices whose force at ``gas_ref`` is not small, and the ones a film away
from them, are relaxed alone (:func:`solvers.dynamics.patches.relax_patches`): Newton on their coordinates and
the heights of their films, everything else held, with a dense reduced Hessian
``W + G^T diag(psi'') G`` shifted only as much as that patch needs. Every step is capped
so no film shrinks below half the T1 length (a global step first holds the films it would
shrink that far at that floor, :func:`~solvers.dynamics.newton_blocks.hold_descending`, so the
rest of the foam takes its whole step), its areas are corrected to the linear
prediction (the corrector of ``ScaledFoam.trial``; on the patch's films for a patch), and it is
kept only if it lowers ``Phi``.

The same local repair runs again before every fresh Newton step that starts far from
convergence (forces above 100 times the tolerance), at the new gas, on the vertices whose
force is above a tenth of the largest: what the tangent step leaves is concentrated where
bubbles shrank fastest or vanished, and there the whole foam's matrix is indefinite (a
global shift of 0.4-3 film tensions, 6-7 factorisations to find, then damped steps); once
those patches are relaxed alone the global matrix needs no shift. 3000 bubbles, 21 gas
steps: 71 -> 42 factorisations, 260 -> 200 global steps, 26 -> 21 CPU s, the same T2s.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from foammesh import FoamMesh
from solvers.dynamics.newton_blocks import (
    NewtonResult,
    ScaledFoam,
    accepts,
    chords,
    hold_descending,
    newton_step,
    round_off,
    step_cap,
    unrigid,
)
from solvers.dynamics.params import Params
from solvers.dynamics.pardiso import quiet_blas
from solvers.dynamics.patches import relax_patches


def predict(mesh: FoamMesh, params: Params, gas_ref: np.ndarray, *, ftol: float = 1e-10, max_steps: int = 20,
            patch_force: float = 1e-3, order: tuple | None = None,
            previous: ScaledFoam | None = None) -> dict[str, Any]:  # fmt: skip
    """Move ``mesh`` from the equilibrium at ``gas_ref`` towards the one at its own gas (module docstring).

    Parameters
    ----------
    mesh : FoamMesh
        The foam with its new gas contents; its free vertices and heights move in place.
    params : Params
        Tension, gap, gas exponent, outside pressure, T1 lengths.
    gas_ref : ndarray
        Gas (J) per bubble slot at which the current geometry is at equilibrium but for a
        few patches (e.g. the last equilibrium's pressures times the current volumes).
    ftol : float
        Stop when the largest force is below ``ftol * lambda g`` (N) or its round-off floor,
        :func:`solvers.relax`'s criterion.
    max_steps : int
        Tangent, chord and Newton steps (one topology, one analysis of the matrix): a chord
        step (the last factorisation, the new gradient) while the steps cut the force by 4
        or more, a fresh factorisation otherwise; a chord step the line search refuses is
        retaken as a fresh Newton step.
    patch_force : float
        Vertices with a force above this (in film tensions ``lambda g``) at ``gas_ref``, and
        their neighbours, are relaxed alone first.
    order : tuple, optional
        ``out["order"]`` of the previous call: its fill-reducing order, carried over to this
        topology (the unknowns that survive keep their places, new ones go last), so the
        matrix analysis skips the nested dissection.
    previous : ScaledFoam, optional
        ``out["foam"]`` of a call on this foam before a batch of T1s (the same vertices,
        films and bubbles): its matrix pattern and PARDISO analysis are kept where they
        hold the new topology (:class:`~solvers.dynamics.newton_blocks.ScaledFoam`).

    Returns
    -------
    dict
        ``patch_vertices``, ``patch_iterations`` (local Newton steps), ``steps`` (global
        steps taken), ``factorisations``, ``forces_met`` (the force criterion met, or met everywhere but at
        the ends of ``pressed`` films held at their chord floor by the last step: films a T1 is due on),
        ``converged`` (that, and no film below the T1 length: :func:`solvers.relax` would do
        nothing more), ``residual``
        (largest force, N), ``order`` (for the next call; None once its fill grew :data:`REFILL` times,
        ``reordered`` then True), ``foam`` (the scaled state, for ``previous``).
    """
    out: dict[str, Any] = {"patch_vertices": 0, "patch_iterations": 0, "steps": 0, "factorisations": 0,
                           "converged": False, "forces_met": False, "pressed": 0, "residual": np.inf}  # fmt: skip
    bub = mesh.bubble_ids()
    if not bub.size:
        return out
    l0 = float(np.sqrt(np.nanmean(mesh.bubble_areas()[bub])))
    x0 = np.nanmean(mesh.xy[mesh.vertex_ids()], axis=0)
    gas_new = mesh.gas.copy()
    res = NewtonResult()
    with quiet_blas():
        perm = _carry_order(order, mesh)
        foam = ScaledFoam(mesh, params, x0, l0, None, perm, previous)
        out["foam"] = foam
        lay = foam.lay
        metis = perm is None and not lay.reused
        fill0 = None if metis or order is None else order[4]
        if lay.solver is not None and (order is not None or metis):  # a dropped order's analysis kept: not carried
            out["order"] = (lay.free, lay.films, lay.bubbles, lay.solver.perm.copy(), fill0)  # its METIS fill
        mu = np.zeros(lay.nb)
        # The global steps hold the films they would shrink below ``floor`` there (hold_descending): capped as a
        # whole at the first film reaching it (a bubble shrinking fast somewhere), the tangent step left a few
        # per cent of the gas step's pressure error all over the foam (10^4 bubbles: the force 976 -> 89 film
        # tensions at a cap of 0.93, then an indefinite matrix, 10 factorisations for a shift of 1.7e3). The
        # floor is fixed for the call: half the T1 length, or half a shorter film's chord at the start. Half
        # the current chord, as relax's (which flips such films after every step), let a film that wants to
        # vanish halve at every step of a pass: 30 patch iterations took one of a 7554-bubble raft to 1e-10 of
        # the T1 length, and its matrix then needed inertia corrections until the prediction tangled.
        floor = np.minimum(0.5 * params.t1_length / l0, 0.5 * chords(foam))
        mesh.gas[bub] = gas_ref[bub]
        try:
            grad, data, area, _, d2 = foam.assemble(mu)
            hot = _hot_vertices(foam, grad, patch_force)
            if hot.size:
                out["patch_vertices"] = int(hot.size)
                out["patch_iterations"] = relax_patches(foam, params, hot, mu, floor=floor)
                _, data, _, _, d2 = foam.assemble(mu)
        finally:
            mesh.gas[:] = gas_new
        grad, area, d1, _ = foam.gradient(mu)  # at the new gas; the matrix stays the one at gas_ref
        step = newton_step(lay, data, grad, d2, 0.0, foam.X, res)  # the tangent step: K at gas_ref
        delta = 0.0 if step is None else step[2]  # the Hessian shift lately needed, fading (newton_step)
        corrector = foam.corrector()  # kept for all steps (a simplified Gauss-Newton)
        gmax = float(np.abs(grad).max())
        chord = False  # the step at hand is a chord step (the last factor's)
        while step is not None and out["steps"] < max_steps:
            dq, gdq, _ = step
            dq, gdq, held = hold_descending(foam, grad, dq, gdq, floor, d2)
            if not _take(foam, floor, dq, gdq, area, mu, corrector, slope=float(grad @ dq), held=held):
                if not chord:
                    break
                grad, data, area, d1, d2 = foam.assemble(mu)  # a fresh matrix where the chord step failed
                step, chord = newton_step(lay, data, grad, d2, delta, foam.X, res), False
                delta = delta if step is None else step[2]
                continue
            out["steps"] += 1
            grad, area, d1, d2_now = foam.gradient(mu)  # the matrix only if a fresh Newton step follows
            g1 = float(np.abs(grad).max())
            out["residual"] = g1 * params.tension * params.gap
            tol = max(ftol, _floor(foam, area, d1))
            if g1 <= tol or (held.size and _pressed_only(lay, grad, held, max(tol, _PRESSED_TOL))):
                out["forces_met"] = True  # or met but on films pressed to their floor: they are to flip
                out["pressed"] = int(held.size) if g1 > tol else 0
                out["converged"] = bool(np.all(chords(foam) >= params.t1_length / l0))
                break
            # A chord step (the factor of the last matrix) while that converges fast, and near round-off.
            if lay.solver is not None and (g1 < 0.25 * gmax or g1 < 100 * tol):
                rhs = np.r_[-grad, np.zeros(lay.nb)]
                rhs[lay.unit_rows] = 0.0
                x = lay.resolve(rhs)
                step = None
                if x is not None and float(grad @ x[: lay.n]) < 0:
                    step = (unrigid(lay, x[: lay.n], foam.X), x[lay.n :] / d2, 0.0)
                chord = True
            else:
                if g1 > 100 * tol:  # far off still: relax where the force is alone first (a local shift)
                    out["patch_iterations"] += _relax_hot(foam, params, grad, max(patch_force, 0.1 * g1), mu, out,
                                                          floor)  # fmt: skip
                grad, data, area, d1, d2 = foam.assemble(mu)
                step, chord = newton_step(lay, data, grad, d2, delta, foam.X, res), False
                delta = delta if step is None else step[2]
            gmax = g1
    out["factorisations"] = res.factorisations
    if lay.solver is not None and res.factorisations:
        fill = lay.solver.nnz_factors() / max(lay.rptr.size - 1, 1)
        if metis:
            out["order"] = out["order"][:4] + (fill,)
        elif fill0 is not None and fill > REFILL * fill0:
            out["order"], out["reordered"] = None, True
    return out


#: A carried fill-reducing order is dropped (``out["order"]`` None: METIS orders the next call afresh) once its
#: factors hold this many times the entries per row they held when METIS made it. Carried over every step, the
#: order of a 10^4 raft decayed as its T1s and T2s renumbered it: a factorisation took 0.065 s at 7900
#: bubbles and 0.51 s at 5000.
REFILL = 1.2


_HOT_MAX = 600  # vertices of a second patch pass at most (dense blocks of ~2000 unknowns)


def _relax_hot(foam: ScaledFoam, params: Params, grad: np.ndarray, force: float, mu: np.ndarray,
               out: dict[str, Any], floor: np.ndarray) -> int:  # fmt: skip
    """:func:`~solvers.dynamics.patches.relax_patches` on the vertices with a force above ``force`` and their
    neighbours; its iterations."""
    hot = _hot_vertices(foam, grad, force)
    if not hot.size or hot.size > min(_HOT_MAX, 0.1 * foam.lay.free.size):  # local only: the dense blocks
        return 0  # grow as the square of the patch (a force spread over the foam is the global step's job)
    out["patch_vertices"] += int(hot.size)
    return relax_patches(foam, params, hot, mu, floor=floor)


def _carry_order(order: tuple | None, mesh: FoamMesh) -> np.ndarray | None:
    """A fill-reducing order of the previous topology's matrix (``order``) mapped onto the unknowns of
    ``mesh``'s (vertex coordinates, bubble rows: the matrix PARDISO factors, :class:`SaddleLayout`'s with
    the heights eliminated)."""
    if order is None:
        return None
    free0, _, bub0, perm0 = order[:4]
    free = np.flatnonzero((mesh.v_halfedge >= 0) & ~mesh.pinned)
    bub = mesh.bubble_ids()
    n = 2 * free.size
    size = n + bub.size

    def place(old: np.ndarray, new: np.ndarray) -> np.ndarray:
        i = np.minimum(np.searchsorted(new, old), max(new.size - 1, 0))
        return np.where((new.size > 0) & (new[i] == old), i, -1) if new.size else np.full(old.size, -1)

    pv = place(free0, free)
    rows_v = np.column_stack([2 * pv, 2 * pv + 1]).ravel()
    rows_v[np.repeat(pv < 0, 2)] = -1
    pb = place(bub0, bub)
    new_of_old = np.r_[rows_v, np.where(pb >= 0, n + pb, -1)]
    if new_of_old.size != perm0.size:
        return None
    seq = new_of_old[perm0]
    seq = seq[seq >= 0]
    seen = np.zeros(size, dtype=bool)
    seen[seq] = True
    return np.r_[seq, np.flatnonzero(~seen)].astype(np.int32)


#: Largest scaled force (film tensions) off the pressed films at which :func:`predict` stops for their T1s.
#: The pass after the T1s must meet the force criterion itself, so this needs only to tell a film pressed
#: to its floor (forces of ~1e-2 on its ends) from one the rest of the foam's relaxation may still free:
#: to 1e-10 the chord steps' linear rate took up to 3 more global steps and a refused step left it at 1.5e-10.
_PRESSED_TOL = 1e-6


def _pressed_only(lay: Any, grad: np.ndarray, held: np.ndarray, tol: float) -> bool:
    """Whether the scaled gradient ``grad`` is below ``tol`` but at the end vertices of the ``held`` films
    (layout film indices): the equilibrium with those films held at their floor, where the rest of the foam
    is relaxed and they are pressed shorter (a T1 is due; :func:`predict` stops there)."""
    g = np.abs(grad)
    ends = lay.idx_all[held, :4].ravel()
    g[ends[ends >= 0]] = 0.0
    return bool(g.max(initial=0.0) <= tol)


def _floor(foam: ScaledFoam, area: np.ndarray, d1: np.ndarray) -> float:
    """The round-off floor of the scaled gradient (as :func:`solvers.dynamics.newton.minimise`'s, fixed gas)."""
    eps = 64 * np.finfo(float).eps
    floor = eps * (1.0 + np.abs(foam.X).max(initial=0.0)) * (1.0 + np.abs(d1).max(initial=0.0))
    return floor + eps * float(np.nanmax(foam._pressure(area), initial=0.0)) * foam.l0 / foam.p.tension


def _take(foam: ScaledFoam, floor: np.ndarray, dq: np.ndarray, gdq: np.ndarray, area: np.ndarray, mu: np.ndarray,
          corrector: object, radius: float = np.inf, slope: float = -np.inf,
          held: np.ndarray | None = None) -> bool:  # fmt: skip
    """Take ``dq`` (capped by ``radius`` and so no film shrinks below half the T1 length, halved until ``Phi``
    falls) into the mesh; False if no step of up to 8 halvings lowers ``Phi``.

    ``Phi`` is a sum over every film, known to ~1e-13 of the total length: a Newton step whose predicted
    fall (``|slope| = |grad . dq|`` and less) is below that round-off cannot show a fall, so its first
    (capped) trial is then kept if ``Phi`` rises by no more than the round-off. On 10^4 bubbles that is a
    force of ~1e-5 film tensions, well above the convergence criterion (the old test, forces below 1e-6,
    stopped the predictor there and left the last digits to relax)."""
    if held is not None and held.size:
        floor = floor.copy()
        floor[held] *= 0.99  # a held film ends at its floor: round-off must not cap the step there
    cap, _ = step_cap(foam, dq, floor)
    alpha = min(cap, radius / max(float(np.abs(dq).max()), 1e-300))
    length0, _ = foam.values(foam.X, foam.H)
    noise = round_off(length0)  # as minimise's: a converging step may not show a fall
    for k in range(8):
        X, H, length1, area1 = foam.trial(dq, alpha, area + alpha * gdq, corrector)
        dphi = float(np.sum(length1 - length0)) + foam.dpsi(area, area1, mu)
        if accepts(dphi, slope, alpha, noise, k == 0):
            foam.X, foam.H = X, H
            foam.write()
            return True
        alpha *= 0.5
    return False


def _hot_vertices(foam: ScaledFoam, grad: np.ndarray, force: float) -> np.ndarray:
    """Layout indices (into ``lay.free``) of the vertices with a force above ``force``, and of their neighbours."""
    lay, m = foam.lay, foam.m
    nfree = lay.free.size
    fv = np.hypot(*grad[: 2 * nfree].reshape(nfree, 2).T)
    hot_v = lay.free[fv > force]
    if not hot_v.size:
        return np.zeros(0, dtype=np.int64)
    ends = m.he_origin.reshape(-1, 2)[lay.films]
    touch = np.isin(ends, hot_v).any(axis=1)
    ring = np.unique(ends[touch])
    idx = np.minimum(np.searchsorted(lay.free, ring), nfree - 1)
    return idx[lay.free[idx] == ring]
