"""The implicit step's linear solve on an older factorisation: GMRES preconditioned by the last LU.

A sparse LU of the step matrix ``I - c J`` (:mod:`solvers.dynamics.stiff`) costs
10-25 solves with it, and its cost grows faster than the foam (nested dissection
on a planar mesh); a solve costs about its factors' size. The BDF step refactors
whenever the step ``c`` changes or Newton's iteration asks for a fresher Jacobian
(the drag's slope), ~1.1 times a step. Here the matrix of such a request is only
*kept* (its values, for products), and the request's solves run GMRES on
``I - c J`` preconditioned by the last factorisation ``(I - c0 J0)^-1``, whose
eigenvalues relative to the new matrix lie between 1 and ``c / c0``: a few
iterations. A new factorisation is made when GMRES does not reach :data:`RTOL`
within :data:`MAX_ITER` iterations (the old one no longer fits), and for the next
new matrix once the iterations spent on the old factors exceed a factorisation's
cost (:data:`BUDGET`). Newton's iteration checks its own convergence, so the
integration's accuracy stays the direct solve's (an increment off by ``RTOL`` of
itself slows Newton's contraction by about that much).

The system is the ``n x n`` one, not the augmented one: with a zero right-hand side
on the pressure rows, the augmented factor's top block solves ``I - c0 J0`` exactly,
and ``(I - c J) x = A11 x + A12 (A21 x)`` from two products with the augmented matrix,
so GMRES works in the state's units (m) only.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

#: GMRES's target: the preconditioned residual's norm over the preconditioned right-hand side's.
RTOL = 1e-3
#: GMRES iterations (each one solve with the old factors) before a fresh factorisation is made instead.
MAX_ITER = 6
#: A factorisation's cost in solves with its factors (measured, CPU: 17 at 10^3 bubbles, 13 at 10^4, 26
#: at 10^5). Once the GMRES iterations on the current factors exceed it (beyond the one solve each a
#: fresh factorisation would still need), the next new matrix is factored: the ski-rental rule, at most
#: twice the cost of the best choice made in hindsight. A count, not a clock, so runs repeat exactly.
BUDGET = 12.0


class Factors:
    """The last factorisation of one solver's step matrices, shared by its :class:`StaleLU` objects.

    ``factor(data)`` must return ``(lu, n, nb)`` as :func:`solvers.dynamics.stiff._lu` does.
    ``counts`` (optional) gets its ``nlu`` (factorisations), ``nsolve`` (solves asked for) and
    ``ngmres`` (GMRES iterations) attributes incremented.
    """

    def __init__(self, factor: Any, counts: Any = None) -> None:
        self._factor, self._counts = factor, counts
        self.lu: Any = None
        self.owner: StaleLU | None = None  # the matrix the factors are of
        self.iterations = 0  # GMRES iterations over all solves
        self.solves = 0
        self.factorisations = 0
        self.debt = 0.0  # GMRES iterations beyond one a solve since the last factorisation

    def matrix(self, data: np.ndarray, matrix: sp.csr_matrix, n: int) -> StaleLU:
        """The step matrix with values ``data`` to solve with; factored at once if the old factors cost too much."""
        m = StaleLU(self, data, matrix, n)
        if self.lu is None or self.debt >= BUDGET:
            self.refactor(m)
        return m

    def _count(self, name: str, k: int = 1) -> None:
        if self._counts is not None:
            setattr(self._counts, name, getattr(self._counts, name, 0) + k)

    def refactor(self, m: StaleLU) -> None:
        """Factor ``m``'s matrix; it becomes the preconditioner of every later solve."""
        self.lu = None  # a failed factorisation leaves none
        self.owner = None
        self.lu = self._factor(m.data)
        self.owner = m
        self.debt = 0.0
        self.factorisations += 1
        self._count("nlu")

    def top_solve(self, r: np.ndarray) -> np.ndarray:
        """``(I - c0 J0)^-1 r``: the factored augmented system with zero pressure rows, its top block."""
        f, n, nb = self.lu
        return f.solve(np.concatenate([r, np.zeros(nb)]))[:n]


class StaleLU:
    """The step matrix ``I - c J`` (augmented CSR ``matrix``, values ``data``) solved on :class:`Factors`' LU."""

    def __init__(self, factors: Factors, data: np.ndarray, matrix: sp.csr_matrix, n: int) -> None:
        self.factors, self.data, self.matrix, self.n = factors, data, matrix, n
        self.last_iterations = 0
        self._blocks: tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix] | None = None  # made at the first product

    def apply(self, x: np.ndarray) -> np.ndarray:
        """``(I - c J) x = A11 x + A12 (A21 x)`` (the pressure change ``z = A21 x`` eliminated)."""
        if self._blocks is None:
            n, k = self.n, self.matrix
            self._blocks = (k[:n, :n], k[:n, n:], k[n:, :n])
        a11, a12, a21 = self._blocks
        return a11 @ x + a12 @ (a21 @ x)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``x`` with ``(I - c J) x = b``: the factors' own solve if they are of this matrix, else GMRES on them."""
        fac = self.factors
        fac.solves += 1
        fac._count("nsolve")
        if fac.lu is None:
            fac.refactor(self)
        if fac.owner is self:
            self.last_iterations = 0
            return fac.top_solve(b)
        x, k = gmres(self.apply, fac.top_solve, b, RTOL, MAX_ITER)
        fac.iterations += k
        fac.debt += k - 1
        fac._count("ngmres", k)
        self.last_iterations = k
        if x is not None:
            return x
        fac.refactor(self)
        return fac.top_solve(b)


def gmres(apply: Any, precondition: Any, b: np.ndarray, rtol: float, max_iter: int) -> tuple[np.ndarray | None, int]:
    """Left-preconditioned GMRES from ``x = 0``: ``(x, iterations)``, ``x`` None if ``rtol`` was not reached.

    Stops when ``|M^-1 (b - A x)| <= rtol |M^-1 b|`` (2-norms; with ``M`` near ``A`` this is
    the error relative to the solution). Modified Gram-Schmidt, Givens rotations, no restart.
    """
    r0 = precondition(b)
    beta = float(np.linalg.norm(r0))
    if beta == 0.0 or not np.isfinite(beta):
        return (np.zeros_like(b) if beta == 0.0 else None), 0
    v = np.empty((max_iter + 1, b.size))
    v[0] = r0 / beta
    h = np.zeros((max_iter + 1, max_iter))
    cs, sn = np.zeros(max_iter), np.zeros(max_iter)
    g = np.zeros(max_iter + 1)
    g[0] = beta
    for k in range(max_iter):
        w = precondition(apply(v[k]))
        for i in range(k + 1):
            h[i, k] = float(w @ v[i])
            w -= h[i, k] * v[i]
        h[k + 1, k] = float(np.linalg.norm(w))
        if not np.isfinite(h[k + 1, k]):
            return None, k + 1
        breakdown = h[k + 1, k] == 0.0  # the Krylov space holds the solution
        if not breakdown:
            v[k + 1] = w / h[k + 1, k]
        for i in range(k):
            t = cs[i] * h[i, k] + sn[i] * h[i + 1, k]
            h[i + 1, k] = -sn[i] * h[i, k] + cs[i] * h[i + 1, k]
            h[i, k] = t
        rho = float(np.hypot(h[k, k], h[k + 1, k]))
        if rho == 0.0:
            return None, k + 1
        cs[k], sn[k] = h[k, k] / rho, h[k + 1, k] / rho
        h[k, k], h[k + 1, k] = rho, 0.0
        g[k + 1] = -sn[k] * g[k]
        g[k] = cs[k] * g[k]
        if abs(g[k + 1]) <= rtol * beta or breakdown:
            y = np.linalg.solve(np.triu(h[: k + 1, : k + 1]), g[: k + 1])
            return v[: k + 1].T @ y, k + 1
    return None, max_iter
