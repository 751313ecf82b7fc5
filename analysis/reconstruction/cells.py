"""What each flooded cell is: cut by the border or not, and how much of it is film or liquid.

A cell's dark pixels (darker than half the local film depth) either lie along the watershed line
that runs along its films, or farther than :func:`off_film_distance` from every line: liquid that
no thin film explains (Plateau borders, liquid between separated bubbles).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.imfilters import square_min


@njit(cache=True)
def _count_where(
    labels: np.ndarray, where: np.ndarray, near: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - numba
    """Pixel counts of each label 0..n (labels > 0): where ``where`` is True, and where neither
    ``where`` nor ``near`` is (dark pixels away from the watershed lines)."""
    out = np.zeros(n + 1)
    off = np.zeros(n + 1)
    for r in range(labels.shape[0]):
        for c in range(labels.shape[1]):
            v = labels[r, c]
            if v > 0:
                if where[r, c]:
                    out[v] += 1.0
                elif near[r, c] == 0:
                    off[v] += 1.0
    return out, off


@njit(cache=True)
def _lines(labels: np.ndarray) -> np.ndarray:  # pragma: no cover - numba
    """1 on the watershed lines (label 0), else 0 (uint8)."""
    out = np.empty(labels.shape, np.uint8)
    for r in range(labels.shape[0]):
        for c in range(labels.shape[1]):
            out[r, c] = 1 if labels[r, c] == 0 else 0
    return out


def off_film_distance(film_width: float, working_factor: float = 1.0) -> int:
    """Distance (px, along rows and columns: a square of ``2 k + 1`` px) from a watershed line beyond
    which a dark pixel is liquid rather than film: half a film width plus 1 px, rounded up, plus
    ``working_factor - 1`` (rounded up) where the dark pixels were found on an image reduced by
    that factor (their edge is known to a working pixel only: without it a rendered dry
    bidisperse foam of 68 px bubbles and 1 px films read as 2.1% liquid and was refused)."""
    return int(np.ceil(0.5 * film_width)) + 1 + max(0, int(np.ceil(working_factor)) - 1)


def edge_strip(bubble_diameter: float) -> int:
    """Width (px) of the strip along the image border in which a cell counts as cut by it: 0.12 of a
    bubble diameter, 2 to 3 px. A fixed 3 px was 0.23 of a diameter at 13 px bubbles, twice what it
    is at 26 px: the development foam resized x0.5 lost 7 bubbles a frame along the crop's edges
    (whole at x1, x2 and x4; their cells 2 px from the border at x0.5), and a Voronoi foam drawn
    with its box film 2-2.5 px inside the image 15-31 of 150 at 14-20 px bubbles."""
    return int(min(3, max(2, round(EDGE_STRIP * bubble_diameter))))


EDGE_STRIP = 0.12  # bubble diameters; 3 px at the 25 px bubbles from which 3 px came


def _border(labels: np.ndarray, mask: np.ndarray, has_roi: bool, n: int, strip: int = 3) -> np.ndarray:
    """Labels 0..n within ``strip`` px of the image border (:func:`edge_strip`), or (``has_roi``) within
    2 px of the outside of ``mask``."""
    border = np.zeros(n + 1, dtype=bool)
    k = strip
    for band in (labels[:k], labels[-k:], labels[:, :k], labels[:, -k:]):
        border[np.unique(band[band > 0])] = True
    if has_roi:
        # within 2 px of the outside: only the box around the outside pixels, 2 px wider, can hold them
        rr, cc = np.flatnonzero(~mask.all(axis=1)), np.flatnonzero(~mask.all(axis=0))
        if rr.size:
            r0, r1 = max(rr[0] - 2, 0), min(rr[-1] + 3, mask.shape[0])
            c0, c1 = max(cc[0] - 2, 0), min(cc[-1] + 3, mask.shape[1])
            near = square_min(mask[r0:r1, c0:c1].view(np.uint8), 5) == 0
            box = labels[r0:r1, c0:c1]
            border[np.unique(box[near & (box > 0)])] = True
    return border
