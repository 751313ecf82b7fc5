"""The sparse saddle-point matrix of Newton's relaxation step, for one topology, and its factorisation.

``K = [[W + delta I, G^T], [G, -C]]`` over the free degrees of freedom ``q`` (free
vertex coordinates, then live film heights) and one row per live bubble (see
:mod:`solvers.dynamics.newton`). :class:`SaddleLayout` numbers the unknowns, builds
the upper triangle's pattern once (CSR) with the positions where every film's 5 x 5
Hessian block, every film's area-gradient entries and the diagonal land, and
factors ``K`` by PARDISO as symmetric indefinite, reading its inertia (SuperLU where
MKL is absent, without inertia). A free cluster's rigid motions (the matrix's null
space) are held by three gauge coordinates (:func:`gauge`) with identity rows.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import SuperLU, splu

from foammesh import FoamMesh
from solvers.dynamics import pardiso


class SaddleLayout:
    """Degrees of freedom of one topology and the augmented matrix's pattern (upper triangle, CSR).

    Parameters
    ----------
    mesh : FoamMesh
        The foam; its live unpinned vertices and live films are the unknowns, its live
        bubbles the multiplier rows.
    perm : ndarray, optional
        A fill-reducing order of a previous, nearly equal pattern (same size) for PARDISO.

    Attributes
    ----------
    n, nb : int
        Unknowns ``q`` and bubbles; the matrix is ``(n + nb) x (n + nb)``.
    free, films, bubbles : ndarray
        The free vertex ids, live film ids and live bubble ids, in unknown order.
    idx : ndarray
        ``(films, 5)`` unknown index of every film's ``(xa, ya, xb, yb, h)`` (-1: held).
    """

    def __init__(self, mesh: FoamMesh, perm: np.ndarray | None = None) -> None:
        nv = mesh.xy.shape[0]
        free = (mesh.v_halfedge >= 0) & ~mesh.pinned
        self.free = np.flatnonzero(free)
        vdof = np.full(nv, -1, dtype=np.int64)
        vdof[self.free] = 2 * np.arange(self.free.size)
        self.gauge = gauge(mesh, self.free) if not (mesh.pinned & (mesh.v_halfedge >= 0)).any() else []
        self.films = mesh.film_ids()
        nfl = self.films.size
        self.n = n = 2 * self.free.size + nfl
        ends = mesh.he_origin.reshape(-1, 2)[self.films]
        va, vb = vdof[ends[:, 0]], vdof[ends[:, 1]]
        idx = np.column_stack([va, np.where(va >= 0, va + 1, -1), vb, np.where(vb >= 0, vb + 1, -1),
                               2 * self.free.size + np.arange(nfl)])  # fmt: skip
        self.idx_all = idx.copy()  # every free dof (the gradient)
        for dof in self.gauge:  # held still: out of the matrix (a zero step there)
            idx[idx == dof] = -1
        self.idx = idx
        self.bubbles = mesh.bubble_ids()
        self.nb = nb = self.bubbles.size
        bmap = np.full(mesh.b_halfedge.size, -1, dtype=np.int64)
        bmap[self.bubbles] = np.arange(nb)
        faces = mesh.he_bubble.reshape(-1, 2)[self.films]
        self.left, self.right = bmap[faces[:, 0]], bmap[faces[:, 1]]
        self.left_slot = np.where(self.left >= 0, self.left, nb)  # the outside in a spare slot nb
        self.right_slot = np.where(self.right >= 0, self.right, nb)
        size = n + nb
        # W: the 25 (j, k) pairs of every film with both dofs free, upper triangle.
        r = np.repeat(idx, 5, axis=1)
        c = np.tile(idx, (1, 5))
        self.w_mask = (r >= 0) & (c >= 0) & (r <= c)
        wr, wc = r[self.w_mask], c[self.w_mask]
        # G^T in the upper right: (dof, n + bubble) for each side of every film.
        g_rows, g_cols, self.g_masks = [], [], []
        for side in (self.left, self.right):
            m = (idx >= 0) & (side >= 0)[:, None]
            self.g_masks.append(m)
            g_rows.append(idx[m])
            g_cols.append(n + np.broadcast_to(side[:, None], idx.shape)[m])
        d = np.arange(size)
        self.unit_rows = np.array(self.gauge, dtype=np.int64)  # identity rows of the gauge dofs
        rows = np.concatenate([wr, *g_rows, d])
        cols = np.concatenate([wc, *g_cols, d])
        pat = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(size, size))
        pat.sum_duplicates()  # sorted, unique
        self.indptr, self.indices = pat.indptr.astype(np.int64), pat.indices.astype(np.int64)
        keys = np.repeat(np.arange(size, dtype=np.int64), np.diff(self.indptr)) * size + self.indices
        self.pos_w = np.searchsorted(keys, wr * size + wc)
        self.pos_g = [np.searchsorted(keys, r_ * size + c_) for r_, c_ in zip(g_rows, g_cols, strict=True)]
        self.pos_d = np.searchsorted(keys, d * size + d)
        self.size = size
        # A T1 changes a few entries: the previous topology's fill-reducing order (``perm``) still serves.
        self._lu: pardiso.PardisoLU | SuperLU | None = None
        self.solver = pardiso.Pardiso(self.indptr, self.indices, mtype=-2, perm=perm) if pardiso.available() else None

    def solve(self, data: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray | None, bool]:
        """Factor ``K`` (values ``data`` over the pattern) and solve ``K x = rhs``.

        Returns ``(x, inertia_ok)``: ``x`` is None if the factorisation failed or is not
        finite; ``inertia_ok`` is False if the reduced Hessian is not positive definite
        (not exactly ``nb`` negative pivots; always True without PARDISO).
        """
        self._lu = None
        if self.solver is not None:
            try:
                self._lu = self.solver.factor(data)
            except pardiso.PardisoError:
                return None, False
            pos, neg, _ = self.solver.inertia()
            return self.resolve(rhs), (neg == self.nb and pos == self.n)
        upper = sp.csr_matrix((data, self.indices, self.indptr), shape=(self.size, self.size))
        k = (upper + sp.triu(upper, 1).T).tocsc()
        try:
            self._lu = splu(k)
        except RuntimeError:
            return None, False
        return self.resolve(rhs), True

    def resolve(self, rhs: np.ndarray) -> np.ndarray | None:
        """``K^-1 rhs`` with the last factorisation of :meth:`solve` (None if there is none or it is not finite)."""
        if self._lu is None:
            return None
        x = self._lu.solve(rhs)
        return x if np.all(np.isfinite(x)) else None


def gauge(mesh: FoamMesh, free: np.ndarray) -> list[int]:
    """Dofs that hold a free cluster's rigid motions: both coordinates of one vertex and the coordinate of a
    far vertex across the line between them (the energy does not change under rigid motions, so its minimum
    does not move; Newton's matrix is then not singular)."""
    if free.size < 2:
        return []
    xy = mesh.xy[free]
    i = int(np.argmin(xy[:, 0] + xy[:, 1]))
    j = int(np.argmax(np.hypot(*(xy - xy[i]).T)))
    dx, dy = np.abs(xy[j] - xy[i])
    return [2 * i, 2 * i + 1, 2 * j + (1 if dx >= dy else 0)]
