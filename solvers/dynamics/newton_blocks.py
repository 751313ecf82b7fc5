"""Newton's relaxation's building blocks: the scaled state of one topology, its step, cap and gauge.

:class:`ScaledFoam` holds a mesh's free unknowns in scaled units (lengths over the
mean bubble size ``l0``), ``Phi``'s value, gradient and augmented matrix at them
(:mod:`solvers.dynamics.newton` for ``Phi`` and the matrix), and the trial step with
its area corrector; :func:`newton_step` solves the step with IPOPT's inertia
correction, :func:`hold_chords` holds the films a step would shrink too far at a chord
floor and :func:`step_cap` caps the whole step at the first one left, :func:`unrigid` takes a
free cluster's rigid motion out of a step, :func:`chords` and :func:`chord_change` give the
films' chords and their change along a step.
:func:`solvers.dynamics.newton.minimise` and :mod:`solvers.dynamics.predictor` build
on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import SuperLU, splu

from foammesh import FoamMesh
from foammesh.crossings import first_crossing_in_faces
from foammesh.crossings import round_off as extent_round_off
from solvers.dynamics.hessian import film_derivatives, film_gradients, film_values, height_area_gradient
from solvers.dynamics.params import Params
from solvers.dynamics.saddle import SaddleLayout


@dataclass
class NewtonResult:
    """What :func:`solvers.dynamics.newton.minimise` did (see :class:`solvers.dynamics.relax.RelaxReport`)."""

    converged: bool = False
    residual: float = np.inf  # largest |grad E| (N)
    iterations: int = 0
    factorisations: int = 0
    t1_count: int = 0
    t2_count: int = 0
    outer: int = 0  # multiplier updates (fixed areas)
    boundary_t1_count: int = 0  # T1s of films with the outside on one side
    overpressure: np.ndarray = field(default_factory=lambda: np.zeros(0))  # per bubble slot (Pa), fixed areas


class ScaledFoam:
    """The scaled state of a mesh and ``Phi``'s pieces at it, for one topology.

    Parameters
    ----------
    mesh : FoamMesh
        The foam (its arrays are read here and written by :meth:`write`).
    params : Params
        Tension, gap, gas exponent, outside pressure (fixed gas) and T1 length.
    x0 : ndarray
        ``(2,)`` origin of the scaled coordinates (mesh units).
    l0 : float
        Length unit of the scaled coordinates (mesh units; the mean bubble size).
    targets : ndarray or None
        Scaled target areas per bubble slot (fixed areas), or None (fixed gas).
    perm : ndarray, optional
        A fill-reducing order for :class:`solvers.dynamics.saddle.SaddleLayout`.
    previous : ScaledFoam, optional
        The state before a batch of T1s: its layout's pattern and PARDISO analysis are
        kept if they hold the new topology (films shorter than :attr:`SPARE` T1 lengths
        get room for their T1 in every new pattern).

    Attributes
    ----------
    X, H : ndarray
        Scaled vertex positions ``(vertex slots, 2)`` and film heights ``(film slots,)``.
    lay : SaddleLayout
        The unknowns' numbering and the augmented matrix's pattern.
    """

    lay: SaddleLayout

    def __init__(self, mesh: FoamMesh, params: Params, x0: np.ndarray, l0: float, targets: np.ndarray | None,
                 perm: np.ndarray | None = None, previous: ScaledFoam | None = None) -> None:  # fmt: skip
        self.m, self.p, self.x0, self.l0 = mesh, params, x0, l0
        self.targets = targets  # scaled areas per bubble slot, or None (fixed gas)
        self.read()
        films = mesh.film_ids()
        ends = mesh.he_origin.reshape(-1, 2)[films]
        spare = films[np.hypot(*(self.X[ends[:, 1]] - self.X[ends[:, 0]]).T) < self.SPARE * params.t1_length / l0]
        self.lay = SaddleLayout(mesh, perm, None if previous is None else previous.lay, spare)
        # Two films of a vertex meeting again closer to it than the T1 length: below the Plateau borders'
        # size, where the model resolves nothing (a new film turning into place after a T1), not a tangle.
        self.near = max(params.t1_length / l0, extent_round_off(mesh, self.X))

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

    def psi(self, area: np.ndarray, mu: np.ndarray, sel: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``psi'`` and ``psi''`` of every bubble at scaled areas ``area`` (of the bubbles ``lay.bubbles[sel]``
        only, with their ``area`` and ``mu``, if ``sel`` is given)."""
        bubbles = self.lay.bubbles if sel is None else self.lay.bubbles[sel]
        if self.targets is not None:
            t = self.targets[bubbles]
            with np.errstate(invalid="ignore", divide="ignore"):
                return -mu + self.rho * (1.0 - t / area), self.rho * t / area**2
        p, l0 = self.p, self.l0
        pres = self._pressure(area, bubbles)
        with np.errstate(invalid="ignore", divide="ignore"):
            return -(pres - p.p_ext) * l0 / p.tension, l0 * p.gamma * pres / (p.tension * area)

    def _pressure(self, area: np.ndarray, bubbles: np.ndarray | None = None) -> np.ndarray:
        p = self.p
        v = p.gap * self.l0**2 * area
        gas = self.m.gas[self.lay.bubbles if bubbles is None else bubbles]
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(area > 0, gas / v**p.gamma, np.nan)

    def dpsi(self, a0: np.ndarray, a1: np.ndarray, mu: np.ndarray, sel: np.ndarray | None = None) -> float:
        """``sum_k psi_k(a1) - psi_k(a0)``, from the differences (no cancellation of large terms); over the
        bubbles ``lay.bubbles[sel]`` only (``a0, a1, mu`` theirs) if ``sel`` is given."""
        da = a1 - a0
        if not np.all(a1 > 0):
            return np.inf
        bubbles = self.lay.bubbles if sel is None else self.lay.bubbles[sel]
        if self.targets is not None:
            t = self.targets[bubbles]
            return float(np.sum(-mu * da + self.rho * (da - t * np.log1p(da / a0))))
        p, l0 = self.p, self.l0
        scale = p.tension * p.gap * l0
        gas = self.m.gas[bubbles]
        lx = np.log1p(da / a0)
        v0 = p.gap * l0**2 * a0
        du = -gas * lx if p.gamma == 1.0 else gas * v0 ** (1 - p.gamma) * np.expm1((1 - p.gamma) * lx) / (p.gamma - 1)
        return float(np.sum(du + p.p_ext * p.gap * l0**2 * da) / scale)

    #: Films shorter than this many T1 lengths get room in the matrix's pattern for their T1 (SaddleLayout's spare).
    SPARE = 2.0

    rho = 1e4  # the fixed areas' stiffness, in units of the Laplace pressure lambda / l0

    def assemble(self, mu: np.ndarray) -> tuple[np.ndarray, ...]:
        """Gradient of ``Phi`` (scaled), the augmented matrix's data without ``delta``, areas, ``psi'``, ``psi''``."""
        lay = self.lay
        nfl = lay.films.size
        gl, gs = np.empty((nfl, 5)), np.empty((nfl, 5))
        hl, hs = np.empty((nfl, 5, 5)), np.empty((nfl, 5, 5))
        film_derivatives(self.X, self.m.he_origin, self.H, lay.films, gl, gs, hl, hs)
        grad, k, area, d1, d2 = self._gather(gl, gs, mu)
        w = (hl + k[:, None, None] * hs).reshape(nfl, 25)
        data = np.zeros(lay.indices.size)
        data += np.bincount(lay.pos_w, weights=w[lay.w_mask], minlength=data.size)
        for sign, mask, pos in zip((1.0, -1.0), lay.g_masks, lay.pos_g, strict=True):
            data += np.bincount(pos, weights=sign * gs[mask], minlength=data.size)
        data[lay.pos_d[lay.n :]] -= 1.0 / d2
        data[lay.pos_d[lay.unit_rows]] = 1.0
        return grad, data, area, d1, d2

    def gradient(self, mu: np.ndarray) -> tuple[np.ndarray, ...]:
        """:meth:`assemble` without the matrix: gradient of ``Phi`` (scaled), areas, ``psi'``, ``psi''``."""
        lay = self.lay
        gl, gs = np.empty((lay.films.size, 5)), np.empty((lay.films.size, 5))
        film_gradients(self.X, self.m.he_origin, self.H, lay.films, gl, gs)
        grad, _, area, d1, d2 = self._gather(gl, gs, mu)
        return grad, area, d1, d2

    def _gather(self, gl: np.ndarray, gs: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, ...]:
        """The films' length and area gradients ``gl, gs`` summed into the gradient of ``Phi`` over the free
        unknowns, with each film's area weight ``k`` (``psi'`` of its left face minus its right's), the
        areas, ``psi'`` and ``psi''``."""
        lay = self.lay
        _, area = self.values(self.X, self.H)
        d1, d2 = self.psi(area, mu)
        d1e = np.r_[d1, 0.0]
        k = d1e[lay.left] - d1e[lay.right]
        slots = np.where(lay.idx_all >= 0, lay.idx_all, lay.n).ravel()  # fixed dofs land in the spare slot n
        grad = np.bincount(slots, (gl + k[:, None] * gs).ravel(), lay.n + 1)
        return grad[: lay.n], k, area, d1, d2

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

    def trial(self, dq: np.ndarray, alpha: float, goal: np.ndarray, corrector=None,
              fine: float = 1e-14) -> tuple[np.ndarray, ...]:  # fmt: skip
        """Scaled positions, heights, film lengths and bubble areas after ``alpha * dq``, areas corrected to ``goal``.

        The second-order correction: the step is linear in the areas, but the areas are
        not, and the bubbles' stiffness (``psi''``, ~1e4 at 1 atm) turns an area error of
        the step's second order into pressure errors that make the Hessian indefinite. So
        the state is then moved by ``d`` with ``K [d; w] = [0; err]``, ``err = goal - areas``,
        solved with the step's own factorisation of ``K`` (a solve, no new factor): ``G d =
        S (S + C)^-1 err`` with ``S = G W^-1 G^T`` and ``C = 1 / psi''`` (~1e-4), so each pass
        leaves ~1e-4 of the error; up to three passes while the error is above 1e-10 (and
        halves). The last digits (errors 1e-14 to 1e-10, near convergence) are taken by the
        least-norm change of the heights alone (:meth:`height_corrector`, simplified Gauss-Newton on
        one LU, up to three passes, to ``fine``), which moves no vertex and so adds no round-off to the
        positions. Newton sets ``fine`` to ``1e-3 g^2 / max psi''`` (``g`` its largest
        gradient component, clipped to ``[1e-14, 1e-10]``): an area error ``e`` shifts a
        pressure by ``psi'' e``, which far from convergence is far below the next
        iteration's gradient, so the corrector's sparse LU is skipped there (on the 10^4
        bench 7 LUs instead of 21, the same iterations and energy to 1e-13).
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
        lu = None
        for _ in range(3):  # the last digits: the least-norm change of heights (simplified Gauss-Newton on them)
            if not fine < worst <= noise:
                break
            if lu is None:  # one LU per trial: the heights' moves (< 1e-10) leave G_h as it was
                g, lu = self.height_corrector(X, H)
                if lu is None:
                    break
            H[lay.films] += g.T @ lu.solve(err)
            length, area = self.values(X, H)
            err = goal - area
            worst = float(np.abs(err).max(initial=0.0))
        return X, H, length, area


def round_off(length: np.ndarray) -> float:
    """The round-off of ``Phi`` (scaled) at film lengths ``length``: ``1e-13 (1 + sum length)``.

    ``Phi`` is a sum over every film, evaluated in differences (:meth:`ScaledFoam.dpsi`),
    yet each film's length is known to a few ulps only; a change of ``Phi`` below this
    cannot be told from zero (on 10^4 bubbles ~3e-9, a force of ~1e-5 film tensions).
    """
    return 1e-13 * (1.0 + float(np.sum(length)))


def accepts(dphi: float, slope: float, alpha: float, noise: float, first: bool, armijo: float = 0.0) -> bool:
    """Whether a line search keeps the trial ``alpha`` of a step: the rule of Newton's and the predictor's.

    Parameters
    ----------
    dphi : float
        ``Phi(trial) - Phi(start)`` (scaled energy; negative: a fall).
    slope : float
        ``grad Phi . dq`` of the whole step (< 0 for a descent direction).
    alpha : float
        The trial's fraction of the step.
    noise : float
        ``Phi``'s round-off (:func:`round_off`).
    first : bool
        Whether this is the line search's first trial of the step (the capped one).
    armijo : float
        Sufficient decrease: the trial is kept if ``dphi < armijo * alpha * slope``.

    Returns
    -------
    bool
        Kept if it lowers ``Phi`` enough, or, on the first trial of a step whose
        predicted fall ``|slope|`` is itself below the round-off (so no trial could
        show a fall, whatever the force), if ``Phi`` rises by no more than the round-off.
    """
    return dphi < (armijo * alpha * slope if armijo else 0.0) or (first and abs(slope) <= noise and dphi <= noise)


def _chord_moves(foam: ScaledFoam, dq: np.ndarray, fidx: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Every film's chord vector ``b - a`` and its change along the step ``dq`` (films ``fidx`` only if given)."""
    lay = foam.lay
    rows = slice(None) if fidx is None else fidx
    ends = foam.m.he_origin.reshape(-1, 2)[lay.films[rows]]
    k = lay.idx_all[rows, :4]  # the ends' coordinates' unknowns (-1: a pinned vertex, which does not move)
    v = np.r_[dq[: 2 * lay.free.size], 0.0][np.where(k >= 0, k, 2 * lay.free.size)]
    return foam.X[ends[:, 1]] - foam.X[ends[:, 0]], v[:, 2:4] - v[:, 0:2]


def step_cap(foam: ScaledFoam, dq: np.ndarray, floor: np.ndarray, fidx: np.ndarray | None = None) -> tuple[float, int]:
    """Largest ``alpha <= 1`` keeping every film's chord above its ``floor`` along ``alpha dq``.

    Parameters
    ----------
    foam : ScaledFoam
        The state the step starts from.
    dq : ndarray
        The step over the unknowns (scaled: free vertex coordinates, then heights).
    floor : ndarray
        Least chord of every film of ``foam.lay.films`` (scaled lengths), or of ``fidx``'s.
    fidx : ndarray, optional
        Only these films (indices into ``foam.lay.films``): every film with an end that
        ``dq`` moves, for a step of a few vertices.

    Returns
    -------
    alpha : float
        The step fraction, in ``(0, 1]``.
    limiting : int
        The film (index into ``foam.lay.films``, or into ``fidx``) that limits it, -1 if none does.
    """
    hit, roots = shrink_roots(foam, dq, floor, fidx)
    if not hit.size:
        return 1.0, -1
    i = int(np.argmin(roots))
    return float(roots[i]), int(hit[i])


def shrink_roots(foam: ScaledFoam, dq: np.ndarray, floor: np.ndarray,
                  fidx: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Films (indices into ``foam.lay.films``, or into ``fidx``) whose chord falls to its ``floor`` along
    ``alpha dq`` with ``alpha < 1``, and those ``alpha`` (0 for a film already at its floor that ``dq``
    shrinks).

    Parameters
    ----------
    foam : ScaledFoam
        The state the step starts from.
    dq : ndarray
        The step over the unknowns (scaled).
    floor : ndarray
        Least chord (scaled) of every film of ``foam.lay.films``, or of ``fidx``'s.
    fidx : ndarray, optional
        Only these films (indices into ``foam.lay.films``).

    Returns
    -------
    hit : ndarray
        The films reaching their floor (indices as ``floor``'s).
    alpha : ndarray
        The step fraction at which each does, in ``[0, 1)``.
    """
    d0, dd = _chord_moves(foam, dq, fidx)
    # |d0 + a dd|^2 = floor^2: a^2 |dd|^2 + 2 a d0.dd + |d0|^2 - floor^2 = 0, smallest positive root.
    qa, qb, qc = (dd * dd).sum(1), 2 * (d0 * dd).sum(1), (d0 * d0).sum(1) - floor**2
    disc = qb * qb - 4 * qa * qc
    hit = np.flatnonzero((qc > 0) & (disc > 0) & (qb < 0) & (qa > 0))
    roots = (-qb[hit] - np.sqrt(disc[hit])) / (2 * qa[hit])
    keep = roots < 1.0
    # A film already at (or, by round-off, below) its floor that the step shrinks: no step at all (root 0).
    # With a floor fixed over many steps (the predictor's) it would else shrink freely from there.
    at = np.flatnonzero((qc <= 0) & (qb < 0))
    return np.r_[hit[keep], at], np.r_[roots[keep], np.zeros(at.size)]


def hold_chords(foam: ScaledFoam, dq: np.ndarray, gdq: np.ndarray, floor: np.ndarray, d2: np.ndarray,
                rounds: int = 4, most: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Newton's step with the chord of every film it would shrink below its ``floor`` held at the floor.

    :func:`step_cap` stops the whole step where the first film reaches its floor; on a
    large foam some film is nearly always about to (it is shrinking to its T1), and all
    the others then take a small fraction of their step, iteration after iteration.
    Here the step is instead the minimiser of Newton's quadratic model subject to the
    linearised chords ``c + u . (db - da)`` of those films equal to their floors (``u``
    the chord's direction): with ``Z = H^-1 J^T`` (one solve with the step's own
    factorisation per held film, all in one call), ``dq' = dq - Z (J Z)^-1 (J dq - r)``,
    ``r = floor - c``; the rest of the foam takes the step that is best given them.
    The true chord is at least its linearisation, so a held film stays at or above its
    floor along the step. The test is repeated on the new step (films it now shrinks
    too far join), up to ``rounds`` times and ``most`` films; what remains is left to
    :func:`step_cap`.

    Parameters
    ----------
    foam : ScaledFoam
        The state the step starts from; its layout holds the step's factorisation.
    dq, gdq : ndarray
        Newton's step over the unknowns (scaled) and the areas' change ``G dq`` it predicts.
    floor : ndarray
        Least chord of every film of ``foam.lay.films`` (scaled lengths).
    d2 : ndarray
        The bubbles' ``psi''`` (the areas' change of a solve is its multiplier part over it).
    rounds, most : int
        Rounds of the test and the most films held.

    Returns
    -------
    dq, gdq : ndarray
        The step and its predicted areas' change (the inputs themselves if no film is held).
    held : ndarray
        Indices into ``foam.lay.films`` of the held films.
    """
    lay = foam.lay
    ends = foam.m.he_origin.reshape(-1, 2)[lay.films]
    d0 = foam.X[ends[:, 1]] - foam.X[ends[:, 0]]
    c0 = np.hypot(*d0.T)
    held = np.zeros(0, dtype=np.int64)
    z = np.zeros((0, lay.size))
    dq1, gdq1 = dq, gdq

    def linear_chords(i: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Linearised chord changes of films ``i`` along steps ``v`` (k, n): ``u . (db - da)``."""
        k = lay.idx_all[i, :4]
        vv = np.concatenate([v[:, : lay.n], np.zeros((v.shape[0], 1))], axis=1)[:, np.where(k >= 0, k, lay.n)]
        u = d0[i] / c0[i, None]
        return u[:, 0] * (vv[:, :, 2] - vv[:, :, 0]) + u[:, 1] * (vv[:, :, 3] - vv[:, :, 1])

    for _ in range(rounds):
        hit, roots = shrink_roots(foam, dq1, floor)
        fresh = ~np.isin(hit, held)
        new = hit[fresh][np.argsort(roots[fresh])][: most - held.size]
        if not new.size:
            break
        rhs = np.zeros((new.size, lay.size))
        u = d0[new] / c0[new, None]
        for col, sign, comp in ((2, 1.0, 0), (3, 1.0, 1), (0, -1.0, 0), (1, -1.0, 1)):
            k = lay.idx[new, col]
            ok = k >= 0
            np.add.at(rhs, (np.flatnonzero(ok), k[ok]), sign * u[ok, comp])
        zn = lay.resolve(rhs)
        if zn is None:
            break
        held, z = np.r_[held, new], np.vstack([z, zn])
        m = linear_chords(held, z).T  # (held, held): J Z, symmetric positive definite for a convex model
        gap = linear_chords(held, dq[None])[0] - (floor[held] - c0[held])
        lam = np.linalg.lstsq(m, gap, rcond=None)[0]
        dq1 = dq - lam @ z[:, : lay.n]
        gdq1 = gdq - (lam @ z[:, lay.n :]) / d2
    if not held.size:
        return dq, gdq, held
    return unrigid(lay, dq1, foam.X), gdq1, held


def hold_descending(foam: ScaledFoam, grad: np.ndarray, dq: np.ndarray, gdq: np.ndarray, floor: np.ndarray,
                    d2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`hold_chords`'s step if it holds a film and still descends (``grad . dq < 0``, ``grad`` the scaled
    gradient), else the step ``dq, gdq`` itself and no held film: the rule of Newton's relaxation and of the
    coarsening predictor. Returns the step, its areas' change and the held films (indices into
    ``foam.lay.films``)."""
    dq1, gdq1, held = hold_chords(foam, dq, gdq, floor, d2)
    if held.size and float(grad @ dq1) < 0:
        return dq1, gdq1, held
    return dq, gdq, held[:0]


def chord_change(foam: ScaledFoam, dq: np.ndarray) -> np.ndarray:
    """The films' chord changes along the step ``dq`` to first order, ``u . (db - da)`` (scaled lengths)."""
    d0, dd = _chord_moves(foam, dq)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nan_to_num((dd * d0).sum(1) / np.hypot(*d0.T))


def chords(foam: ScaledFoam) -> np.ndarray:
    """Chord of every film of ``foam.lay.films`` at ``foam.X`` (scaled lengths, >= 0)."""
    ends = foam.m.he_origin.reshape(-1, 2)[foam.lay.films]
    return np.hypot(*(foam.X[ends[:, 1]] - foam.X[ends[:, 0]]).T)


def newton_step(lay: SaddleLayout, data: np.ndarray, grad: np.ndarray, d2: np.ndarray, delta_last: float,
                 X: np.ndarray, res: NewtonResult) -> tuple[np.ndarray, np.ndarray, float] | None:  # fmt: skip
    """Newton's step ``dq``, the areas' change ``G dq`` it predicts, and the Hessian shift used.

    ``data`` holds the augmented matrix's values over ``lay``'s pattern without shift
    (:meth:`ScaledFoam.assemble`), ``grad`` the scaled gradient, ``d2`` the bubbles'
    ``psi''``, ``X`` the scaled positions (for :func:`unrigid`); every factorisation is
    counted in ``res.factorisations``. Inertia correction (after IPOPT's): first without shift; if the reduced Hessian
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
            return unrigid(lay, x[: lay.n], X), x[lay.n :] / d2, max(delta, delta_last / 3.0)
        delta = max(1e-4, delta_last / 3.0) if delta == 0.0 else 8.0 * delta
    return None


def unrigid(lay: SaddleLayout, dq: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``dq`` less its rigid part (a free cluster's gauge holds three coordinates, which the rest then moves
    around): the least-squares translation and infinitesimal rotation of the vertices' moves is taken out.

    ``dq`` is a step over ``lay``'s unknowns, ``X`` the scaled positions; a foam without
    gauge (pinned vertices) gets ``dq`` back unchanged, else a new array.
    """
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
