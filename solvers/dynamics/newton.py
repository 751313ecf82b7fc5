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
(:class:`solvers.dynamics.saddle.SaddleLayout`) is factored by PARDISO as
symmetric indefinite (SuperLU where MKL is absent); the
inertia tells whether the Hessian is positive definite, and if not (a saddle,
near a T1) ``delta`` grows until it is (IPOPT's inertia correction). The step is
capped by a trust radius (in bubble sizes) and by the first film that would
shrink below half the T1 length; a backtracking line search keeps ``Phi``
decreasing (evaluated in differences, so round-off does not hide a rise) and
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

Everything is computed in scaled units (lengths over the mean bubble size
``l0 = sqrt(mean area)``, energies over ``lambda g l0``), so one code serves foams in
metres, pixels or Evolver's unit-area bubbles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import SuperLU, splu

from foammesh import FoamMesh, T1Error
from foammesh.crossings import first_crossing, first_crossing_in_faces
from solvers.dynamics.conserve import restore_areas
from solvers.dynamics.errors import SimulationError
from solvers.dynamics.hessian import film_derivatives, film_values, height_area_gradient
from solvers.dynamics.params import Params
from solvers.dynamics.saddle import SaddleLayout


@dataclass
class NewtonResult:
    """What :func:`minimise` did (see :class:`solvers.dynamics.relax.RelaxReport` for the fields)."""

    converged: bool = False
    residual: float = np.inf  # largest |grad E| (N)
    iterations: int = 0
    factorisations: int = 0
    t1_count: int = 0
    t2_count: int = 0
    outer: int = 0  # multiplier updates (fixed areas)
    boundary_t1_count: int = 0  # T1s of films with the outside on one side
    overpressure: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per bubble slot (Pa), fixed areas


class _Foam:
    """The scaled state of a mesh and ``Phi``'s pieces at it, for one topology."""

    def __init__(self, mesh: FoamMesh, params: Params, x0: np.ndarray, l0: float, targets: np.ndarray | None,
                 perm: np.ndarray | None = None) -> None:  # fmt: skip
        self.m, self.p, self.x0, self.l0 = mesh, params, x0, l0
        self.targets = targets  # scaled areas per bubble slot, or None (fixed gas)
        self.lay = SaddleLayout(mesh, perm)
        self.read()
        # Two films of a vertex meeting again closer to it than the T1 length: below the Plateau borders'
        # size, where the model resolves nothing (a new film turning into place after a T1), not a tangle.
        self.near = max(params.t1_length / l0, 1e-9 * float(np.ptp(self.X[mesh.vertex_ids()], axis=0).max(initial=0.0)))

    def read(self) -> None:
        """Scaled positions and heights from the mesh."""
        self.X = np.nan_to_num((self.m.xy - self.x0) / self.l0)
        self.H = self.m.height / self.l0

    def write(self) -> None:
        """The scaled state back into the mesh (free vertices and live films only)."""
        lay = self.lay
        self.m.xy[lay.free] = self.x0 + self.l0 * self.X[lay.free]
        self.m.height[lay.films] = self.l0 * self.H[lay.films]

    def crossing(self, X: np.ndarray, H: np.ndarray) -> tuple[int, int] | None:
        """Two films of one face that cross at the scaled state ``(X, H)``, or None."""
        m = self.m
        f, g = first_crossing_in_faces(X, m.he_origin, m.he_next, m.b_halfedge, H, self.near)
        return None if f < 0 else (int(f), int(g))

    def values(self, X: np.ndarray, H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Film lengths and the bubbles' areas (scaled) at ``(X, H)``."""
        lay = self.lay
        length, seg = film_values(X, self.m.he_origin, H, lay.films, np.empty(lay.films.size),
                                  np.empty(lay.films.size))  # fmt: skip
        nb = lay.nb
        area = np.bincount(lay.left_slot, seg, nb + 1) - np.bincount(lay.right_slot, seg, nb + 1)
        return length, area[:nb]  # the outside lands in the spare last slot

    def psi(self, area: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``psi'`` and ``psi''`` of every bubble at scaled areas ``area``."""
        if self.targets is not None:
            t = self.targets[self.lay.bubbles]
            with np.errstate(invalid="ignore", divide="ignore"):
                return -mu + self.rho * (1.0 - t / area), self.rho * t / area**2
        p, l0 = self.p, self.l0
        pres = self._pressure(area)
        with np.errstate(invalid="ignore", divide="ignore"):
            return -(pres - p.p_ext) * l0 / p.tension, l0 * p.gamma * pres / (p.tension * area)

    def _pressure(self, area: np.ndarray) -> np.ndarray:
        p = self.p
        v = p.gap * self.l0**2 * area
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(area > 0, self.m.gas[self.lay.bubbles] / v**p.gamma, np.nan)

    def dpsi(self, a0: np.ndarray, a1: np.ndarray, mu: np.ndarray) -> float:
        """``sum_k psi_k(a1) - psi_k(a0)``, from the differences (no cancellation of large terms)."""
        da = a1 - a0
        if not np.all(a1 > 0):
            return np.inf
        if self.targets is not None:
            t = self.targets[self.lay.bubbles]
            return float(np.sum(-mu * da + self.rho * (da - t * np.log1p(da / a0))))
        p, l0 = self.p, self.l0
        scale = p.tension * p.gap * l0
        gas = self.m.gas[self.lay.bubbles]
        lx = np.log1p(da / a0)
        v0 = p.gap * l0**2 * a0
        du = -gas * lx if p.gamma == 1.0 else gas * v0 ** (1 - p.gamma) * np.expm1((1 - p.gamma) * lx) / (p.gamma - 1)
        return float(np.sum(du + p.p_ext * p.gap * l0**2 * da) / scale)

    rho = 1e4  # the fixed areas' stiffness, in units of the Laplace pressure lambda / l0

    def assemble(self, mu: np.ndarray) -> tuple[np.ndarray, ...]:
        """Gradient of ``Phi`` (scaled), the augmented matrix's data without ``delta``, areas, ``psi'``, ``psi''``."""
        lay = self.lay
        nfl = lay.films.size
        gl, gs = np.empty((nfl, 5)), np.empty((nfl, 5))
        hl, hs = np.empty((nfl, 5, 5)), np.empty((nfl, 5, 5))
        film_derivatives(self.X, self.m.he_origin, self.H, lay.films, gl, gs, hl, hs)
        _, area = self.values(self.X, self.H)
        d1, d2 = self.psi(area, mu)
        d1e = np.r_[d1, 0.0]
        k = d1e[lay.left] - d1e[lay.right]
        grad_local = gl + k[:, None] * gs
        slots = np.where(lay.idx_all >= 0, lay.idx_all, lay.n).ravel()  # fixed dofs land in the spare slot n
        grad = np.bincount(slots, grad_local.ravel(), lay.n + 1)
        w = (hl + k[:, None, None] * hs).reshape(nfl, 25)
        data = np.zeros(lay.indices.size)
        data += np.bincount(lay.pos_w, weights=w[lay.w_mask], minlength=data.size)
        for sign, mask, pos in zip((1.0, -1.0), lay.g_masks, lay.pos_g, strict=True):
            data += np.bincount(pos, weights=sign * gs[mask], minlength=data.size)
        data[lay.pos_d[lay.n :]] -= 1.0 / d2
        data[lay.pos_d[lay.unit_rows]] = 1.0
        return grad[: lay.n], data, area, d1, d2

    def height_corrector(self, X: np.ndarray, H: np.ndarray) -> tuple[sp.csr_matrix, SuperLU | None]:
        """``G_h`` (d areas / d heights) at ``(X, H)`` and the LU of ``G_h G_h^T`` (None if singular)."""
        lay = self.lay
        gh = height_area_gradient(X, self.m.he_origin, H, lay.films, np.empty(lay.films.size))
        cols = np.arange(gh.size)
        rows = np.r_[lay.left_slot, lay.right_slot]  # the outside: a spare row nb, dropped
        g = sp.csr_matrix((np.r_[gh, -gh], (rows, np.r_[cols, cols])), shape=(lay.nb + 1, gh.size))[: lay.nb]
        try:
            return g, splu(
                (g @ g.T).tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
            )
        except RuntimeError:
            return g, None

    def corrector(self) -> tuple[sp.csr_matrix, SuperLU] | None:
        """:meth:`height_corrector` at the current state, None if ``G_h G_h^T`` is singular (for :meth:`trial`)."""
        g, lu = self.height_corrector(self.X, self.H)
        return None if lu is None else (g, lu)

    def trial(self, dq: np.ndarray, alpha: float, goal: np.ndarray, corrector=None) -> tuple[np.ndarray, ...]:
        """Scaled positions, heights, film lengths and bubble areas after ``alpha * dq``, areas corrected to ``goal``.

        The second-order correction: the step is linear in the areas, but the areas are
        not, and the bubbles' stiffness (``psi''``, ~1e4 at 1 atm) turns an area error of
        the step's second order into pressure errors that make the Hessian indefinite. So
        the state is then moved by ``d`` with ``K [d; w] = [0; err]``, ``err = goal - areas``,
        solved with the step's own factorisation of ``K`` (a solve, no new factor): ``G d =
        S (S + C)^-1 err`` with ``S = G W^-1 G^T`` and ``C = 1 / psi''`` (~1e-4), so each pass
        leaves ~1e-4 of the error; up to three passes while the error is above 1e-10 (and
        halves). The last digits (errors 1e-14 to 1e-10, near convergence) are taken by the
        least-norm change of the heights alone (:meth:`height_corrector`, Gauss-Newton, up to
        three passes), which moves no vertex and so adds no round-off to the positions.
        Measured on a 10^4-bubble foam: no Hessian shift is needed after the first
        iterations (31 factorisations in 31 iterations, against 87 in 43 with the heights'
        corrector alone). With ``corrector`` (``(G_h, LU)``, e.g. :meth:`corrector`, or one
        acting on a patch of films) only the heights are corrected, with that ``G_h`` (a
        simplified Gauss-Newton), up to three passes to 1e-14.
        """
        lay = self.lay
        X, H = self.X.copy(), self.H.copy()
        nfree = lay.free.size
        X[lay.free] += alpha * dq[: 2 * nfree].reshape(nfree, 2)
        H[lay.films] += alpha * dq[2 * nfree :]
        length, area = self.values(X, H)
        err = goal - area
        if corrector is not None:
            g, lu = corrector
            for _ in range(3):
                if not np.all(np.isfinite(err)) or np.abs(err).max(initial=0.0) < 1e-14:
                    break
                H[lay.films] += g.T @ lu.solve(err)
                length, area = self.values(X, H)
                err = goal - area
            return X, H, length, area
        rhs = np.zeros(lay.n + lay.nb)
        noise = 1e-10  # below this the heights alone finish (the vertex moves of K's solve add round-off)
        worst = float(np.abs(err).max(initial=0.0))
        for _ in range(3):
            if not worst > noise:  # NaN included
                break
            rhs[lay.n :] = err
            d = lay.resolve(rhs)
            if d is None:
                break
            X1, H1 = X.copy(), H.copy()
            X1[lay.free] += d[: 2 * nfree].reshape(nfree, 2)
            H1[lay.films] += d[2 * nfree : lay.n]
            length1, area1 = self.values(X1, H1)
            err1 = goal - area1
            worst1 = float(np.abs(err1).max(initial=0.0))
            if not worst1 < 0.5 * worst:
                break
            X, H, length, area, err, worst = X1, H1, length1, area1, err1, worst1
        for _ in range(3):  # the last digits: the least-norm change of heights (Gauss-Newton on them)
            if not 1e-14 < worst <= noise:
                break
            g, lu = self.height_corrector(X, H)
            if lu is None:
                break
            H[lay.films] += g.T @ lu.solve(err)
            length, area = self.values(X, H)
            err = goal - area
            worst = float(np.abs(err).max(initial=0.0))
        return X, H, length, area


def _step_cap(foam: _Foam, dq: np.ndarray, floor: np.ndarray) -> tuple[float, int]:
    """Largest ``alpha <= 1`` keeping every film's chord above its ``floor`` along ``alpha dq``, and the
    film (layout index) that limits it (-1 if none)."""
    lay = foam.lay
    nfree = lay.free.size
    dX = np.zeros_like(foam.X)
    dX[lay.free] = dq[: 2 * nfree].reshape(nfree, 2)
    ends = foam.m.he_origin.reshape(-1, 2)[lay.films]
    d0 = foam.X[ends[:, 1]] - foam.X[ends[:, 0]]
    dd = dX[ends[:, 1]] - dX[ends[:, 0]]
    # |d0 + a dd|^2 = floor^2: a^2 |dd|^2 + 2 a d0.dd + |d0|^2 - floor^2 = 0, smallest positive root.
    qa, qb, qc = (dd * dd).sum(1), 2 * (d0 * dd).sum(1), (d0 * d0).sum(1) - floor**2
    disc = qb * qb - 4 * qa * qc
    hit = np.flatnonzero((qc > 0) & (disc > 0) & (qb < 0) & (qa > 0))
    if not hit.size:
        return 1.0, -1
    roots = (-qb[hit] - np.sqrt(disc[hit])) / (2 * qa[hit])
    i = int(np.argmin(roots))
    return (float(roots[i]), int(hit[i])) if roots[i] < 1.0 else (1.0, -1)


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
        or below the round-off floor if that is larger.
    area_rtol : float
        Fixed areas: largest relative area error accepted.
    max_iter : int
        Newton iterations (all topologies and multiplier updates together).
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
    kw = dict(targets=targets, ftol=ftol, area_rtol=area_rtol, max_iter=max_iter, t1=t1, progress=progress)
    try:
        return _minimise(mesh, params, **kw)
    except _TangledError as t:
        pair, first = t.pair, t.res
    # Two long films pressed together at every step. The unguarded path goes through such a transient and may
    # come out untangled (it did on the 10^4 foams of foam bench coarsen): go on from the last untangled state
    # without the guard, and keep the result only if it ends with no crossing.
    snap = mesh.copy()
    try:
        res = _minimise(mesh, params, **kw, strict=False)
    except SimulationError:
        res = None
    if res is None or first_crossing(mesh, near=params.t1_length) is not None:
        for name in FoamMesh.ARRAYS:
            setattr(mesh, name, getattr(snap, name))
        _tangle(mesh, *pair)
    assert res is not None
    for name in ("iterations", "factorisations", "t1_count", "t2_count", "outer", "boundary_t1_count"):
        setattr(res, name, getattr(res, name) + getattr(first, name))
    return res


class _TangledError(Exception):
    """Two films of one face pressed into each other by every step (internal to :func:`minimise`)."""

    def __init__(self, pair: tuple[int, int], res: NewtonResult) -> None:
        super().__init__(pair)
        self.pair, self.res = pair, res


def _minimise(
    mesh: FoamMesh,
    params: Params,
    *,
    targets: np.ndarray | None = None,
    ftol: float = 1e-10,
    area_rtol: float = 1e-11,
    max_iter: int = 500,
    t1: bool = True,
    progress=None,
    strict: bool = True,
) -> NewtonResult:
    """:func:`minimise`; with ``strict``, raise :class:`_TangledError` where two films stay pressed together."""
    res = NewtonResult()
    bub = mesh.bubble_ids()
    l0 = float(np.sqrt(np.nanmean(mesh.bubble_areas()[bub]))) if bub.size else 1.0
    x0 = np.nanmean(mesh.xy[mesh.vertex_ids()], axis=0)
    tg = None if targets is None else np.asarray(targets, dtype=float) / l0**2
    lg = params.tension * params.gap
    t1_len, t1_floor = params.t1_length / l0, 0.5 * params.t1_length / l0
    foam = _Foam(mesh, params, x0, l0, tg)
    mu = np.zeros(foam.lay.nb)
    mu_slot = np.zeros(mesh.b_halfedge.size)
    delta_last, radius, rebuilds = 0.0, 0.25, 0
    tangled, last_cross = 0, None  # iterations in a row whose step two films' crossing cut short
    fresh: dict[int, int] = {}  # films flipped lately: iterations left of a local shift on their vertices
    kick = l0 / params.t1_new_length
    stuck: dict[int, int] = {}  # films that cannot flip, held at the chord floor: how many steps in a row
    while res.iterations < max_iter:
        grad, data, area, d1, d2 = foam.assemble(mu)
        gmax = float(np.abs(grad).max(initial=0.0))
        res.residual = gmax * lg
        eps = 64 * np.finfo(float).eps
        floor = eps * (1.0 + np.abs(foam.X).max(initial=0.0)) * (1.0 + np.abs(d1).max(initial=0.0))
        if tg is None:
            floor += eps * np.nanmax(foam._pressure(area), initial=0.0) * l0 / params.tension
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
        step = _newton_step(lay, data, grad, d2, delta_last, foam.X, res)
        if step is None:
            break
        dq, gdq, delta_last = step
        # Trust radius (bubble sizes) and the first film to shrink below half the T1 length.
        chord0 = _chords(foam)
        cap, limiting = _step_cap(foam, dq, np.minimum(t1_floor, 0.5 * chord0))
        alpha = min(1.0, radius / max(float(np.abs(dq).max()), 1e-300), cap)
        length0, _ = foam.values(foam.X, foam.H)
        slope = float(grad @ dq)
        alpha0 = alpha
        crossed = None
        for _ in range(30):
            X, H, length1, area1 = foam.trial(dq, alpha, area + alpha * gdq)
            dphi = float(np.sum(length1 - length0)) + foam.dpsi(area, area1, mu)
            noise = 1e-13 * (1.0 + float(np.sum(length0)))
            if dphi <= 1e-4 * alpha * slope or (dphi <= noise and alpha == 1.0 and gmax < 1e-6):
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
                raise _TangledError(crossed, res)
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
        if limiting >= 0 and not (t1 and mesh.can_t1(int(lay.films[limiting]))):
            # A film that cannot flip keeps limiting the step: its topology has no equilibrium.
            f = int(lay.films[limiting])
            stuck = {f: stuck.get(f, 0) + 1}
            if stuck[f] >= 8 or chord0[limiting] < 1e-3 * t1_len:
                _no_equilibrium(mesh, f, foam.l0 * _chords(foam)[limiting])
        else:
            stuck = {}
        for f in list(fresh):
            fresh[f] -= 1
            if fresh[f] <= 0:
                del fresh[f]
        flipped: list[int] = []
        if t1 and _flip_short(mesh, params, foam, t1_len, chord0, res, flipped, fixed_area=tg is not None,
                              force=force):  # fmt: skip
            fresh.update(dict.fromkeys(flipped, 2))
            mu_slot[:] = 0.0
            mu_slot[foam.lay.bubbles] = mu
            rebuilds += 1
            solver = foam.lay.solver
            perm = solver.perm if solver is not None and rebuilds % 8 else None  # METIS afresh now and then
            foam = _Foam(mesh, params, x0, l0, tg, perm)
            mu = mu_slot[foam.lay.bubbles]  # the shift and the trust radius carry over
    if tg is not None:
        _, area = foam.values(foam.X, foam.H)
        d1, _ = foam.psi(area, mu)
        res.overpressure = np.full(mesh.n_bubble_slots, np.nan)
        res.overpressure[foam.lay.bubbles] = -d1 * params.tension / l0
    return res


def _chords(foam: _Foam) -> np.ndarray:
    ends = foam.m.he_origin.reshape(-1, 2)[foam.lay.films]
    return np.hypot(*(foam.X[ends[:, 1]] - foam.X[ends[:, 0]]).T)


def _newton_step(lay: SaddleLayout, data: np.ndarray, grad: np.ndarray, d2: np.ndarray, delta_last: float,
                 X: np.ndarray, res: NewtonResult) -> tuple[np.ndarray, np.ndarray, float] | None:  # fmt: skip
    """Newton's step ``dq``, the areas' change ``G dq`` it predicts, and the Hessian shift used.

    Inertia correction (after IPOPT's): first without shift; if the reduced Hessian
    is not positive definite, or the step is not a descent direction, with
    ``max(1e-4, delta_last / 3)`` (the shifts needed lately, fading) and then 8 times
    more each time. Returns the shift to remember. None if no shift below 1e12 works.
    """
    rhs = np.r_[-grad, np.zeros(lay.nb)]
    rhs[lay.unit_rows] = 0.0  # the gauge does not move in the solve
    delta = 0.0
    while delta < 1e12:
        d = data.copy()
        d[lay.pos_d[: lay.n]] += delta
        x, ok = lay.solve(d, rhs)
        res.factorisations += 1
        if x is not None and ok and float(grad @ x[: lay.n]) < 0:
            return _unrigid(lay, x[: lay.n], X), x[lay.n :] / d2, max(delta, delta_last / 3.0)
        delta = max(1e-4, delta_last / 3.0) if delta == 0.0 else 8.0 * delta
    return None


def _unrigid(lay: SaddleLayout, dq: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``dq`` less its rigid part (a free cluster's gauge holds three coordinates, which the rest then moves
    around): the least-squares translation and infinitesimal rotation of the vertices' moves is taken out."""
    if not lay.gauge:
        return dq
    nfree = lay.free.size
    d = dq[: 2 * nfree].reshape(nfree, 2)
    r = X[lay.free] - X[lay.free].mean(axis=0)
    t = d.mean(axis=0)
    w = float(np.sum(r[:, 0] * d[:, 1] - r[:, 1] * d[:, 0]) / max(float(np.sum(r * r)), 1e-300))
    out = dq.copy()
    out[: 2 * nfree] = (d - t - w * np.column_stack([-r[:, 1], r[:, 0]])).ravel()
    return out


def _no_equilibrium(mesh: FoamMesh, f: int, chord: float) -> None:
    from foammesh.topology import t1_refusal

    why = t1_refusal(mesh, f) or "T1s are off"
    raise SimulationError(
        f"relax: film {f} shrinks to nothing (chord {chord:.3g}) and cannot flip ({why}): "
        "no equilibrium in this topology",
        element=f"film {f}",
        last_good=mesh.copy(),
    )


def _pressed_short(mesh: FoamMesh, foam: _Foam, pair: tuple[int, int], below: float) -> list[int]:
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


def _flip_short(mesh: FoamMesh, params: Params, foam: _Foam, t1_len: float, before: np.ndarray, res: NewtonResult,
                flipped: list[int], *, fixed_area: bool, force: list[int] | None = None) -> bool:  # fmt: skip
    """T1 on every film whose (scaled) chord is below ``t1_len`` and shrank in the last step (chords
    ``before``); True if the topology changed. A short film that grows is left alone (a T1 on it
    would flip back and forth). Films in ``force`` flip whatever their length.

    A short film of a three-sided bubble cannot flip (the bubble would keep two sides):
    at fixed gas the bubble vanishes (T2, as :class:`solvers.dynamics.evolve.Evolver` does);
    at fixed areas it is held and, if it keeps shrinking, named in the error of
    :func:`minimise`.
    """
    chords = _chords(foam)
    short = np.flatnonzero(((chords < t1_len) & (chords < before)) | np.isin(foam.lay.films, force or []))
    if not short.size:
        return False
    nb = mesh.n_bubble_slots
    areas = mesh.bubble_areas()  # every T1 and T2 of the batch moves films, not gas: restored after them
    touched: set[int] = set()
    quads: set[int] = set()  # every face of the batch's T1s, the outside included
    for i in short[np.argsort(chords[short])]:
        f = int(foam.lay.films[i])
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
            sides = mesh.bubble_sides()
            for b in (int(mesh.he_bubble[2 * f]), int(mesh.he_bubble[2 * f + 1])):
                if b < nb and sides[b] == 3:
                    around = {int(mesh.he_bubble[h ^ 1]) for h in mesh.bubble(b).halfedges()}
                    try:
                        mesh.t2(b)
                    except T1Error:  # a T2 refused leaves the mesh as it was
                        continue
                    touched.discard(b)
                    touched.update(x for x in around if x < nb)
                    res.t2_count += 1
                    break
    done = bool(touched)
    if done:
        faces = sorted(b for b in touched if mesh.b_halfedge[b] >= 0)
        restore_areas(mesh, faces, areas[faces], within=sorted(quads))
    return done
