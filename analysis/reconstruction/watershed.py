"""Meyer's flooding with a one-pixel watershed line, in linear time (a hand-written numba kernel).

:func:`skimage.segmentation.watershed` (``watershed_line=True``) floods from a priority queue
(``O(n log n)``). On the levels and markers of a 2048^2 frame of 5000 bubbles (1.46 M of its
4.2 M pixels to flood) it takes 7.7 CPU s on one core, :func:`flood_watershed` 0.20 s (load 16;
0.2-0.33 s at load 9-15), with the same labels on every pixel of that frame (where two fronts
meet on a plateau the queue order decides; the test asks 99.9% agreement on rendered foams).
The kernel is kept for that factor; the rest of the segmentation uses numpy, scipy.ndimage and
short numba passes (:mod:`analysis.reconstruction.thresholds`, :mod:`analysis.reconstruction.scale`).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def flood_watershed(levels: np.ndarray, labels: np.ndarray, n_levels: int) -> None:  # pragma: no cover - numba
    """Meyer's flooding with a one-pixel watershed line, in place, on 4-connected pixels.

    ``levels`` (rows, cols) are integer elevations in ``0..n_levels-1`` (films high);
    ``labels`` holds the markers (> 0), 0 for pixels to flood and -1 for pixels outside
    the mask. Pixels are taken lowest level first, first in first out within a level
    (a hierarchical queue: one contiguous bucket per level, sized by the histogram of
    the pixels to flood, plus one FIFO for the level being flooded), so fronts meet on
    the crest of a film; a pixel reached by two labels becomes line (0), and a pixel no
    marker reaches becomes -1. This is the algorithm of
    :func:`skimage.segmentation.watershed` with ``watershed_line=True``, in linear time.
    """
    rows, cols = labels.shape
    n = rows * cols
    lab = labels.ravel()
    lev = levels.ravel()
    QUEUED = -2
    LINE_T = -3
    cap = np.zeros(n_levels + 1, np.int64)
    nfl = 0
    for p in range(n):
        if lab[p] == 0:
            cap[lev[p] + 1] += 1
            nfl += 1
    for i in range(n_levels):
        cap[i + 1] += cap[i]
    bfill = cap[:-1].copy()
    bucket = np.empty(max(nfl, 1), np.int32)
    cq = np.empty(max(nfl, 1), np.int32)
    for p in range(n):
        if lab[p] != 0:
            continue
        r = p // cols
        c = p - r * cols
        if (
            (r > 0 and lab[p - cols] > 0)
            or (r < rows - 1 and lab[p + cols] > 0)
            or (c > 0 and lab[p - 1] > 0)
            or (c < cols - 1 and lab[p + 1] > 0)
        ):
            lv = lev[p]
            bucket[bfill[lv]] = p
            bfill[lv] += 1
    # mark queued after the scan (a neighbour test above must see the original zeros only)
    for lv in range(n_levels):
        for i in range(cap[lv], bfill[lv]):
            lab[bucket[i]] = QUEUED
    for cur in range(n_levels):
        head = 0
        tail = 0
        for i in range(cap[cur], bfill[cur]):
            cq[tail] = bucket[i]
            tail += 1
        while head < tail:
            p = cq[head]
            head += 1
            r = p // cols
            c = p - r * cols
            found = 0
            two = False
            if r > 0:
                v = lab[p - cols]
                if v > 0:
                    found = v
            if r < rows - 1:
                v = lab[p + cols]
                if v > 0:
                    if found == 0:
                        found = v
                    elif v != found:
                        two = True
            if c > 0:
                v = lab[p - 1]
                if v > 0:
                    if found == 0:
                        found = v
                    elif v != found:
                        two = True
            if c < cols - 1:
                v = lab[p + 1]
                if v > 0:
                    if found == 0:
                        found = v
                    elif v != found:
                        two = True
            if two:
                lab[p] = LINE_T
                continue
            lab[p] = found
            for k in range(4):
                if k == 0:
                    if r == 0:
                        continue
                    q = p - cols
                elif k == 1:
                    if r == rows - 1:
                        continue
                    q = p + cols
                elif k == 2:
                    if c == 0:
                        continue
                    q = p - 1
                else:
                    if c == cols - 1:
                        continue
                    q = p + 1
                if lab[q] == 0:
                    lab[q] = QUEUED
                    lq = lev[q]
                    if lq <= cur:
                        cq[tail] = q
                        tail += 1
                    else:
                        bucket[bfill[lq]] = q
                        bfill[lq] += 1
    for p in range(n):
        v = lab[p]
        if v == LINE_T:
            lab[p] = 0
        elif v == 0 or v == QUEUED:
            lab[p] = -1
