"""The implicit step's linear solve by a Krylov method: GMRES preconditioned by an incomplete LU.

:class:`IterativeLU` stands where a sparse LU of the augmented step matrix of
:mod:`solvers.dynamics.stiff` would: it is built from the matrix (rows scaled to
unit maximum, then SuperLU's threshold incomplete LU, ``drop_tol`` 1e-4, fill at
most 3x) and its :meth:`IterativeLU.solve` runs restarted GMRES to a relative
residual of :data:`GMRES_RTOL`. It is the ``Params(linear_solver="iterative")``
choice.

Measured (``foam bench step --solver both``; see the README): the augmented
matrix is stiff (the gas makes ``h |lambda|`` reach 10^2-10^4) and indefinite
(its pressure block is ``-I``), so smoothed-aggregation and classical AMG do not
converge on it or on its Schur complement, and the incomplete LU needs 16-32
GMRES iterations at 10^3 bubbles, more at larger foams; its set-up alone costs
more than PARDISO's complete factorisation. ``"auto"`` therefore never takes it
(:data:`ITERATIVE_FROM`); it takes GMRES on the last complete LU
(:mod:`solvers.dynamics.reuse`) from :data:`REUSE_FROM` unknowns, the direct LU below.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import LinearOperator, gmres, spilu

#: GMRES's target: residual norm over right-hand-side norm of the row-scaled system.
GMRES_RTOL = 1e-11
#: Krylov vectors kept before a restart, and restarts allowed.
GMRES_RESTART, GMRES_RESTARTS = 60, 5
#: Unknowns of the augmented system from which ``linear_solver="auto"`` takes the iterative
#: solve: none (it was slower than the direct LU at every size measured, 10^3 to 10^5 bubbles).
ITERATIVE_FROM = float("inf")
#: Unknowns of the augmented system from which ``"auto"`` solves on the last factorisation
#: (:mod:`solvers.dynamics.reuse`) instead of factoring every step matrix (~2·10^4 bubbles; 8
#: unknowns a bubble). The gain grows with the LU's cost over a GMRES iteration's. Measured on an
#: idle machine: ``foam bench cycles --bubbles 1000 --cycles 3 --radius-change 1`` takes 29.8 s wall
#: direct (1488 LUs, 6258 solves, 1439 steps) and 42.1 s reusing (580 LUs, 15551 GMRES iterations,
#: 1562 steps: the iterations cost more than the LUs they save, and the inexact solves cost steps);
#: at 10^4 bubbles (``foam bench step --solver reuse``) an LU and its solve take 144 ms against 51 ms
#: for a 3-iteration GMRES solve on older factors, which the ~3.5x fewer LUs of a cycle with T1s
#: just pay for (a wash); at 10^5 (loaded) an LU takes 2.8 s against 0.16 s a solve. Under heavy
#: load (17-19 on two cores) reuse was already ahead at 300 bubbles (CPU 48.8 against 55.2 s a cycle).
REUSE_FROM = 150_000


class IterativeLU:
    """An incomplete LU of a square sparse matrix and GMRES on it, with a sparse LU's ``solve``.

    Parameters
    ----------
    a : scipy.sparse matrix
        The matrix (here the augmented step matrix; dimensionless on its top rows,
        Pa/m on its pressure rows: the row scaling makes them comparable).
    drop_tol, fill_factor : float
        SuperLU's ILUTP parameters (entries below ``drop_tol`` relative to their
        column dropped; at most ``fill_factor`` times the matrix's entries kept).

    Raises ``RuntimeError`` (as a failed LU does) when the incomplete factorisation
    meets an exactly singular pivot.
    """

    def __init__(self, a: sp.spmatrix, drop_tol: float = 1e-4, fill_factor: float = 3.0) -> None:
        a = sp.csr_matrix(a, copy=True)
        a.eliminate_zeros()
        peak = abs(a).max(axis=1).toarray().ravel()
        self.scale = 1.0 / np.where(peak > 0, peak, 1.0)
        self.a = sp.csr_matrix(sp.diags(self.scale) @ a)
        self.ilu = spilu(self.a.tocsc(), drop_tol=drop_tol, fill_factor=fill_factor, permc_spec="MMD_AT_PLUS_A",
                         diag_pivot_thresh=0.0, options=dict(SymmetricMode=True))  # fmt: skip
        self._m = LinearOperator(a.shape, self.ilu.solve)
        self.iterations = 0  # GMRES iterations over all solves
        self.solves = 0

    def nnz(self) -> int:
        """Entries in the incomplete factors."""
        return int(self.ilu.L.nnz + self.ilu.U.nnz)

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``x`` with ``A x = b`` to GMRES's tolerance (its best iterate if it does not get there)."""
        count = [0]

        def step(_: float) -> None:
            count[0] += 1

        rhs = self.scale * b
        x, _ = gmres(self.a, rhs, M=self._m, rtol=GMRES_RTOL, atol=0.0, restart=GMRES_RESTART,
                     maxiter=GMRES_RESTARTS, callback=step, callback_type="pr_norm")  # fmt: skip
        self.iterations += count[0]
        self.solves += 1
        return x


def choose(linear_solver: str, unknowns: int) -> str:
    """The backend of ``Params.linear_solver`` for a system of ``unknowns``: ``"direct"``, ``"reuse"`` or
    ``"iterative"`` (``"auto"``: ``"reuse"`` from :data:`REUSE_FROM` unknowns, else ``"direct"``)."""
    if linear_solver == "auto":
        if unknowns >= ITERATIVE_FROM:
            return "iterative"
        return "reuse" if unknowns >= REUSE_FROM else "direct"
    if linear_solver not in ("direct", "reuse", "iterative"):
        raise ValueError(f"linear_solver must be 'auto', 'direct', 'reuse' or 'iterative', got {linear_solver!r}")
    return linear_solver
