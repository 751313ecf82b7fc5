"""The implicit step's augmented matrix with the film heights eliminated first (a film-local Schur complement).

A film's height ``h_i`` enters only its own rate row, its two end vertices' rate rows
and its two bubbles' area rows (:mod:`solvers.dynamics.stiff`), so in the augmented
step matrix ``K`` the height block ``K_hh`` is diagonal (checked when the pattern is
built) and row ``i`` and column ``i`` of ``K_rh`` hold at most six entries: the film's
four vertex coordinates and its two bubbles' pressure rows. Eliminating every height
leaves the Schur complement

``S = K_rr - K_rh diag(K_hh)^-1 K_hr``

over the vertex coordinates and the bubble rows: each film adds a rank-one update of at
most 6 x 6 entries, whose only entries ``K_rr`` lacks couple the film's two bubbles.
``K x = b`` is then ``S y = b_r - K_rh (b_h / p)`` and ``x_h = (b_h - K_hr y) / p``
(``p = diag(K_hh)``): the same solution in exact arithmetic. A height pivot is
``1 - c d rate_h / d h >= 1`` (the film drag relaxes the height; 1 to 10^3 measured), so
the heights are eliminated without pivoting.

Measured (``foam bench step --bubbles 1000``, CPU): factor entries 353 677 -> 315 274, a
factorisation 8.25 -> 7.29 ms (this module's reduction, 0.37 ms, included), a solve
0.475 -> 0.481 ms (the right-hand side's reduction and the back-substitution cost what
the smaller factors save); ``--bubbles 10000``: factor entries 4 865 771 -> 4 511 774, a
factorisation 110.5 -> 100.1 ms, a solve 7.73 -> 7.72 ms. The maps cost ~14 ms per topology
at 10^3 bubbles (made again after every T1). On the step matrices of a 10^3-bubble cycle the solve agrees
with SuperLU's solve of the whole matrix to 3e-13 (relative to the largest entry, 67
sampled solves). On a state far from equilibrium (an unrelaxed Voronoi foam, ``c`` =
0.1 ms) it agreed to 5e-11 only, against 2e-14 for PARDISO on the whole matrix: the
Schur complement's bubble rows are larger and worse conditioned than ``K``'s.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from numba import njit

from solvers.dynamics.eliminate import find, find_all


@njit(cache=True)
def _update_maps(indptr, indices, lo, hi, red, rptr, rindices, nptr, col_pos, row_pos, nred, s_pos):
    """Fill the per-height maps of :class:`HeightSchur`; False if ``S``'s pattern lacks an update's entry."""
    k = 0
    t = 0
    for h in range(lo, hi):
        start = k
        for q in range(indptr[h], indptr[h + 1]):
            c = indices[q]
            if c == h:
                continue
            row_pos[k] = q  # K[h, c]
            col_pos[k] = find(indptr, indices, c, h)  # K[c, h] (the pattern is structurally symmetric)
            nred[k] = red[c]
            k += 1
        nptr[h - lo + 1] = k
        for a in range(start, k):
            for b in range(start, k):
                s_pos[t] = find(rptr, rindices, nred[a], nred[b])
                if s_pos[t] < 0:
                    return False
                t += 1
    return True


@njit(cache=True)
def _reduce(data, src, dst, hh, nptr, col_pos, row_pos, s_pos, out, piv, colv, rowv):
    """``S``'s data into ``out``, the height pivots into ``piv``, ``K_rh / p`` and ``K_hr`` per film entry into
    ``colv`` and ``rowv``; False at a zero pivot."""
    out[:] = 0.0
    for t in range(src.size):
        out[dst[t]] = data[src[t]]
    t = 0
    for i in range(hh.size):
        p = data[hh[i]]
        piv[i] = p
        if p == 0.0:
            return False
        for a in range(nptr[i], nptr[i + 1]):
            colv[a] = data[col_pos[a]] / p
            rowv[a] = data[row_pos[a]]
        for a in range(nptr[i], nptr[i + 1]):
            w = colv[a]
            for b in range(nptr[i], nptr[i + 1]):
                out[s_pos[t]] -= w * rowv[b]
                t += 1
    return True


@njit(cache=True)
def _reduce_rhs(b, lo, hi, nptr, colv, nred, out):
    """``b_r - (K_rh / p) b_h`` into ``out``."""
    out[:lo] = b[:lo]
    out[lo:] = b[hi:]
    for i in range(hi - lo):
        bh = b[lo + i]
        if bh != 0.0:
            for a in range(nptr[i], nptr[i + 1]):
                out[nred[a]] -= colv[a] * bh


@njit(cache=True)
def _recover(b, y, lo, hi, nptr, rowv, nred, piv, x):
    """``x`` from ``S``'s solution ``y``: the kept unknowns, then ``x_h = (b_h - K_hr y) / p``."""
    x[:lo] = y[:lo]
    x[hi:] = y[lo:]
    for i in range(hi - lo):
        s = b[lo + i]
        for a in range(nptr[i], nptr[i + 1]):
            s -= rowv[a] * y[nred[a]]
        x[lo + i] = s / piv[i]


class HeightSchur:
    """The Schur complement's pattern for an augmented pattern whose unknowns ``[lo, hi)`` are the heights.

    Parameters
    ----------
    indptr, indices : ndarray
        The augmented matrix's pattern (CSR, sorted, structurally symmetric, whole diagonal).
    lo, hi : int
        The height unknowns' range (``2 nv`` and ``2 nv + films``).

    Raises
    ------
    ValueError
        If the height block is not diagonal (a height row holding another height), naming the row.
    """

    def __init__(self, indptr: np.ndarray, indices: np.ndarray, lo: int, hi: int) -> None:
        size = indptr.size - 1
        indptr, indices = indptr.astype(np.int64), indices.astype(np.int64)
        rows = np.repeat(np.arange(size), np.diff(indptr))
        is_h = (np.arange(size) >= lo) & (np.arange(size) < hi)
        bad = np.flatnonzero(is_h[rows] & is_h[indices] & (rows != indices))
        if bad.size:
            raise ValueError(f"HeightSchur: height row {rows[bad[0]]} holds height column {indices[bad[0]]}")
        self.lo, self.hi, self.size = lo, hi, size
        self.keep = np.flatnonzero(~is_h)
        red = np.full(size, -1, dtype=np.int64)
        red[self.keep] = np.arange(self.keep.size)
        kept = np.flatnonzero(~is_h[rows] & ~is_h[indices])
        hr = np.flatnonzero(is_h[rows] & ~is_h[indices])
        pr = sp.csr_matrix((np.ones(hr.size), (rows[hr] - lo, red[indices[hr]])), shape=(hi - lo, self.keep.size))
        fill = (pr.T @ pr).tocoo()
        r = np.r_[red[rows[kept]], fill.row]
        c = np.r_[red[indices[kept]], fill.col]
        m = sp.csr_matrix((np.ones(r.size), (r, c)), shape=(self.keep.size, self.keep.size))
        m.sum_duplicates()
        m.sort_indices()
        self.indptr, self.indices = m.indptr.astype(np.int32), m.indices.astype(np.int32)
        rptr, rindices = m.indptr.astype(np.int64), m.indices.astype(np.int64)
        self.src = kept
        self.dst = find_all(rptr, rindices, red[rows[kept]], red[indices[kept]])
        self.hh = find_all(indptr, indices, np.arange(lo, hi), np.arange(lo, hi))
        deg = np.diff(indptr)[lo:hi] - 1
        self.nptr = np.zeros(hi - lo + 1, dtype=np.int64)
        self.col_pos = np.empty(int(deg.sum()), dtype=np.int64)
        self.row_pos = np.empty_like(self.col_pos)
        self.nred = np.empty_like(self.col_pos)
        self.s_pos = np.empty(int((deg * deg).sum()), dtype=np.int64)
        ok = _update_maps(indptr, indices, lo, hi, red, rptr, rindices, self.nptr, self.col_pos, self.row_pos,
                          self.nred, self.s_pos)  # fmt: skip
        if not ok:  # cannot happen: the fill holds every update's entry
            raise RuntimeError("HeightSchur: the reduced pattern lacks an update's entry")

    def reduce(self, data: np.ndarray) -> tuple[np.ndarray, ...]:
        """``S``'s data (over :attr:`indptr`, :attr:`indices`), the height pivots, and ``K_rh / p`` and ``K_hr`` in
        the order of :attr:`nred`, from ``K``'s ``data``.

        Raises ``RuntimeError`` at a zero height pivot (a singular step matrix).
        """
        out = np.empty(self.indices.size)
        piv = np.empty(self.hi - self.lo)
        colv, rowv = np.empty(self.nred.size), np.empty(self.nred.size)
        ok = _reduce(data, self.src, self.dst, self.hh, self.nptr, self.col_pos, self.row_pos, self.s_pos, out, piv,
                     colv, rowv)  # fmt: skip
        if not ok:
            raise RuntimeError("a zero film-height pivot in the implicit step's matrix")
        return out, piv, colv, rowv


class ReducedLU:
    """A factorisation of ``K`` made of one of its Schur complement ``S`` (:class:`HeightSchur`).

    ``lu`` solves with ``S`` (``solve(b)`` for ``b`` of shape ``(m,)`` or ``(k, m)``); ``parts`` are
    the pivots, ``K_rh / p`` and ``K_hr`` of :meth:`HeightSchur.reduce`.
    """

    def __init__(self, schur: HeightSchur, lu: Any, parts: tuple[np.ndarray, ...]) -> None:
        self.schur, self.lu = schur, lu
        self.piv, self.colv, self.rowv = parts

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``x`` with ``K x = b``; ``b`` of shape ``(size,)`` or ``(k, size)`` (one right-hand side per row)."""
        s = self.schur
        if b.ndim == 1 and b.dtype == np.float64:  # the common case, without the loops below
            r1 = np.empty(s.keep.size)
            _reduce_rhs(b, s.lo, s.hi, s.nptr, self.colv, s.nred, r1)
            x1 = np.empty(b.size)
            _recover(b, self.lu.solve(r1), s.lo, s.hi, s.nptr, self.rowv, s.nred, self.piv, x1)
            return x1
        b2 = np.atleast_2d(np.asarray(b, dtype=np.float64))
        r = np.empty((b2.shape[0], s.keep.size))
        for j in range(b2.shape[0]):
            _reduce_rhs(b2[j], s.lo, s.hi, s.nptr, self.colv, s.nred, r[j])
        y = np.atleast_2d(self.lu.solve(r[0] if b2.shape[0] == 1 else r))
        x = np.empty_like(b2)
        for j in range(b2.shape[0]):
            _recover(b2[j], y[j], s.lo, s.hi, s.nptr, self.rowv, s.nred, self.piv, x[j])
        return x[0] if np.ndim(b) == 1 else x
