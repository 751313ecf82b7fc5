"""Anderson mixing of a simplified Newton iteration's increments, for :class:`solvers.dynamics.bdf.FoamBDF`.

The implicit step's iteration ``y <- y + M^-1 F(y)`` with factors ``M`` of an older
Jacobian is a fixed-point iteration whose error contracts at the spectral radius of
``I - M^-1 F'``. A stale drag slope or geometry leaves a few modes (a few films and their
bubbles) with a factor near or beyond one, and the iteration stalls or diverges on those
while the rest converge. Anderson's mixing (type II, Walker and Ni, SIAM J. Numer. Anal. 49,
2011) takes the combination of the last few increments that least-squares cancels the new
one, a secant (multisecant) update on the few modes the increments span: it costs a small
least-squares problem per iteration and no solve or rate evaluation.
"""

from __future__ import annotations

import numpy as np


class Anderson:
    """Mixing of the increments ``f_k`` of an iteration at its iterates ``y_k`` (depth ``depth``).

    Parameters
    ----------
    depth : int
        Past differences kept (at least 1).
    scale : ndarray
        The weights of the least-squares norm (the error test's scale): the increments
        are compared as ``f / scale``.

    Attributes
    ----------
    predicted : float
        The linear model's residual left by the last mixing, as a fraction of the raw
        increment's norm (1.0 when no history was mixed).
    """

    def __init__(self, depth: int, scale: np.ndarray) -> None:
        if depth < 1:
            raise ValueError(f"Anderson: depth must be at least 1, got {depth}")
        self.depth, self.scale = depth, scale
        self.predicted = 1.0
        self.reset()

    def reset(self) -> None:
        """Forget the history (the iteration's matrix changed)."""
        self._dfs: list[np.ndarray] = []  # differences of the scaled increments
        self._moves: list[np.ndarray] = []  # differences of the iterates plus those of the increments
        self._last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # (y, f, f / scale)

    def step(self, y: np.ndarray, f: np.ndarray) -> np.ndarray:
        """The increment to take from ``y``, whose raw increment is ``f`` (a new array; ``y``, ``f`` unchanged)."""
        fs = f / self.scale
        if self._last is not None:
            y0, f0, fs0 = self._last
            self._dfs.append(fs - fs0)
            self._moves.append((y - y0) + (f - f0))
            if len(self._dfs) > self.depth:
                del self._dfs[0], self._moves[0]
        self._last = (y.copy(), f.copy(), fs)
        out = f.copy()
        m = len(self._dfs)
        if m == 0:
            self.predicted = 1.0
            return out
        # The least squares by its normal equations: m (m + 3) / 2 dot products of the state's length, where a
        # QR of the n x m columns cost a third of a linear solve at 10^5 bubbles; the small system's pseudo-inverse
        # drops a direction the columns hardly span.
        gram = np.empty((m, m))
        for i in range(m):
            for j in range(i, m):
                gram[i, j] = gram[j, i] = float(np.dot(self._dfs[i], self._dfs[j]))
        rhs = np.array([float(np.dot(v, fs)) for v in self._dfs])
        gamma = np.linalg.lstsq(gram, rhs, rcond=1e-12)[0]
        ff = float(np.dot(fs, fs))
        left = ff - 2.0 * float(gamma @ rhs) + float(gamma @ gram @ gamma)
        self.predicted = float(np.sqrt(max(left, 0.0) / ff)) if ff > 0 else 0.0
        for g, mv in zip(gamma, self._moves, strict=True):
            out -= g * mv
        return out
