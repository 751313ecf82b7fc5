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

A block preconditioner on the fixed pattern was measured too (not kept): with the augmented
matrix ``[[A, B], [C, -I]]`` (``A = I - c J_loc``), a block LU whose ``A`` is an incomplete LU
(the same ILUTP) and whose Schur complement ``-I - C A^-1 B`` is replaced by the sparse
bubble-by-bubble ``-I - C diag(A)^-1 B``, factored exactly. At 10^3 bubbles (unrelaxed Lloyd
foam, load ~9) GMRES to 1e-10 took 16, 32, 53 and more than 300 iterations for ``c`` = 1 ms,
10 ms, 50 ms and 0.2 s, i.e. 74-1500 ms a solve against 54 ms for SuperLU's complete LU and
its solve; with the exact LU of ``A`` in place of the incomplete one still 16-75 iterations,
so the Schur approximation is what fails (the gas couples a bubble's pressure to its
neighbours' through ``A^-1``, which the diagonal misses). Stopped at 1e-4 it took 3-7
iterations, but the preconditioned residual then hid errors of 2e-5 to 2e-2 against the LU's
solution (with one more Neumann term in the Schur approximation, on a relaxed foam: 2 and 6
iterations, errors 7e-7 and 0.4, for ``c`` = 1 and 50 ms).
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
#: (:mod:`solvers.dynamics.reuse`) instead of factoring every step matrix (~1.25·10^5 bubbles; 8 unknowns a bubble).
#: Reusing pays once a factorisation costs more solves than the GMRES iterations that replace it; over a cycle those
#: are ~27 iterations a saved LU at 10^3 and 10^4 bubbles, and an LU's cost in solves grows with the foam (CPU,
#: ``foam bench step``: 17 at 10^3, 13 at 10^4, 27 at 10^5). One cycle of ``foam bench cycles --bubbles N --cycles 1
#: --radius-change 1`` (CPU s, load 8-11 on two cores; LUs, solves, GMRES iterations, steps): 10^3 direct 16.8 (531,
#: 3257, 0, 575) against reuse 26.0 (257, 3251, 7604, 580); 10^4 (under cProfile) direct 187 (462, 3072, 0, 624)
#: against reuse 235 (219, 2927, 6476, 578). At 10^5, with 10^4's counts and ``foam bench step`` there (LU 3.46 s,
#: solve 0.129 s CPU), the ~240 LUs saved (830 s) cost ~6500 iterations (840 s of solves alone, more with GMRES's
#: own work; a 3-iteration solve took 0.62 s): no gain yet, so ``"auto"`` stays direct there; reuse is ahead only
#: where an LU costs well over ~30 solves. (It was 150 000 unknowns, from one-step figures; earlier, at 10^3 bubbles
#: idle, 3 cycles took 29.8 s direct and 42.1 s reusing.)
REUSE_FROM = 1_000_000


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
