"""Static elimination of the arc heights from Newton's saddle matrix, film by film (a block-local Schur complement).

A film's height ``h_i`` enters only that film's 5 x 5 Hessian block and its two
bubbles' area rows, so its row of the augmented matrix ``K``
(:mod:`solvers.dynamics.saddle`) holds the pivot ``p_i = W_hh + delta`` and a vector
``u_i`` over the film's four vertex coordinates and its two bubble rows, and no other
height. Eliminating every height (a diagonal block) leaves the Schur complement

``S = K_rr - sum_i u_i u_i^T / p_i``

over the vertex coordinates and the bubble rows: each film adds a rank-one 6 x 6
update, whose only entries ``K_rr`` lacks couple the film's two bubbles. ``K x = b``
is then ``S y = b_r - sum_i u_i b_i / p_i`` and ``x_i = (b_i - u_i . y) / p_i``: the
same solution in exact arithmetic, and by Sylvester's law the inertia of ``K`` is that
of ``S`` plus the pivots' signs. Measured on a 10^4-bubble foam: 80 000 rows become
50 000, PARDISO's analysis takes 46% less CPU, a factorisation 18% less and a solve 17%
less.

Unknowns of ``K``: ``[0, nx)`` vertex coordinates, ``[nx, n)`` the heights (film row
``i`` at ``nx + i``), ``[n, size)`` the bubble rows; ``S`` numbers the vertex
coordinates first and the bubble rows after them (``nx + bubble``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numba import njit


@njit(cache=True)
def find(indptr: np.ndarray, indices: np.ndarray, r: int, c: int) -> int:
    """Position of ``(r, c)`` in a sorted CSR pattern, -1 if it holds no such entry."""
    lo, hi = indptr[r], indptr[r + 1]
    while lo < hi:
        mid = (lo + hi) // 2
        if indices[mid] < c:
            lo = mid + 1
        else:
            hi = mid
    return lo if lo < indptr[r + 1] and indices[lo] == c else -1


@njit(cache=True)
def find_all(indptr: np.ndarray, indices: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Positions of the entries ``(rows[t], cols[t])`` in a sorted CSR pattern (:func:`find`, -1 where absent)."""
    out = np.empty(rows.size, dtype=np.int64)
    for t in range(rows.size):
        out[t] = find(indptr, indices, rows[t], cols[t])
    return out


def reduced_pattern(indptr: np.ndarray, indices: np.ndarray, nx: int, n: int,
                    sides: np.ndarray) -> tuple[np.ndarray, ...]:  # fmt: skip
    """The Schur complement's upper-triangle pattern (CSR, sorted) and where ``K``'s kept entries land in it.

    Parameters
    ----------
    indptr, indices : ndarray
        ``K``'s upper triangle (CSR, sorted, whole diagonal), ``n + nb`` rows.
    nx, n : int
        Vertex coordinates, and vertex coordinates plus heights.
    sides : ndarray
        ``(films, 2)`` bubble rows of every film whose two bubbles must be coupled
        (the live ones and those a reserved T1 would make; -1: the outside).

    Returns
    -------
    indptr, indices, src, dst : ndarray
        The pattern, and ``S``'s data ``[dst] = K``'s data ``[src]`` before the updates.
    """
    size = indptr.size - 1
    red = np.r_[np.arange(nx), np.full(n - nx, -1), np.arange(nx, size - (n - nx))]
    rows = np.repeat(np.arange(size), np.diff(indptr))
    src = np.flatnonzero((red[rows] >= 0) & (red[indices] >= 0))
    s = sides[(sides[:, 0] >= 0) & (sides[:, 1] >= 0) & (sides[:, 0] != sides[:, 1])]
    r = np.r_[red[rows[src]], nx + s.min(axis=1)]
    c = np.r_[red[indices[src]], nx + s.max(axis=1)]
    rs = size - (n - nx)
    m = sp.csr_matrix((np.ones(r.size), (r, c)), shape=(rs, rs))
    m.sum_duplicates()
    m.sort_indices()
    ip, ix = m.indptr.astype(np.int64), m.indices.astype(np.int64)
    return ip, ix, src, find_all(ip, ix, red[rows[src]], red[indices[src]])


@njit(cache=True)
def _maps(fptr, findices, rptr, rindices, idx, sides, nx, n, pos_hh, pos_u, red6, pos_s):
    """Fill the maps of :func:`schur_maps`; False if the reduced pattern lacks an update's entry."""
    for i in range(idx.shape[0]):
        h = nx + i
        pos_hh[i] = find(fptr, findices, h, h)
        for j in range(4):
            d = idx[i, j]
            pos_u[i, j] = find(fptr, findices, d, h) if d >= 0 else -1
            red6[i, j] = d if d >= 0 else -1
        for j in range(2):
            b = sides[i, j]
            if b >= 0 and not (j == 1 and b == sides[i, 0]):  # a bubble on both sides: one net entry
                pos_u[i, 4 + j] = find(fptr, findices, h, n + b)
                red6[i, 4 + j] = nx + b
            else:
                pos_u[i, 4 + j] = -1
                red6[i, 4 + j] = -1
        t = 0
        for a in range(6):
            for b in range(a, 6):
                ra, rb = red6[i, a], red6[i, b]
                if ra >= 0 and rb >= 0:
                    pos_s[i, t] = find(rptr, rindices, min(ra, rb), max(ra, rb))
                    if pos_s[i, t] < 0:
                        return False
                else:
                    pos_s[i, t] = -1
                t += 1
    return True


def schur_maps(fptr: np.ndarray, findices: np.ndarray, rptr: np.ndarray, rindices: np.ndarray, idx: np.ndarray,
               sides: np.ndarray, nx: int, n: int) -> tuple[np.ndarray, ...] | None:  # fmt: skip
    """Where each film's pivot and ``u_i`` lie in ``K``'s data and its 21 updates in ``S``'s; None if ``S``'s
    pattern (``rptr, rindices``) lacks one.

    ``idx`` ``(films, 5)`` the films' unknowns (-1: held), ``sides`` ``(films, 2)`` their
    bubble rows (-1: the outside). Returns ``pos_hh`` ``(films,)``, ``pos_u``,
    ``red6`` ``(films, 6)`` (``u_i``'s entries in ``K``'s data and their rows of ``S``,
    -1: none) and ``pos_s`` ``(films, 21)``.
    """
    m = idx.shape[0]
    pos_hh = np.empty(m, np.int64)
    pos_u, red6 = np.empty((m, 6), np.int64), np.empty((m, 6), np.int64)
    pos_s = np.empty((m, 21), np.int64)
    ok = _maps(fptr, findices, rptr, rindices, idx, sides, nx, n, pos_hh, pos_u, red6, pos_s)
    return (pos_hh, pos_u, red6, pos_s) if ok else None


@njit(cache=True)
def reduce_matrix(data, src, dst, pos_hh, pos_u, pos_s, out, piv, u):
    """``S``'s data into ``out`` from ``K``'s ``data``; the pivots into ``piv`` and the ``u_i`` into ``u``."""
    out[:] = 0.0
    for t in range(src.size):
        out[dst[t]] = data[src[t]]
    for i in range(pos_hh.size):
        p = data[pos_hh[i]]
        piv[i] = p
        if p == 0.0:  # a singular height block: the caller refuses the matrix (compiled, 1/0 would raise)
            continue
        for j in range(6):
            u[i, j] = data[pos_u[i, j]] if pos_u[i, j] >= 0 else 0.0
        t = 0
        for a in range(6):
            for b in range(a, 6):
                q = pos_s[i, t]
                t += 1
                if q >= 0:
                    out[q] -= u[i, a] * u[i, b] / p


@njit(cache=True)
def reduce_rhs(b, nx, n, red6, u, piv, out):
    """``b_r - sum_i u_i b_i / p_i`` into ``out`` (``S``'s numbering)."""
    out[:nx] = b[:nx]
    out[nx:] = b[n:]
    for i in range(piv.size):
        c = b[nx + i] / piv[i]
        for j in range(6):
            r = red6[i, j]
            if r >= 0:
                out[r] -= u[i, j] * c


@njit(cache=True)
def recover(b, y, nx, n, red6, u, piv, x):
    """The solution ``x`` of ``K x = b`` from ``y``, the solution of ``S y = r`` with ``r`` from :func:`reduce_rhs`."""
    x[:nx] = y[:nx]
    x[n:] = y[nx:]
    for i in range(piv.size):
        s = b[nx + i]
        for j in range(6):
            r = red6[i, j]
            if r >= 0:
                s -= u[i, j] * y[r]
        x[nx + i] = s / piv[i]
