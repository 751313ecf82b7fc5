"""Seeds of walls: the lines of a film network that run straight on through the junctions at both their ends.

By Plateau's laws the films of a dry foam meet three at a junction at 120 degrees; a solid wall runs on
straight through the junctions where films meet it. So a line whose directions at both its junctions continue
straight into another line, within :data:`STRAIGHT_DEG` of 180 degrees, is a piece of a wall or of a
container's side, and :func:`analysis.reconstruction.walls.wall_lines` gathers such seeds into walls. One numba
pass over the junctions (1.5 ms on the 2048^2 bench frame's 15,000 lines).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Largest deviation (degrees) from a straight continuation through a junction for two lines to be one wall.
STRAIGHT_DEG = 20.0


def straight_films(
    vertex_xy: np.ndarray, film_ends: np.ndarray, pix_offsets: np.ndarray, pix_xy: np.ndarray, bubble_diameter: float
) -> np.ndarray:
    """The lines of a network that continue straight through the three-fold junctions at both their ends.

    Parameters
    ----------
    vertex_xy : (nv, 2) float
        Junction positions (px).
    film_ends : (nf, 2) int
        The two junctions of each line.
    pix_offsets : (nf + 1,) int, pix_xy : (n, 2) float
        Each line's pixel chain, ordered from its first junction to its second.
    bubble_diameter : float
        px; a line's direction at a junction is read a quarter of it (at least 2 px) along its chain.

    Returns
    -------
    (nf,) bool
        True for the pieces of wall.
    """
    if film_ends.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    k = max(2, int(0.25 * bubble_diameter))
    limit = -np.cos(np.radians(STRAIGHT_DEG))
    return _straight_films(
        np.ascontiguousarray(vertex_xy, dtype=np.float64),
        np.ascontiguousarray(film_ends, dtype=np.int64),
        np.ascontiguousarray(pix_offsets, dtype=np.int64),
        np.ascontiguousarray(pix_xy, dtype=np.float64).reshape(-1, 2),
        k,
        limit,
    )


@njit(cache=True)
def _straight_films(vxy, fe, off, pix, k, limit):  # pragma: no cover - numba
    """:func:`straight_films` (numba): at each three-fold junction, the directions of its three line ends,
    read three times (from the fitted junction to the chain pixel ``k`` along, along the chain from its end
    pixel, and the chord to the line's other junction: the junction may sit a pixel off the line, which bends
    a piece a few px long by 20-30 degrees, the pixel chain alone is as uneven on others, and a thin wall's
    junctions sit 1-2 px off it on alternate sides, which its pieces' chords average; a chain of one pixel or
    none: the chord); two ends are straight through the junction if any reading's dot product is below
    ``limit``."""
    nf, nv = fe.shape[0], vxy.shape[0]
    start = np.zeros(nv + 1, np.int64)
    for f in range(nf):
        for e in range(2):
            start[fe[f, e] + 1] += 1
    for v in range(nv):
        start[v + 1] += start[v]
    fill = start[:-1].copy()
    slot = np.empty(2 * nf, np.int64)
    for f in range(nf):
        for e in range(2):
            v = fe[f, e]
            slot[fill[v]] = 2 * f + e
            fill[v] += 1
    straight = np.zeros(2 * nf, np.bool_)
    d = np.zeros((3, 3, 2))
    for v in range(nv):
        if start[v + 1] - start[v] != 3:
            continue
        for q in range(3):
            s = slot[start[v] + q]
            f, e = s // 2, s % 2
            a, b = off[f], off[f + 1]
            n = b - a
            w = fe[f, 1 - e]
            for c in range(2):
                d[2, q, c] = vxy[w, c] - vxy[v, c]
            if n > 1:
                st = min(n - 1, k)
                p0, p1 = (a, a + st) if e == 0 else (b - 1, b - 1 - st)
                for c in range(2):
                    d[0, q, c] = pix[p1, c] - vxy[v, c]
                    d[1, q, c] = pix[p1, c] - pix[p0, c]
            else:
                for c in range(2):
                    d[0, q, c] = d[2, q, c]
                    d[1, q, c] = d[2, q, c]
            for r in range(3):
                nn = np.hypot(d[r, q, 0], d[r, q, 1])
                for c in range(2):
                    d[r, q, c] = d[r, q, c] / nn if nn > 0 else 0.0
        for r in range(3):
            for i, j in ((0, 1), (0, 2), (1, 2)):
                if d[r, i, 0] * d[r, j, 0] + d[r, i, 1] * d[r, j, 1] < limit:
                    straight[slot[start[v] + i]] = True
                    straight[slot[start[v] + j]] = True
    out = np.empty(nf, np.bool_)
    for f in range(nf):
        out[f] = straight[2 * f] and straight[2 * f + 1]
    return out
