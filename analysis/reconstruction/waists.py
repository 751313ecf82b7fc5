"""Markers that hold two bubbles: interiors joined through a gap in the faint film between them.

The bubbles of a dry foam are convex, and so are their interiors (the bright pixels inside their
films, :func:`analysis.reconstruction.thresholds.interior_masks`). Where a faint film fades under the
interior test along a few pixels (the development foam resized x0.5: a doubled film whose two images
blur into one faint band), the interiors of the two bubbles it parts become one piece with a narrow
waist, and one marker floods both. Eroded by 2 working px (4-connected steps), such a piece falls into
two large parts; a convex interior does not (a dark spot inside it makes a hole, not a waist). The gap a
faint film leaves is 1-3 working px wide, and the working image holds 20-48 px per bubble diameter
(:func:`analysis.reconstruction.levels.working_factor`; bubbles under 20 px on a doubled image), so the
erosion is 0.04-0.1 of a diameter at every magnification.

Cost on ``foam bench``'s 2048^2 frame of 5000 bubbles, where no marker is cut: 23.8 -> 20.0 CPU ms (one core,
medians of 5 frames, 2 runs interleaved), the erosion 14 ms of it; the pieces are counted first
(:func:`~analysis.reconstruction.components.label_sizes`) and labelled only where a marker is cut.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.components import label_moments, label_sizes

#: Each part of a marker that the erosion cuts must hold at least this share of the median marker's pixels for
#: the marker to be two bubbles' (a smaller part is the tip of a bubble, or a gap between two images of a film,
#: whose cell the sliver rules decide). Measured on the interiors of the development frames' dry-foam crop
#: (frames 1-3, x1 and x0.5): at 0.25 three markers cut, each two whole bubbles; at 0.15 also a bubble beside the
#: right-hand wall cut into two (x0.5 and x1).
WAIST_PART = 0.25

#: Largest marker cut (share of the median marker's pixels): two whole bubbles of 1.2-1.3 median areas hold about
#: 2.5 median markers; a larger bright region is liquid, a pool or the band beyond a wall, whose parts are no
#: bubbles. Measured without the limit: a bubble inside a pool painted into a render, three beyond the development
#: frames' right-hand wall, a wine foam at x0.25 no longer refused as wet; at 3.5 the development frame's films
#: read as doubled (a second image found by the network's estimate).
WAIST_PIECE = 3.0


@njit(cache=True)
def _core(markers: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - numba
    """The marker pixels (> 0) whose every pixel within 2 steps along rows and columns is a marker pixel (the
    erosion by a diamond of radius 2, pixels beyond the image none), and the pixel count of each label 0..n."""
    rows, cols = markers.shape
    size = np.zeros(n + 1, np.int64)
    h1 = np.zeros((rows, cols), np.bool_)  # the pixel and its two neighbours in the row are set
    h2 = np.zeros((rows, cols), np.bool_)  # and the next two
    for r in range(rows):
        for c in range(cols):
            v = markers[r, c]
            if v > 0:
                size[v] += 1
                if 0 < c < cols - 1 and markers[r, c - 1] > 0 and markers[r, c + 1] > 0:
                    h1[r, c] = True
                    h2[r, c] = 1 < c < cols - 2 and markers[r, c - 2] > 0 and markers[r, c + 2] > 0
    out = np.zeros((rows, cols), np.bool_)
    for r in range(2, rows - 2):
        for c in range(cols):
            if h2[r, c] and h1[r - 1, c] and h1[r + 1, c] and markers[r - 2, c] > 0 and markers[r + 2, c] > 0:
                out[r, c] = True
    return out, size


def split_waists(markers: np.ndarray, n: int) -> tuple[int, np.ndarray]:
    """Give each large part of a marker with a waist a marker of its own, in place.

    Parameters
    ----------
    markers : (rows, cols) int32
        Markers 1..n, 0 elsewhere (:func:`analysis.reconstruction.markers.select_markers`).
    n : int
        Their number.

    Returns
    -------
    n : int
        The number of markers: the first large part of a marker cut keeps its label, the others get
        n + 1, n + 2, ...; the pixels of a cut marker outside its large parts become 0 (flooded).
    split : (n + 1,) bool
        The markers (old labels) that were cut.
    """
    none = np.zeros(n + 1, dtype=bool)
    if n == 0:
        return n, none
    core, sizes = _core(markers, n)
    m, count, origin = label_sizes(core)  # the labels themselves only where a marker is cut
    if m < 2:
        return n, none
    med = float(np.median(sizes[1:]))
    large = count >= WAIST_PART * med
    large[0] = False
    parent = markers[origin[1].astype(np.int64), origin[0].astype(np.int64)].astype(np.int64)  # each part's marker
    parent[0] = 0
    # two or three bubbles' worth at most: a larger bright region (liquid, a pool, the band beyond a wall) is none
    cut = (np.bincount(parent[large], minlength=n + 1) >= 2) & (sizes <= WAIST_PIECE * med)
    cut[0] = False
    if not cut.any():
        return n, none
    parts = label_moments(core)[0]
    ids = np.flatnonzero(large & cut[parent])
    ids = ids[np.argsort(parent[ids], kind="stable")]
    first = np.r_[True, parent[ids][1:] != parent[ids][:-1]]
    lut = np.zeros(m + 1, dtype=np.int32)
    lut[ids[first]] = parent[ids[first]]
    extra = ids[~first]
    lut[extra] = n + 1 + np.arange(extra.size, dtype=np.int32)
    markers[cut[np.maximum(markers, 0)] & (markers > 0)] = 0
    sel = lut[parts] > 0
    markers[sel] = lut[parts][sel]
    return n + int(extra.size), cut
