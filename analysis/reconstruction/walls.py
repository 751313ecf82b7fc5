"""Walls in the film network: lines that run straight through their junctions, which films never do.

By Plateau's laws the films of a dry foam meet three at a junction at 120 degrees; a film meets a
solid wall at 90 degrees, and the wall runs on straight through the junction. A line of the network
(a chain of watershed-line pixels between two junctions) whose directions at both of its ends continue
straight into another line, within :data:`STRAIGHT_DEG` of 180 degrees, is a piece of wall: the cell
wall's edge, the edge of a band beyond it, the box of a rendered foam. The regions on its two sides are
not joined by a film through it, so what lies beyond a wall (the grey band inside the development
frames' right-hand wall, whose small regions look like bubbles) is not part of the foam's connected
cluster (:func:`analysis.reconstruction.reconstruct.build_mesh`).

Measured (directions over a quarter of a bubble diameter of each line, read both from the fitted
junction and along the line's own pixels): on the development frames without a region of interest
39-53 lines of about 1700, nearly all along the two walls (x 731-736 and 760-763, x 42) and a few in
the wet bottom row; the regions beyond the right-hand wall that passed as bubbles drop from 9, 8, 8, 8,
8, 8, 8, 8, 8 to 1, 0, 0, 0, 0, 2, 0, 2, 8 (on frame 9 the wall's line has a gap), the foam's bubbles and
the test region's counts unchanged. Rendered relaxed foams: no line inside the foam (bidisperse, free
boundary: none at all; pinned in a box: some of the box's sides). Not caught: a rendered foam in its
box with another foam's cells beyond the box's side, where the watershed does not run along the side
everywhere (the cells on both sides meet through ordinary films): those cells stay in the mesh.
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
    # two readings of each end's direction: from the fitted junction to the chain pixel ``step`` along, and
    # along the chain from its end pixel (the junction may sit a pixel off the line, which bends a piece a few
    # px long by 20-30 degrees; the pixel chain alone is as uneven on others): a pair is straight if either is
    has = n > 1
    last = pix_xy.shape[0] - 1
    a0 = np.minimum(last, np.where(has, start, 0))
    a1 = np.minimum(last, np.where(has, start + step, 0))
    b0 = np.minimum(last, np.where(has, stop - 1, 0))
    b1 = np.minimum(last, np.where(has, stop - 1 - step, 0))
    u, v = film_ends[:, 0], film_ends[:, 1]
    fu, fv = vertex_xy[v] - vertex_xy[u], vertex_xy[u] - vertex_xy[v]  # no chain: the chord
    readings = (
        np.stack(
            [
                np.where(has[:, None], pix_xy[a1] - vertex_xy[u], fu),
                np.where(has[:, None], pix_xy[b1] - vertex_xy[v], fv),
            ],
            axis=1,
        ),
        np.stack(
            [np.where(has[:, None], pix_xy[a1] - pix_xy[a0], fu), np.where(has[:, None], pix_xy[b1] - pix_xy[b0], fv)],
            axis=1,
        ),
    )
    # the three line ends at each three-fold junction
    ends = film_ends.ravel()
    order = np.argsort(ends, kind="stable")
    counts = np.bincount(ends, minlength=vertex_xy.shape[0])
    three = np.flatnonzero(counts == 3)
    first = np.concatenate([[0], np.cumsum(counts)[:-1]])
    slots = order[first[three][:, None] + np.arange(3)]  # (m, 3) flat (film * 2 + end)
    limit = -np.cos(np.radians(STRAIGHT_DEG))
    straight = np.zeros(2 * nf, dtype=bool)
    for d in readings:
        norm = np.hypot(d[..., 0], d[..., 1])
        unit = np.where(norm[..., None] > 0, d / np.maximum(norm, 1e-12)[..., None], 0.0)
        dirs = unit.reshape(-1, 2)[slots]  # (m, 3, 2)
        for i, j in ((0, 1), (0, 2), (1, 2)):
            hit = (dirs[:, i] * dirs[:, j]).sum(axis=1) < limit
            straight[slots[hit, i]] = True
            straight[slots[hit, j]] = True
    pairs = straight.reshape(nf, 2)
    return pairs[:, 0] & pairs[:, 1]
