"""Automatic rectangular region of interest: the foam between cell walls and above dark bands.

In a photograph of a foam in a cell (transmission, films dark), the bubble
interiors make the rows and columns of the foam bright: their median grey level is
that of the bubbles. Cell walls, their dark edges and dark bands (a frame, the
bottom of the cell) make whole columns or rows darker. The region of interest is
the longest run of rows, and then of columns, whose median (films made dark) is at
least ``fraction`` of the median over the middle of the image, shrunk by a margin.
Bright liquid without films stays inside; the segmentation flags it ``oversize``.
"""

from __future__ import annotations

import numpy as np

from analysis.reconstruction.frames import detect_polarity, to_grey
from analysis.reconstruction.imfilters import correct_background


def _longest_run(good: np.ndarray) -> tuple[int, int]:
    """Start and end (exclusive) of the longest run of True in ``good`` ((0, 0) if none)."""
    edges = np.flatnonzero(np.diff(np.r_[0, good.astype(np.int8), 0]))
    if edges.size == 0:
        return 0, 0
    starts, ends = edges[0::2], edges[1::2]
    k = int(np.argmax(ends - starts))
    return int(starts[k]), int(ends[k])


def detect_roi(
    image: np.ndarray, *, films: str = "auto", fraction: float = 0.78, margin: int = 3
) -> tuple[int, int, int, int]:
    """The rectangle ``(x0, y0, x1, y1)`` (px, ends exclusive) holding the foam of ``image``.

    Parameters
    ----------
    image : array
        Grey or colour photograph.
    films : {"auto", "dark", "bright"}
        Film polarity (bright films are inverted first).
    fraction : float
        Rows/columns whose median is below this fraction of the central median are walls or bands.
    margin : int
        Pixels taken off each side of the runs found (the dark edge of a wall is a few px wide).

    Returns the whole image where no wall or band is found; a rectangle of at least a quarter
    of each side otherwise (a shorter run means the profile was no guide: whole axis kept).
    """
    g = to_grey(image)
    pol = detect_polarity(g) if films == "auto" else films
    if pol == "bright":
        g = 1.0 - g
    rows, cols = g.shape
    sub = correct_background(g.astype(np.float32), 64.0)  # illumination gradients out; narrow dark lines stay
    mid_c = slice(cols // 4, max(cols * 3 // 4, cols // 4 + 1))
    # rows: the brightest tenth of each row is bubble interior unless the row is in a dark band
    prof_r = np.percentile(sub[:, mid_c], 90, axis=1)
    ref = float(np.median(prof_r))
    r0, r1 = _longest_run(prof_r >= fraction * ref)
    if r1 - r0 < rows // 4:
        r0, r1 = 0, rows
    # columns: a wall's dark edge darkens the median of its columns
    prof_c = np.median(sub[r0:r1], axis=0)
    ref = float(np.median(prof_c[mid_c]))
    c0, c1 = _longest_run(prof_c >= fraction * ref)
    if c1 - c0 < cols // 4:
        c0, c1 = 0, cols
    y0 = 0 if r0 == 0 else r0 + margin
    y1 = rows if r1 == rows else r1 - margin
    x0 = 0 if c0 == 0 else c0 + margin
    x1 = cols if c1 == cols else c1 - margin
    return x0, y0, x1, y1
