"""Walls in the film network: lines that run straight through their junctions, which films never do.

By Plateau's laws the films of a dry foam meet three at a junction at 120 degrees; a film meets a
solid wall at 90 degrees, and the wall runs on straight through the junction. A line of the network
(a chain of watershed-line pixels between two junctions) whose directions at both of its ends continue
straight into another line, within :data:`STRAIGHT_DEG` of 180 degrees, is a piece of wall: the cell
wall's edge, the edge of a band beyond it, the box of a rendered foam. The regions on its two sides are
not joined by a film through it, so what lies beyond a wall (the grey band inside the development
frames' right-hand wall, whose small regions look like bubbles) is not part of the foam's connected
cluster (:func:`analysis.reconstruction.reconstruct.build_mesh`).

Measured (directions over a quarter of a bubble diameter of each line): on the development frames
without a region of interest 31-46 lines of about 1700, nearly all along the two walls (x 731-736 and
760-763, x 42) and a few in the wet bottom row; the regions beyond the right-hand wall that passed
as bubbles drop from 9, 8, 8, 8, 8, 8, 8, 8, 8 to 3, 2, 2, 2, 2, 8, 2, 8, 8 (on frames 6, 8 and 9 the wall's
line has a gap: a piece between two junctions a few px apart, whose direction is not read), the foam's
bubbles unchanged. Rendered relaxed foams: no line inside the foam (bidisperse, free boundary: none at
all; pinned in a box: a few of the box's sides). Not caught: a rendered foam in its box with another
foam's cells beyond the box's side, where the side's line is broken by two-fold points and short pieces
(9 of its lines read, 2 as walls): the cells beyond stay in the mesh.
"""

from __future__ import annotations

import numpy as np

#: Largest deviation (degrees) from a straight continuation through a junction for two lines to be one wall.
STRAIGHT_DEG = 20.0


def wall_films(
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
    nf = film_ends.shape[0]
    if nf == 0:
        return np.zeros(0, dtype=bool)
    k = max(2, int(0.25 * bubble_diameter))
    start, stop = pix_offsets[:-1], pix_offsets[1:]
    n = stop - start
    step = np.minimum(np.maximum(n - 1, 0), k)
    has = n > 0
    safe = np.minimum(pix_xy.shape[0] - 1, np.maximum(0, np.where(has, start + step, 0)))
    safe_v = np.minimum(pix_xy.shape[0] - 1, np.maximum(0, np.where(has, stop - 1 - step, 0)))
    u, v = film_ends[:, 0], film_ends[:, 1]
    pu = np.where(has[:, None], pix_xy[safe], vertex_xy[v])
    pv = np.where(has[:, None], pix_xy[safe_v], vertex_xy[u])
    d = np.stack([pu - vertex_xy[u], pv - vertex_xy[v]], axis=1)  # (nf, 2 ends, 2)
    norm = np.hypot(d[..., 0], d[..., 1])
    d = np.where(norm[..., None] > 0, d / np.maximum(norm, 1e-12)[..., None], 0.0)
    # the three line ends at each three-fold junction
    ends = film_ends.ravel()
    order = np.argsort(ends, kind="stable")
    counts = np.bincount(ends, minlength=vertex_xy.shape[0])
    three = np.flatnonzero(counts == 3)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    slots = order[first[three][:, None] + np.arange(3)]  # (m, 3) flat (film * 2 + end)
    dirs = d.reshape(-1, 2)[slots]  # (m, 3, 2)
    limit = -np.cos(np.radians(STRAIGHT_DEG))
    straight = np.zeros(2 * nf, dtype=bool)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        hit = (dirs[:, i] * dirs[:, j]).sum(axis=1) < limit
        straight[slots[hit, i]] = True
        straight[slots[hit, j]] = True
    pairs = straight.reshape(nf, 2)
    return pairs[:, 0] & pairs[:, 1]
