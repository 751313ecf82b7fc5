"""Bilinear sampling of an image at sub-pixel points, for kernels that read profiles across films.

One function for the two rules at the border that its callers need: a profile across a sliver
(:mod:`analysis.reconstruction.pairing`) clamps its points to the image (the border pixels repeat), a
film's darkness profile (:mod:`analysis.reconstruction.filmcentre`) reads 0 beyond it (no film there).
One loop samples a profile along a straight line (:func:`sample_line`): across a sliver
(:func:`analysis.reconstruction.pairing.profile_across`) and across a film for its width
(:mod:`analysis.reconstruction.filmwidth`).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def bilinear(g: np.ndarray, x: float, y: float, clamp: bool) -> float:  # pragma: no cover - numba
    """The image ``g`` (rows, cols) at (x = column, y = row), px, interpolated bilinearly from its four
    nearest pixels.

    A point beyond the pixels' centres (``x`` outside ``0..cols - 1`` or ``y`` outside ``0..rows - 1``) is
    moved to the nearest point of the image with ``clamp`` (the border's value), else reads 0.
    """
    rows, cols = g.shape
    if clamp:
        x = min(max(x, 0.0), cols - 1.0)
        y = min(max(y, 0.0), rows - 1.0)
    elif x < 0.0 or y < 0.0 or x > cols - 1.0 or y > rows - 1.0:
        return 0.0
    c0, r0 = int(x), int(y)
    c1, r1 = min(c0 + 1, cols - 1), min(r0 + 1, rows - 1)
    fx, fy = x - c0, y - r0
    a = g[r0, c0] * (1.0 - fx) + g[r0, c1] * fx
    b = g[r1, c0] * (1.0 - fx) + g[r1, c1] * fx
    return a * (1.0 - fy) + b * fy


@njit(cache=True)
def sample_line(
    g: np.ndarray, r: float, c: float, dr: float, dc: float, start: float, step: float, clamp: bool, out: np.ndarray
) -> None:  # pragma: no cover - numba
    """``out[i]`` = the image ``g`` (:func:`bilinear`, the border rule ``clamp``) at the point ``s = start + i step``
    px from ``(r, c)`` (row, column, px) along the unit direction ``(dr, dc)``: a profile across a film, in place."""
    for i in range(out.size):
        s = start + i * step
        out[i] = bilinear(g, c + s * dc, r + s * dr, clamp)
