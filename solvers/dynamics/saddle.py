"""The sparse saddle-point matrix of Newton's relaxation step, for one topology, and its factorisation.

``K = [[W + delta I, G^T], [G, -C]]`` over the free degrees of freedom ``q`` (free
vertex coordinates, then live film heights) and one row per live bubble (see
:mod:`solvers.dynamics.newton`). :class:`SaddleLayout` numbers the unknowns, builds
the upper triangle's pattern once (CSR) with the positions where every film's 5 x 5
Hessian block, every film's area-gradient entries and the diagonal land, and
solves with ``K`` by eliminating the arc heights film by film
(:mod:`solvers.dynamics.eliminate`) and factoring the Schur complement by PARDISO as
symmetric indefinite, reading its inertia (SuperLU where MKL is absent, without
inertia). A free cluster's rigid motions (the matrix's null
space) are held by three gauge coordinates (:func:`gauge`) with identity rows.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.linalg import SuperLU, splu

from foammesh import FoamMesh
from solvers.dynamics import pardiso
from solvers.dynamics.eliminate import find, recover, reduce_matrix, reduce_rhs, reduced_pattern, schur_maps


class SaddleLayout:
    """Degrees of freedom of one topology and the augmented matrix's pattern (upper triangle, CSR).

    Parameters
    ----------
    mesh : FoamMesh
        The foam; its live unpinned vertices and live films are the unknowns, its live
        bubbles the multiplier rows.
    perm : ndarray, optional
        A fill-reducing order of a previous, nearly equal pattern (same size) for PARDISO.
    previous : SaddleLayout, optional
        The layout of the topology before a batch of T1s. If it numbers the same
        vertices, films and bubbles and its pattern holds every entry of this
        topology, its pattern and PARDISO analysis are kept (:attr:`reused`); the
        previous layout's factorisation is then gone. (The pattern holds the gauge's
        entries too, as zeros, so a new gauge does not change it.)
    spare : ndarray, optional
        Film ids whose T1 the pattern should already hold (e.g. the short films): the
        entries a T1 of each would create (its two end faces coupled to its unknowns,
        each neighbour film's far vertex and height coupled to the film's other end)
        are stored as zeros, so a later layout can keep this pattern's analysis.

    Attributes
    ----------
    n, nb : int
        Unknowns ``q`` and bubbles; the matrix is ``(n + nb) x (n + nb)``.
    free, films, bubbles : ndarray
        The free vertex ids, live film ids and live bubble ids, in unknown order.
    idx : ndarray
        ``(films, 5)`` unknown index of every film's ``(xa, ya, xb, yb, h)`` (-1: held).
    reused : bool
        Whether the pattern and analysis of ``previous`` were kept.
    """

    indptr: np.ndarray
    indices: np.ndarray
    rptr: np.ndarray  # the Schur complement's pattern (the heights eliminated), which PARDISO factors
    rindices: np.ndarray
    src: np.ndarray
    dst: np.ndarray
    solver: pardiso.Pardiso | None

    def __init__(self, mesh: FoamMesh, perm: np.ndarray | None = None, previous: SaddleLayout | None = None,
                 spare: np.ndarray | None = None) -> None:  # fmt: skip
        nv = mesh.xy.shape[0]
        free = (mesh.v_halfedge >= 0) & ~mesh.pinned
        self.free = np.flatnonzero(free)
        self.films = mesh.film_ids()
        self.bubbles = mesh.bubble_ids()
        same = (
            previous is not None
            and np.array_equal(previous.free, self.free)
            and np.array_equal(previous.films, self.films)
            and np.array_equal(previous.bubbles, self.bubbles)
        )
        self.gauge = gauge(mesh, self.free) if not (mesh.pinned & (mesh.v_halfedge >= 0)).any() else []
        vdof = np.full(nv, -1, dtype=np.int64)
        vdof[self.free] = 2 * np.arange(self.free.size)
        nfl = self.films.size
        self.n = n = 2 * self.free.size + nfl
        ends = mesh.he_origin.reshape(-1, 2)[self.films]
        idx = _film_dofs(vdof, ends, 2 * self.free.size + np.arange(nfl))
        self.idx_all = idx.copy()  # every free dof (the gradient)
        self.unit_rows = np.array(self.gauge, dtype=np.int64)  # identity rows of the gauge dofs
        idx[np.isin(idx, self.unit_rows)] = -1  # the gauge is held still: out of the matrix (a zero step there)
        self.idx = idx
        self.nb = nb = self.bubbles.size
        bmap = np.full(mesh.b_halfedge.size, -1, dtype=np.int64)
        bmap[self.bubbles] = np.arange(nb)
        faces = mesh.he_bubble.reshape(-1, 2)[self.films]
        self.left, self.right = bmap[faces[:, 0]], bmap[faces[:, 1]]
        self.left_slot = np.where(self.left >= 0, self.left, nb)  # the outside in a spare slot nb
        self.right_slot = np.where(self.right >= 0, self.right, nb)
        self.size = size = n + nb
        # W: the 25 (j, k) pairs of every film with both dofs free, upper triangle; G^T: (dof, n + bubble).
        r = np.repeat(idx, 5, axis=1)
        c = np.tile(idx, (1, 5))
        self.w_mask = (r >= 0) & (c >= 0) & (r <= c)
        self.g_masks = [(idx >= 0) & (side >= 0)[:, None] for side in (self.left, self.right)]
        sides = np.column_stack([self.left, self.right])
        self.reused = False
        self.nx = nx = 2 * self.free.size
        if same and previous is not None:
            pos = _positions(previous.indptr, previous.indices, idx, sides, n, size)
            maps = None if pos is None else schur_maps(previous.indptr, previous.indices, previous.rptr,
                                                       previous.rindices, idx, sides, nx, n)  # fmt: skip
            if pos is not None and maps is not None:
                self.indptr, self.indices, self.solver = previous.indptr, previous.indices, previous.solver
                self.rptr, self.rindices = previous.rptr, previous.rindices
                self.src, self.dst = previous.src, previous.dst
                self.pos_w, self.pos_g, self.pos_d = pos
                self.maps = maps
                self.reused = True
                self._lu: pardiso.PardisoLU | SuperLU | None = None
                return
        vidx, vsides = _spare_films(mesh, vdof, bmap, spare, self.idx_all, self.films)
        self.indptr, self.indices = _pattern(np.r_[self.idx_all, vidx], np.r_[sides, vsides], n, nb)
        pos = _positions(self.indptr, self.indices, idx, sides, n, size)
        assert pos is not None  # the pattern was built from these entries
        self.pos_w, self.pos_g, self.pos_d = pos
        # The heights are eliminated (solvers.dynamics.eliminate): PARDISO factors the Schur complement S.
        self.rptr, self.rindices, self.src, self.dst = reduced_pattern(self.indptr, self.indices, nx, n,
                                                                       np.r_[sides, vsides])  # fmt: skip
        maps = schur_maps(self.indptr, self.indices, self.rptr, self.rindices, idx, sides, nx, n)
        assert maps is not None  # the reduced pattern was built from these films
        self.maps = maps
        # A T1 changes a few entries: the previous topology's fill-reducing order (``perm``) still serves.
        self._lu = None
        # As the implicit steps (pardiso.threads_for): below THREADS_FROM one thread asked and the
        # two-level factorisation off; 10^4 bench idle 12.0 -> 9.4-10.6 s wall.
        threads = pardiso.threads_for(self.rptr.size - 1)
        self.solver = (pardiso.Pardiso(self.rptr, self.rindices, threads=threads, mtype=-2, perm=perm)
                       if pardiso.available() else None)  # fmt: skip

    def solve(self, data: np.ndarray, rhs: np.ndarray) -> tuple[np.ndarray | None, bool]:
        """Factor ``K`` (values ``data`` over the pattern) and solve ``K x = rhs``.

        The heights are eliminated first (:mod:`solvers.dynamics.eliminate`) and the
        Schur complement is factored. Returns ``(x, inertia_ok)``: ``x`` is None if the
        factorisation failed or is not finite; ``inertia_ok`` is False if the reduced
        Hessian is not positive definite (``K`` has not exactly ``nb`` negative
        eigenvalues, counted as the Schur complement's negative pivots plus the negative
        height pivots; always True without PARDISO).
        """
        self._lu = None
        pos_hh, pos_u, red6, pos_s = self.maps
        red = np.empty(self.rindices.size)
        piv, u = np.empty(pos_hh.size), np.empty((pos_hh.size, 6))
        reduce_matrix(data, self.src, self.dst, pos_hh, pos_u, pos_s, red, piv, u)
        if not (np.all(np.isfinite(piv)) and np.all(piv != 0.0) and np.all(np.isfinite(red))):
            return None, False
        self._piv, self._u = piv, u
        if self.solver is not None:
            try:
                self._lu = self.solver.factor(red)
            except pardiso.PardisoError:
                return None, False
            pos, neg, _ = self.solver.inertia()
            up = int(np.count_nonzero(piv > 0))
            return self.resolve(rhs), (neg + piv.size - up == self.nb and pos + up == self.n)
        rs = self.rptr.size - 1
        upper = sp.csr_matrix((red, self.rindices, self.rptr), shape=(rs, rs))
        k = (upper + sp.triu(upper, 1).T).tocsc()
        try:
            self._lu = splu(k)
        except RuntimeError:
            return None, False
        return self.resolve(rhs), True

    def resolve(self, rhs: np.ndarray) -> np.ndarray | None:
        """``K^-1 rhs`` with the last factorisation of :meth:`solve` (None if there is none or it is not finite).

        ``rhs`` is one right-hand side ``(n + nb,)`` or ``k`` of them, one per row ``(k, n + nb)``
        (solved in one call to the factorisation); the result has the same shape.
        """
        if self._lu is None:
            return None
        red6 = self.maps[2]
        b = np.ascontiguousarray(rhs, dtype=float)
        many = b.ndim == 2
        b = b if many else b[None]
        r = np.empty((b.shape[0], self.rptr.size - 1))
        for i in range(b.shape[0]):
            reduce_rhs(b[i], self.nx, self.n, red6, self._u, self._piv, r[i])
        if not many:
            y = self._lu.solve(r[0])[None]
        elif isinstance(self._lu, SuperLU):
            y = np.ascontiguousarray(self._lu.solve(r.T).T)
        else:
            y = self._lu.solve(r)
        x = np.empty((b.shape[0], self.size))
        for i in range(b.shape[0]):
            recover(b[i], y[i], self.nx, self.n, red6, self._u, self._piv, x[i])
        if not np.all(np.isfinite(x)):
            return None
        return x if many else x[0]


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


def _film_dofs(vdof: np.ndarray, ends: np.ndarray, hdof: np.ndarray) -> np.ndarray:
    """``(films, 5)`` unknowns ``(xa, ya, xb, yb, h)`` of films with end vertices ``ends`` (-1: a held vertex)."""
    va, vb = vdof[ends[:, 0]], vdof[ends[:, 1]]
    return np.column_stack([va, np.where(va >= 0, va + 1, -1), vb, np.where(vb >= 0, vb + 1, -1), hdof])


def _spare_films(mesh: FoamMesh, vdof: np.ndarray, bmap: np.ndarray, spare: np.ndarray | None, idx: np.ndarray,
                 films: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Unknowns and faces of the "films" a T1 of each ``spare`` film (trivalent ends) would make.

    A T1 of film ``f = (a, b)`` gives ``f`` the two faces at its ends, and moves one
    neighbour film from each end to the other end: so ``f`` with its end faces, and
    every neighbour film with its near end replaced by ``f``'s other end.
    """
    empty = np.zeros((0, 5), dtype=np.int64), np.zeros((0, 2), dtype=np.int64)
    if spare is None or not len(spare):
        return empty
    f = np.unique(np.asarray(spare, dtype=np.int64))
    f = f[(f >= 0) & (f < mesh.height.size)]
    f = f[mesh.he_origin[2 * f] >= 0]
    nxt, org = mesh.he_next, mesh.he_origin
    g1 = nxt[2 * f + 1]  # leaving a = origin(2f)
    g2 = nxt[g1 ^ 1]
    g3 = nxt[2 * f]  # leaving b
    g4 = nxt[g3 ^ 1]
    tri = (nxt[g2 ^ 1] == 2 * f) & (nxt[g4 ^ 1] == 2 * f + 1)
    f, g1, g2, g3, g4 = f[tri], g1[tri], g2[tri], g3[tri], g4[tri]
    if not f.size:
        return empty
    row = np.searchsorted(films, f)  # the films' unknown rows
    a, b = org[2 * f], org[2 * f + 1]
    ends, hd, fc = [np.column_stack([a, b])], [idx[row, 4]], [np.column_stack([mesh.he_bubble[g2], mesh.he_bubble[g4]])]
    for g, other in ((g1, b), (g2, b), (g3, a), (g4, a)):
        film = g // 2
        ends.append(np.column_stack([org[g ^ 1], other]))
        hd.append(idx[np.searchsorted(films, film), 4])
        fc.append(mesh.he_bubble.reshape(-1, 2)[film])
    vidx = _film_dofs(vdof, np.concatenate(ends), np.concatenate(hd))
    faces = np.concatenate(fc)
    return vidx, np.where(faces >= 0, bmap[np.maximum(faces, 0)], -1)


@njit(cache=True)
def _pattern(idx: np.ndarray, sides: np.ndarray, n: int, nb: int) -> tuple[np.ndarray, np.ndarray]:
    """The upper triangle (CSR, sorted, whole diagonal) of the films' ``W`` blocks and ``G^T`` entries.

    ``idx`` ``(m, 5)`` unknowns of each film (-1: held), ``sides`` ``(m, 2)`` its two
    bubbles' rows (-1: the outside); the bubble rows hold their diagonal only.
    """
    m = idx.shape[0]
    size = n + nb
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(m):
        for j in range(5):
            if idx[i, j] >= 0:
                start[idx[i, j] + 1] += 1
    for r in range(n):
        start[r + 1] += start[r]
    inc = np.empty(start[n], dtype=np.int64)
    fill = start[:n].copy()
    most = 0
    for i in range(m):
        for j in range(5):
            d = idx[i, j]
            if d >= 0:
                inc[fill[d]] = i
                fill[d] += 1
    for r in range(n):
        most = max(most, start[r + 1] - start[r])
    indptr = np.zeros(size + 1, dtype=np.int64)
    indices = np.empty(7 * start[n] + size, dtype=np.int64)
    mark = np.full(size, -1, dtype=np.int64)
    row = np.empty(7 * most + 1, dtype=np.int64)
    p = 0
    for r in range(n):
        k = 1
        row[0] = r
        mark[r] = r
        for t in range(start[r], start[r + 1]):
            i = inc[t]
            for j in range(7):
                c = idx[i, j] if j < 5 else (n + sides[i, j - 5] if sides[i, j - 5] >= 0 else -1)
                if c > r and mark[c] != r:
                    mark[c] = r
                    row[k] = c
                    k += 1
        row[:k].sort()
        indices[p : p + k] = row[:k]
        p += k
        indptr[r + 1] = p
    for r in range(n, size):
        indices[p] = r
        p += 1
        indptr[r + 1] = p
    return indptr, indices[:p].copy()


@njit(cache=True)
def _lookup(indptr, indices, idx, sides, n, size, pos_w, pos_g0, pos_g1, pos_d):
    """Fill the entries' positions (see :func:`_positions`); False if the pattern lacks one."""
    t = 0
    t0 = 0
    t1 = 0
    for i in range(idx.shape[0]):
        for j in range(5):
            r = idx[i, j]
            for k in range(5):
                c = idx[i, k]
                if r >= 0 and c >= 0 and r <= c:
                    pos_w[t] = find(indptr, indices, r, c)
                    if pos_w[t] < 0:
                        return False
                    t += 1
        for j in range(5):
            r = idx[i, j]
            if r < 0:
                continue
            if sides[i, 0] >= 0:
                pos_g0[t0] = find(indptr, indices, r, n + sides[i, 0])
                if pos_g0[t0] < 0:
                    return False
                t0 += 1
            if sides[i, 1] >= 0:
                pos_g1[t1] = find(indptr, indices, r, n + sides[i, 1])
                if pos_g1[t1] < 0:
                    return False
                t1 += 1
    for r in range(size):
        pos_d[r] = find(indptr, indices, r, r)
        if pos_d[r] < 0:
            return False
    return True


def _positions(indptr: np.ndarray, indices: np.ndarray, idx: np.ndarray, sides: np.ndarray, n: int,
               size: int) -> tuple[np.ndarray, list[np.ndarray], np.ndarray] | None:  # fmt: skip
    """Where every film's ``W`` entry (row-major over its 5 x 5 block, upper triangle), its ``G^T`` entries
    (left face, right face; row-major over its 5 unknowns) and every diagonal entry lie in the pattern's data;
    None if the pattern lacks one."""
    ok = idx >= 0
    nw = int(np.sum(ok.sum(1) * (ok.sum(1) + 1) // 2))
    ng = [int(np.sum(ok.sum(1)[side >= 0])) for side in (sides[:, 0], sides[:, 1])]
    pos_w, pos_g0, pos_g1 = np.empty(nw, np.int64), np.empty(ng[0], np.int64), np.empty(ng[1], np.int64)
    pos_d = np.empty(size, np.int64)
    if not _lookup(indptr, indices, idx, sides, n, size, pos_w, pos_g0, pos_g1, pos_d):
        return None
    return pos_w, [pos_g0, pos_g1], pos_d
