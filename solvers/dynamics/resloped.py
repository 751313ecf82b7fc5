"""Kept factors of ``I - c J`` corrected for the drag slopes of a few films (a low-rank Woodbury update).

A Jacobian's film rows are the drag slope ``w'(x)`` times the force's gradient
(:meth:`solvers.dynamics.stiff.StructuredFoam.reslope`), so the Jacobian with the
slopes of the films ``P`` moved by the factors ``r`` is ``J' = D J``, ``D = I + P (r - 1) P^T``, and

``I - c J' = D (A + E)``,  ``A = I - c J``,  ``E = D^-1 - I = P diag(1 / r - 1) P^T``.

With ``Z = A^-1 P`` (one solve with the kept factors per film),
Woodbury's identity solves ``(I - c J') x = b`` as ``u = A^-1 D^-1 b``,
``x = u - Z (diag(1 / (1 / r - 1)) + P^T Z)^-1 P^T u``: the same solution as a
factorisation of the resloped matrix, for one solve and a ``k x k`` system each.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np


class ReslopedLU:
    """The factors ``lu`` of ``I - c J`` with the slopes of the rows ``rows`` scaled by ``ratio``.

    Parameters
    ----------
    lu : object
        Factors solved with ``solve(lu, b)``.
    solve : callable
        ``solve(lu, b)``, the kept factors' solve (counted by its owner).
    rows : ndarray of int
        The film rows whose slope moved (distinct).
    ratio : ndarray
        Their new slopes over the factored ones (positive, not 1).
    n : int
        The state's length.
    columns : dict, optional
        Solved columns ``A^-1 e_i`` by row ``i`` of an earlier correction of the same ``lu``, reused
        where ``rows`` holds ``i``.
    """

    def __init__(self, lu: Any, solve: Callable[[Any, np.ndarray], np.ndarray], rows: np.ndarray,
                 ratio: np.ndarray, n: int, columns: dict[int, np.ndarray] | None = None) -> None:  # fmt: skip
        if np.any(ratio <= 0) or np.any(ratio == 1.0):
            raise ValueError("ReslopedLU: slope ratios must be positive and not 1")
        self.lu, self.rows, self.ratio = lu, rows, ratio
        self._solve = solve
        old = {} if columns is None else columns
        #: The solved columns ``A^-1 e_i`` of these rows (the earlier ones kept, no others: memory stays k columns).
        self.columns: dict[int, np.ndarray] = {}
        z = np.empty((n, rows.size))
        for j, i in enumerate(rows):
            col = old.get(int(i))
            if col is None:
                e = np.zeros(n)
                e[i] = 1.0
                col = solve(lu, e)
            self.columns[int(i)] = z[:, j] = col
        self.z = z
        self.small = np.diag(1.0 / (1.0 / ratio - 1.0)) + z[rows, :]

    def solve(self, b: np.ndarray) -> np.ndarray:
        """``x`` with ``(I - c J') x = b`` (one solve with the kept factors, by the ``solve`` given)."""
        v = b.copy()
        v[self.rows] /= self.ratio
        u = self._solve(self.lu, v)
        return u - self.z @ np.linalg.solve(self.small, u[self.rows])
