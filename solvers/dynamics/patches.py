"""Local Newton on patches of a foam: a few vertices relaxed with the rest of the foam held.

Where bubbles vanished in a coarsening step the geometry is far from equilibrium in small
patches (angles off by tens of degrees), and a global Newton step would be damped for the
whole foam by one patch (:mod:`solvers.dynamics.predictor`). So the free vertices with a
large force, and the ones a film away, are relaxed alone first: Newton on their coordinates
and on the heights of their films (the patch's films: every film with a patch vertex),
everything else held, with a dense reduced Hessian ``W + G^T diag(psi'') G`` per connected
patch, shifted only as much as that patch needs.

Everything is local to the patch's films and the bubbles on them: the energy ``Phi`` of the
foam changes only through their lengths and those bubbles' areas, so a trial step evaluates
those films alone (the bubbles' areas follow from their values at the start plus the patch
films' change), the step cap and chord floor look at those films alone, and the area
corrector (the least-norm change of the patch films' heights putting the patch bubbles'
areas on the step's linear prediction) is solved patch by patch. A patch iteration thus
costs the same in a foam of 10^3 or 10^5 bubbles; it used to evaluate the whole foam for
every trial (10^4 bubbles: 55 of 147 s of a run's first 24 steps, a dense least squares
over every patch bubble at once 23 s of it).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cho_factor, cho_solve
from scipy.sparse.csgraph import connected_components

from solvers.dynamics.hessian import film_derivatives, film_values, height_area_gradient
from solvers.dynamics.newton_blocks import ScaledFoam, shrink_roots
from solvers.dynamics.params import Params

#: Unknowns of one connected patch at most (its dense block grows as their square, its solve as their cube):
#: larger ones are left to the global Newton step. A 1000-bubble raft had a first patch pass over most of the
#: foam (one part of thousands of unknowns, minutes in a dense matrix product, 1.3 GB).
PATCH_MAX = 2000


def relax_patches(foam: ScaledFoam, params: Params, hot: np.ndarray, mu: np.ndarray, iters: int = 30,
                  tol: float = 1e-6, floor: np.ndarray | None = None) -> int:  # fmt: skip
    """Newton on the coordinates of the free vertices ``hot`` and the heights of their films, the rest held.

    Parameters
    ----------
    foam : ScaledFoam
        The foam's scaled state; its positions and heights (and the mesh's) move in place.
    params : Params
        T1 length (no film's chord falls below half of it, nor below half its chord at the start).
    hot : ndarray
        Layout indices (into ``foam.lay.free``) of the vertices to move.
    mu : ndarray
        Multipliers of the bubbles (zero at fixed gas), per layout bubble.
    iters : int
        Newton iterations at most.
    tol : float
        Stop when the patch's largest gradient component (scaled, in film tensions) is below this.
    floor : ndarray, optional
        Least chord (scaled) of every film of ``foam.lay.films`` instead: a caller's floor that holds
        over several calls. Fixed over the iterations either way: a floor of half the current chord let a
        film that wants to vanish halve at every iteration (to 1e-10 of the T1 length in 30). A patch
        whose step would shrink one of its films below the floor takes the part of its step up to there;
        the other patches take theirs.

    Returns
    -------
    int
        The iterations done. Connected patches of more than :data:`PATCH_MAX` unknowns are
        not moved (left to the global step).
    """
    patch = _Patch(foam, hot)
    big = [rows for rows, _, _ in patch.parts if rows.size > PATCH_MAX]
    if big:  # keep the hot vertices of the small patches only
        drop = np.concatenate(big)
        gone = patch.layout_vertex[drop[drop < patch.nv]]
        patch = _Patch(foam, hot[~np.isin(hot, gone)])
    if not patch.dofs.size:
        return 0
    if floor is None:
        chord0 = np.hypot(*(foam.X[patch.ends[:, 1]] - foam.X[patch.ends[:, 0]]).T)
        patch.floor = np.minimum(0.5 * params.t1_length / foam.l0, 0.5 * chord0)
    else:
        patch.floor = floor[patch.fidx]
    radius = 0.1
    it = 0
    for it in range(1, iters + 1):
        g, blocks, d2 = patch.system(mu)
        if float(np.abs(g).max()) < tol:
            return it - 1
        dq = np.zeros(patch.dofs.size)
        gdq = np.zeros(patch.bub.size)
        for (rows, cols, _), (w, gc) in zip(patch.parts, blocks, strict=True):  # each patch alone: its own shift
            x = _shifted_solve(w + (gc * d2[cols]) @ gc.T, -g[rows])
            if x is None:
                return it
            dq[rows] = x
            gdq[cols] = gc.T @ x
        moved = patch.take(dq, gdq, mu, radius)
        if moved is None:
            radius *= 0.25
            if radius < 1e-6:
                return it
            continue
        radius = min(1.0, max(radius, 2.0 * moved))
    return it


class _Patch:
    """The unknowns, films and bubbles of the patches around ``hot``, and their local energy."""

    def __init__(self, foam: ScaledFoam, hot: np.ndarray) -> None:
        lay, m = foam.lay, foam.m
        self.foam = foam
        nfree = lay.free.size
        gauge = set(int(g) for g in lay.gauge)
        vdofs = np.array([d for i in hot for d in (2 * int(i), 2 * int(i) + 1) if d not in gauge], dtype=np.int64)
        ends = m.he_origin.reshape(-1, 2)[lay.films]
        self.fidx = fidx = np.flatnonzero(np.isin(ends, lay.free[hot]).any(axis=1))
        self.films = lay.films[fidx]
        self.ends = ends[fidx]
        self.dofs = dofs = np.r_[vdofs, 2 * nfree + fidx]
        self.nv = vdofs.size
        self.layout_vertex = vdofs // 2  # per vertex unknown: its vertex's index into lay.free
        self.vertex, self.coord = lay.free[self.layout_vertex], vdofs % 2
        sides = np.r_[lay.left[fidx], lay.right[fidx]]
        self.bub = bub = np.unique(sides[sides >= 0])  # layout bubble indices
        nd, nbub = dofs.size, bub.size
        local = np.full(lay.n + 1, -1, dtype=np.int64)
        local[dofs] = np.arange(nd)
        self.li = li = local[np.where(lay.idx[fidx] >= 0, lay.idx[fidx], lay.n)]  # (films, 5), -1 off the patch
        self.on = on = li >= 0
        bpos = np.full(lay.nb + 1, nbub, dtype=np.int64)  # the outside and bubbles off the patch: spare slot
        bpos[bub] = np.arange(nbub)
        self.lslot = bpos[np.where(lay.left[fidx] >= 0, lay.left[fidx], lay.nb)]
        self.rslot = bpos[np.where(lay.right[fidx] >= 0, lay.right[fidx], lay.nb)]
        self.pair = pair = on[:, :, None] & on[:, None, :]
        w_rows = np.broadcast_to(li[:, :, None], pair.shape)[pair]
        w_cols = np.broadcast_to(li[:, None, :], pair.shape)[pair]
        self.g_sel = [on & (slot < nbub)[:, None] for slot in (self.lslot, self.rslot)]
        g_rows = np.concatenate([li[s] for s in self.g_sel])
        slots = (self.lslot, self.rslot)
        g_cols = np.concatenate(
            [np.broadcast_to(sl[:, None], li.shape)[s] for sl, s in zip(slots, self.g_sel, strict=True)]
        )
        self.parts = _parts(li, on, self.lslot, self.rslot, nd, nbub)
        # Where every entry of W and G^T lands in its patch's dense blocks.
        dof_part, dof_loc, bub_loc = (
            np.zeros(nd, dtype=np.int64),
            np.zeros(nd, dtype=np.int64),
            np.zeros(nbub, dtype=np.int64),
        )
        self.film_part = np.zeros(self.films.size, dtype=np.int64)
        self.bub_part = np.zeros(nbub, dtype=np.int64)
        for i, (rows, cols, films) in enumerate(self.parts):
            dof_part[rows], dof_loc[rows], bub_loc[cols] = i, np.arange(rows.size), np.arange(cols.size)
            self.film_part[films], self.bub_part[cols] = i, i
        self.dof_part = dof_part
        w_of, g_of = dof_part[w_rows], dof_part[g_rows]
        self.scatter = []
        for i, (rows, cols, _) in enumerate(self.parts):
            ws, gsel = np.flatnonzero(w_of == i), np.flatnonzero(g_of == i)
            self.scatter.append((ws, dof_loc[w_rows[ws]] * rows.size + dof_loc[w_cols[ws]],
                                 gsel, dof_loc[g_rows[gsel]] * cols.size + bub_loc[g_cols[gsel]]))  # fmt: skip
        # The patch bubbles' areas: their values now less the patch films' part, plus that part at any state.
        _, area = foam.values(foam.X, foam.H)
        self.length, seg = self.values(foam.X, foam.H, np.zeros(nbub))
        self.base = area[bub] - seg
        self.area = area[bub]

    def values(self, X: np.ndarray, H: np.ndarray, base: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The patch films' lengths and the patch bubbles' areas (scaled) at ``(X, H)``."""
        n, nbub = self.films.size, self.bub.size
        length, seg = film_values(X, self.foam.m.he_origin, H, self.films, np.empty(n), np.empty(n))
        part = np.bincount(self.lslot, seg, nbub + 1)[:nbub] - np.bincount(self.rslot, seg, nbub + 1)[:nbub]
        return length, (self.base if base is None else base) + part

    def system(self, mu: np.ndarray) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray]], np.ndarray]:
        """The patch's gradient, per patch its dense Hessian block ``W`` and ``G^T`` (its dofs x its bubbles:
        d area / d dof), and the patch bubbles' ``psi''``."""
        foam = self.foam
        n, nd = self.films.size, self.dofs.size
        gl, gs = np.empty((n, 5)), np.empty((n, 5))
        hl, hs = np.empty((n, 5, 5)), np.empty((n, 5, 5))
        film_derivatives(foam.X, foam.m.he_origin, foam.H, self.films, gl, gs, hl, hs)
        d1, d2 = foam.psi(self.area, mu[self.bub], self.bub)
        d1e = np.r_[d1, 0.0]
        k = d1e[self.lslot] - d1e[self.rslot]
        on = self.on
        g = np.bincount(self.li[on], (gl + k[:, None] * gs)[on], nd)
        wv = (hl + k[:, None, None] * hs)[self.pair]
        gv = np.r_[gs[self.g_sel[0]], -gs[self.g_sel[1]]]
        blocks = []
        for (rows, cols, _), (ws, wflat, gsel, gflat) in zip(self.parts, self.scatter, strict=True):
            w = np.bincount(wflat, wv[ws], rows.size**2).reshape(rows.size, rows.size)
            gc = np.bincount(gflat, gv[gsel], rows.size * cols.size).reshape(rows.size, cols.size)
            blocks.append((0.5 * (w + w.T), gc))
        return g, blocks, d2

    floor: np.ndarray  # least chord of every patch film (scaled), set by relax_patches

    def take(self, dq: np.ndarray, gdq: np.ndarray, mu: np.ndarray, radius: float) -> float | None:
        """Take ``dq`` (each patch's part capped so none of its chords falls below :attr:`floor`, the whole
        by ``radius``), halved until ``Phi`` falls, into the foam and the mesh; the largest vertex move, or
        None if 8 halvings did not help."""
        foam = self.foam
        lay = foam.lay
        full = np.zeros(lay.n)
        full[self.dofs] = dq
        hit, roots = shrink_roots(foam, full, self.floor, self.fidx)
        if hit.size:  # each patch stops at its own first film reaching the floor (Phi is a sum over patches)
            cap = np.ones(len(self.parts))
            np.minimum.at(cap, self.film_part[hit], roots)
            dq, gdq = dq * cap[self.dof_part], gdq * cap[self.bub_part]
        alpha = min(1.0, radius / max(float(np.abs(dq).max()), 1e-300))
        gh = self._height_blocks()
        for _ in range(8):
            X, H = foam.X.copy(), foam.H.copy()
            X[self.vertex, self.coord] += alpha * dq[: self.nv]
            H[self.films] += alpha * dq[self.nv :]
            goal = self.area + alpha * gdq
            length, area = self.values(X, H)
            for _ in range(3):  # the heights alone put the areas on the linear prediction (least norm)
                err = goal - area
                if not np.all(np.isfinite(err)) or np.abs(err).max(initial=0.0) < 1e-14:
                    break
                H[self.films] += self._correction(gh, err)
                length, area = self.values(X, H)
            dphi = float(np.sum(length - self.length)) + foam.dpsi(self.area, area, mu[self.bub], self.bub)
            if dphi < 0:
                moved = float(np.abs(X[self.vertex, self.coord] - foam.X[self.vertex, self.coord]).max(initial=0.0))
                foam.X, foam.H = X, H
                foam.write()
                self.length, self.area = length, area
                return moved
            alpha *= 0.5
        return None

    def _height_blocks(self) -> list[np.ndarray]:
        """Per patch, the least-norm map ``G_h^T (G_h G_h^T)^+`` from its bubbles' area errors to its films'
        height changes, ``G_h`` = d (patch bubble's area) / d (patch film's height), scaled, at the foam's state
        (one pseudo-inverse per patch and step: a least-squares solve per trial and pass was a third of the
        patches' time)."""
        foam = self.foam
        gh = height_area_gradient(foam.X, foam.m.he_origin, foam.H, self.films, np.empty(self.films.size))
        blocks = []
        pos = np.full(self.bub.size + 1, -1, dtype=np.int64)
        for _, cols, films in self.parts:
            pos[cols] = np.arange(cols.size)
            g = np.zeros((cols.size, films.size))
            at = np.arange(films.size)
            for slot, sign in ((self.lslot[films], 1.0), (self.rslot[films], -1.0)):
                ok = pos[slot] >= 0
                g[pos[slot][ok], at[ok]] = sign * gh[films][ok]
            pos[cols] = -1
            blocks.append(g.T @ np.linalg.lstsq(g @ g.T, np.eye(cols.size), rcond=None)[0])
        return blocks

    def _correction(self, gh: list[np.ndarray], err: np.ndarray) -> np.ndarray:
        """The least-norm change of the patch films' heights that moves the bubbles' areas by ``err``, per patch."""
        dh = np.zeros(self.films.size)
        for (_, cols, films), r in zip(self.parts, gh, strict=True):
            dh[films] = r @ err[cols]
        return dh


def _parts(li: np.ndarray, on: np.ndarray, lslot: np.ndarray, rslot: np.ndarray, nd: int,
           nbub: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:  # fmt: skip
    """The separate patches: dofs coupled by a film or a bubble, as (dof rows, bubble columns, films) per
    connected part. Patches a foam apart are solved apart: a dense block per patch, not one over all of them
    (cubic in the vertices where ~40 bubbles vanished in a step)."""
    f, j = np.nonzero(on)
    hdof = li[:, 4]  # every patch film's height is a patch unknown
    rows = [li[f, j], hdof]
    cols = [hdof[f], nd + np.minimum(lslot, nbub)]
    rows.append(hdof)
    cols.append(nd + np.minimum(rslot, nbub))
    size = nd + nbub + 1  # the last: the outside and the bubbles off the patch (no coupling through it)
    r, c = np.concatenate(rows), np.concatenate(cols)
    keep = c != nd + nbub
    graph = sp.coo_matrix((np.ones(int(keep.sum())), (r[keep], c[keep])), shape=(size, size))
    _, label = connected_components(graph, directed=False)
    film_label = label[hdof]
    out = []
    for lab in np.unique(label[:nd]):
        out.append((np.flatnonzero(label[:nd] == lab), np.flatnonzero(label[nd : nd + nbub] == lab),
                    np.flatnonzero(film_label == lab)))  # fmt: skip
    return out


def _shifted_solve(h: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """``(h + delta I)^-1 rhs``, ``delta`` the smallest of ``0, 1e-4, 8e-4, ...`` making ``h`` positive definite."""
    scale = max(float(np.abs(np.diag(h)).max(initial=0.0)), 1.0)
    delta = 0.0
    while delta < 1e8 * scale:
        try:
            c = cho_factor(h + delta * np.eye(h.shape[0]), lower=True, check_finite=False)
        except np.linalg.LinAlgError:
            delta = 1e-4 if delta == 0.0 else 8.0 * delta
            continue
        return cho_solve(c, rhs, check_finite=False)  # two triangular solves (not two general LU solves)
    return None
