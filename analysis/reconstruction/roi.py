"""The region of interest: a mask from the user's rectangle, polygon or mask (:func:`roi_mask`), or found
automatically as a rectangle, the foam between cell walls and above dark bands (:func:`detect_roi`).

In a photograph of a foam in a cell (transmission, films dark), the bubble
interiors make the rows and columns of the foam bright: their median grey level is
that of the bubbles. Cell walls, their dark edges and dark bands (a frame, the
bottom of the cell) make whole columns or rows darker. The region of interest is
the run of rows, and then of columns, whose median (films made dark) is at
least ``fraction`` of the median over the middle of the image that holds the most lines crossed by films,
trimmed to its first and last such line and shrunk by a margin. Empty lines (no film crosses them,
:func:`empty_lines`) inside the run stay in it: a frame of several foams apart keeps them all (the longest
run of lines neither dark nor empty held one foam: 300 of the 1200 bubbles of a render mirrored with its empty
margins, 300 of 500 of two foams side by side or one above the other). A run of
dark columns is a wall only if one of its columns is dark all along (in most rows, no bubble
interior within 0.75 bubble diameters up or down): a column running along a chain of thick films
aligned with it has a dark median too, but meets bubble interiors every bubble diameter or so
(6 px films on 32 px bubbles: 0.92-0.98 of the foam's level, against 0.77-0.80 for the right-hand
wall of the development frames and 0.32-0.48 for dark wall edges).
Bright liquid without films stays inside; the segmentation flags it ``oversize``.

The row and column statistics are exact order statistics of the 16-bit quantised image
(:func:`line_quantile`, two histogram passes): 0.03 CPU s for the column medians of a 2048^2 frame
against 0.12 s for :func:`numpy.median` along the columns; the whole region 0.08 s (was 0.23 s).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit
from scipy import ndimage
from skimage.draw import polygon as draw_polygon

from analysis.reconstruction.frames import detect_polarity, to_grey
from analysis.reconstruction.imfilters import correct_background
from analysis.reconstruction.segmentation import SegmentationError


@njit(cache=True)
def _line_quantile(a: np.ndarray, q: float, axis: int, lo: float, step: float) -> np.ndarray:  # pragma: no cover
    """Quantile ``q`` (linear interpolation) along ``axis`` of ``a`` quantised to 65536 levels of ``step`` from
    ``lo``: a histogram of the high byte of each line, then of the low byte within the bins of the two order
    statistics (linear time; two passes over ``a``, row by row)."""
    rows, cols = a.shape
    nl, n = (cols, rows) if axis == 0 else (rows, cols)
    pos = q * (n - 1)
    k = int(np.floor(pos))
    frac = pos - k
    k1 = min(k + 1, n - 1)
    inv = 1.0 / step
    h1 = np.zeros((nl, 256), np.int32)
    for r in range(rows):
        for c in range(cols):
            u = min(int((a[r, c] - lo) * inv + 0.5), 65535)
            h1[c if axis == 0 else r, u >> 8] += 1
    # the high bin holding rank k (and k1) of each line, and the ranks within it
    b0 = np.empty(nl, np.int64)
    b1 = np.empty(nl, np.int64)
    r0 = np.empty(nl, np.int64)
    r1 = np.empty(nl, np.int64)
    for i in range(nl):
        acc = 0
        b0[i] = -1
        for b in range(256):
            if b0[i] < 0 and acc + h1[i, b] > k:
                b0[i], r0[i] = b, k - acc
            if acc + h1[i, b] > k1:
                b1[i], r1[i] = b, k1 - acc
                break
            acc += h1[i, b]
    h0 = np.zeros((nl, 256), np.int32)
    h2 = np.zeros((nl, 256), np.int32)
    for r in range(rows):
        for c in range(cols):
            i = c if axis == 0 else r
            u = min(int((a[r, c] - lo) * inv + 0.5), 65535)
            if u >> 8 == b0[i]:
                h0[i, u & 255] += 1
            if u >> 8 == b1[i]:
                h2[i, u & 255] += 1
    out = np.empty(nl)
    for i in range(nl):
        v = np.zeros(2)
        for t, (hb, rank, bb) in enumerate(((h0, r0[i], b0[i]), (h2, r1[i], b1[i]))):
            acc = 0
            for b in range(256):
                acc += hb[i, b]
                if acc > rank:
                    v[t] = lo + step * (bb * 256 + b)
                    break
        out[i] = v[0] + frac * (v[1] - v[0])
    return out


def line_quantile(a: np.ndarray, q: float, axis: int) -> np.ndarray:
    """Quantile ``q`` (0-1, linear interpolation as :func:`numpy.quantile`) of each column (``axis=0``) or
    row (``axis=1``) of the 2D array ``a``, to 1/131070 of its range (values quantised to 16 bits).

    Linear time: 0.02 s for the column medians of a 2048^2 image against 0.12 s for ``np.median(axis=0)``.
    """
    lo, hi = float(a.min()), float(a.max())
    return _line_quantile(a, float(q), int(axis), lo, max(hi - lo, 1e-30) / 65535.0)


def _foam_run(good: np.ndarray, empty: np.ndarray) -> tuple[int, int]:
    """Start and end (exclusive) of the run of ``good`` lines (no wall or band) holding the most lines that are not
    ``empty`` (crossed by films), trimmed to its first and last such line ((0, 0) if none). Empty lines inside
    the run stay in it: a frame of several foams apart, empty strips between them, keeps them all, and a foam
    beside an empty margin wider than itself keeps its own run."""
    starts, ends = _runs(good)
    full = np.r_[0, np.cumsum(~empty)]
    if starts.size == 0 or not (full[ends] - full[starts]).any():
        return 0, 0
    k = int(np.argmax(full[ends] - full[starts]))
    idx = starts[k] + np.flatnonzero(~empty[starts[k] : ends[k]])
    return int(idx[0]), int(idx[-1]) + 1


def _runs(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Starts and ends (exclusive) of the runs of True in ``a``."""
    edges = np.flatnonzero(np.diff(np.r_[0, a.astype(np.int8), 0]))
    return edges[0::2], edges[1::2]


def _fill_short(bad: np.ndarray, min_run: int) -> np.ndarray:
    """Runs of ``bad`` closed over gaps shorter than ``min_run / 2`` (a textured wall), then those
    still shorter than ``min_run`` dropped (a film along the axis, not a wall or band)."""
    if min_run <= 1:
        return bad
    out = bad.copy()
    s, e = _runs(~bad)
    for a, b in zip(s, e, strict=True):
        if a > 0 and b < bad.size and b - a < min_run / 2:
            out[a:b] = True
    s, e = _runs(out)
    for a, b in zip(s, e, strict=True):
        if b - a < min_run:
            out[a:b] = False
    return out


def detect_roi(
    image: np.ndarray,
    *,
    films: str = "auto",
    fraction: float = 0.78,
    margin: int = 3,
    background: float = 64.0,
    min_run: int = 1,
    wall: int = 0,
    inner_wall: int = 0,
    corrected: np.ndarray | None = None,
    window: float | None = None,
    uniform: float = 0.86,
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
    background : float
        Scale (px) of the background correction first applied (about 2.4 bubble diameters).
    min_run : int
        Narrower runs of dark rows or columns (px) are films along the axis, not walls or bands
        (the segmentation uses 0.15 bubble diameters: a wall's dark edge is 8 px on the 26 px bubbles
        of the development frames, a film 1-4 px).
    wall : int
        Dark runs up to this width (px) are walls' edges or a container's films: the rectangle ends
        ``margin`` px outside them, so the bubbles they bound stay whole; wider runs (bands) are left
        out with ``margin`` px more. 0 (the default) treats every run as a band.
    inner_wall : int
        Dark runs up to this width (px) that do not reach the frame's edge (something lies beyond them)
        are walls too: a thick wall, whose band the segmentation finds
        (:func:`analysis.reconstruction.wallbands.mark_wall_bands`). The width of a wider run is also read
        across it, line by line (the median count of its dark pixels): a wall turned off the axes darkens a
        run of lines wider than itself (a 40 px wall turned by 12 degrees over 330 px: 79 columns, where
        the region ended inside it and cut 38 of 120 bubbles). A dark band along the frame's edge is
        left out whatever its width, as with ``wall``, unless read across it is at most ``inner_wall`` px
        wide and fills at most :data:`TURNED_SHARE` of its run: a turned wall running out of the frame (a 50 px
        wall turned by 15 degrees, its corner in the frame's last 102 columns: the region ended 12 px inside
        them and cut 21 of 120 bubbles).
    corrected : array, optional
        ``image`` already background-corrected at ``background`` px with films dark (what
        :func:`~analysis.reconstruction.imfilters.correct_background` gives), when the caller has it; it is
        then used as is (``films`` is not needed).
    window : float, optional
        Length (px) of the stretches of a dark column searched for bubble interior; None is 1.5 bubble
        diameters (``background / 1.6``). A run of columns with a dark median is a wall only if one of
        them is dark all along: in most of its rows, the stretch of ``window`` rows centred there holds
        no pixel as bright as ``uniform`` times the foam's (rows smoothed over ``window / 12``). A wall's
        edge is dark all along, whereas a column running along a chain of films (thick films aligned
        with the axis) meets bubble interiors at least every bubble diameter or two.
    uniform : float
        That fraction of the foam's brightness (the same statistic over the middle half of the columns).

    Returns the whole image where no wall or band is found; a rectangle of at least a quarter
    of each side otherwise (a shorter run means the profile was no guide: whole axis kept).
    """
    if corrected is not None:
        if corrected.shape != np.shape(image)[:2]:
            raise ValueError(f"corrected image of shape {corrected.shape} for an image of shape {np.shape(image)}")
        sub = corrected
    else:
        g = to_grey(image, dtype=np.float32, copy=False)
        pol = detect_polarity(g) if films == "auto" else films
        if pol == "bright":
            g = np.float32(1.0) - g
        sub = correct_background(g, background)  # illumination gradients out; narrow dark lines stay
        del g
    rows, cols = sub.shape
    run = max(1, int(round(background / 2.4)))  # a bubble diameter
    empty_r, empty_c = empty_lines(sub, None, fraction, run)
    # rows: the brightest tenth of each row is bubble interior unless the row is in a dark band
    mid_c = _middle(~empty_c)
    prof_r = line_quantile(sub[:, mid_c], 0.9, axis=1)
    ref_r = float(np.median(prof_r[~empty_r])) if (~empty_r).any() else float(np.median(prof_r))
    r0, r1 = _foam_run(~_fill_short(prof_r < fraction * ref_r, min_run), empty_r)
    if r1 - r0 < rows // 4:
        r0, r1 = 0, rows
    # columns: a wall's dark edge darkens the median of its columns, and all along them
    prof_c = line_quantile(sub[r0:r1], 0.5, axis=0)
    ref = float(np.median(prof_c[mid_c]))
    span = 1.5 * background / 2.4 if window is None else float(window)
    dark_c = _uniformly_dark(sub[r0:r1], _fill_short(prof_c < fraction * ref, min_run), mid_c, span, uniform)
    c0, c1 = _foam_run(~dark_c, empty_c)
    if c1 - c0 < cols // 4:
        c0, c1 = 0, cols
    good_r = ~_fill_short(prof_r < fraction * ref_r, min_run)
    good_c = ~dark_c

    # a wall turned off the axes darkens a run of lines wider than itself (a 40 px wall turned by 12 degrees
    # over 330 px: 79 columns): its width is the dark pixels' count across the run, line by line (median)
    def across_c(s: int, e: int) -> float:
        return float(np.median((sub[r0:r1, s:e] < fraction * ref).sum(axis=1)))

    def across_r(s: int, e: int) -> float:
        return float(np.median((sub[s:e, mid_c] < fraction * ref_r).sum(axis=0)))

    y0, y1 = _edges(good_r, r0, r1, margin, wall, inner_wall, across_r)
    x0, x1 = _edges(good_c, c0, c1, margin, wall, inner_wall, across_c)
    return x0, y0, x1, y1


#: Largest share of a row's or column's pixels darker than ``fraction`` of the foam's level (films) for it
#: to be empty (no foam: flat background). Measured (background-corrected, the darkest of 0.78): flat
#: background with noise of 1-4% of its level 0, 6% 0.0067; rendered foams (12-100 px bubbles, films 1-6 px,
#: noise 0-10%) 0.003-0.17 on most lines, down to 0 on a few single lines (rows along a film's edge), so
#: only runs of empty lines a bubble diameter long count.
EMPTY_SHARE = 0.01


def empty_lines(sub: np.ndarray, axis: int | None, fraction: float = 0.78, min_run: int = 1) -> Any:
    """Columns (``axis=0``) or rows (``axis=1``) of ``sub`` (films dark, background-corrected) that no film
    crosses: at most :data:`EMPTY_SHARE` of their pixels darker than ``fraction`` of the foam's level (the
    frame's 90% quantile, the bubbles' interiors), in runs at least ``min_run`` lines long. ``axis=None``
    gives ``(rows, columns)`` from one pass over the pixels (numba: 4.3 CPU ms on the 2048^2 bench frame,
    6.5 ms with a dark mask and numpy's counts along both axes; one core, load 8)."""
    vals = sub.ravel()[:: max(1, sub.size // 500000)]
    k = int(0.9 * (vals.size - 1))
    ref = float(np.partition(vals, k)[k])
    # the threshold in the image's type, as numpy compares an array with a Python float
    per_row, per_col = _dark_counts(np.ascontiguousarray(sub), sub.dtype.type(fraction * ref))
    out = []
    for ax in (1, 0) if axis is None else (axis,):
        empty = (per_row if ax == 1 else per_col) <= EMPTY_SHARE * sub.shape[ax]
        starts, ends = _runs(empty)
        for s0, e0 in zip(starts, ends, strict=True):
            if e0 - s0 < min_run:
                empty[s0:e0] = False
        out.append(empty)
    return tuple(out) if axis is None else out[0]


@njit(cache=True)
def _dark_counts(sub: np.ndarray, below: Any) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - numba
    """Pixels of each row and of each column of ``sub`` under ``below``, in one pass."""
    rows, cols = sub.shape
    per_row = np.zeros(rows, np.int64)
    per_col = np.zeros(cols, np.int64)
    for r in range(rows):
        m = 0
        for c in range(cols):
            if sub[r, c] < below:
                m += 1
                per_col[c] += 1
        per_row[r] = m
    return per_row, per_col


def _middle(keep: np.ndarray) -> slice:
    """The middle half of the columns between the first and last ``keep`` column (all of them if none)."""
    idx = np.flatnonzero(keep)
    a, b = (int(idx[0]), int(idx[-1]) + 1) if idx.size else (0, keep.size)
    return slice(a + (b - a) // 4, max(a + 3 * (b - a) // 4, a + (b - a) // 4 + 1))


def _uniformly_dark(sub: np.ndarray, dark: np.ndarray, mid: slice, window: float, uniform: float) -> np.ndarray:
    """The runs of ``dark`` (runs of columns of ``sub`` with a dark median) holding a column that is dark all along:
    the median over its rows of the brightest pixel within ``window / 2`` rows (rows smoothed over
    ``window / 12``) under ``uniform`` times the same statistic over the middle columns ``mid`` (64 of
    them); other runs dropped. Only the dark columns and the 64 are filtered: the cost of a few columns."""
    cand = np.flatnonzero(dark)
    if cand.size == 0 or window < 2:
        return dark
    ref_c = np.unique(np.linspace(mid.start, mid.stop - 1, 64).astype(np.int64))
    a = np.ascontiguousarray(sub[:, np.r_[cand, ref_c]], dtype=np.float32)
    a = ndimage.uniform_filter1d(a, max(3, int(round(window / 12.0))), axis=0, mode="nearest")
    top = np.median(ndimage.maximum_filter1d(a, max(2, int(round(window))), axis=0, mode="nearest"), axis=0)
    along = np.zeros(dark.size, bool)
    along[cand] = top[: cand.size] < uniform * float(np.median(top[cand.size :]))
    out = dark.copy()
    for s, e in zip(*_runs(dark), strict=True):
        out[s:e] = along[s:e].any()
    return out


#: Largest share of a dark run's width along the frame's edge that its dark pixels fill, read across it line by
#: line, for the run to be a turned wall running out of the frame rather than a band along the edge (a band
#: fills its run: 0.9-1; a 50 px wall turned by 15 degrees over 330 px 0.61 of its 102 columns).
TURNED_SHARE = 0.8


def _edges(
    good: np.ndarray, a: int, b: int, margin: int, wall: int, inner_wall: int = 0, across: Any = None
) -> tuple[int, int]:
    """The ends of the foam's run ``[a, b)`` of ``good`` rows or columns: inside a wide dark run (a band)
    by ``margin``, outside a narrow one (at most ``wall`` px, or ``inner_wall`` px where it does not reach
    the frame's edge: a wall's dark edge or a thick wall, which bounds the bubbles next to it) by ``margin``,
    so those bubbles stay whole. ``across(s, e)``, if given, is the width (px) of the dark run of lines
    ``[s, e)`` read across it, for a run that does not reach the frame's edge and is wider than ``inner_wall``
    (a turned wall)."""
    n = good.size
    lo, hi = a, b

    def narrow(s: int, e: int, edge: bool) -> bool:
        if edge:  # a band, unless a wall turned off the axes runs out of the frame there (read across, narrow)
            if e - s <= wall or across is None or inner_wall <= 0:
                return e - s <= wall
            w = across(s, e)
            return w <= max(wall, inner_wall) and w <= TURNED_SHARE * (e - s)
        limit = max(wall, inner_wall)
        return e - s <= limit or (across is not None and inner_wall > 0 and across(s, e) <= limit)

    if a > 0:
        s = a
        while s > 0 and not good[s - 1]:
            s -= 1
        lo = max(0, s - margin) if narrow(s, a, s == 0) else a + margin
    if b < n:
        e = b
        while e < n and not good[e]:
            e += 1
        hi = min(n, e + margin) if narrow(b, e, e == n) else b - margin
    return lo, hi


def roi_mask(roi: Any, shape: tuple[int, int]) -> np.ndarray:
    """A boolean mask of ``shape`` from a region of interest.

    ``roi`` is None (the whole image), a rectangle ``(x0, y0, x1, y1)`` in pixels
    (x = column, y = row, ends exclusive), a polygon ``(k, 2)`` of (x, y) corners
    (k >= 3), or a boolean mask of the image's shape.
    """
    if roi is None:
        return np.ones(shape, dtype=bool)
    a = np.asarray(roi)
    if a.dtype == bool:
        if a.shape != tuple(shape):
            raise SegmentationError(f"region-of-interest mask has shape {a.shape}, image has {tuple(shape)}")
        return a.copy()
    if a.shape == (4,):
        x0, y0, x1, y1 = (int(round(float(v))) for v in a)
        if not (x1 > x0 and y1 > y0):
            raise SegmentationError(f"region-of-interest rectangle {tuple(a.tolist())} is empty (want x0<x1, y0<y1)")
        m = np.zeros(shape, dtype=bool)
        m[max(y0, 0) : min(y1, shape[0]), max(x0, 0) : min(x1, shape[1])] = True
        return m
    if a.ndim == 2 and a.shape[1] == 2 and a.shape[0] >= 3:
        m = np.zeros(shape, dtype=bool)
        rr, cc = draw_polygon(a[:, 1], a[:, 0], shape=shape)
        m[rr, cc] = True
        return m
    raise SegmentationError(
        f"region of interest must be (x0, y0, x1, y1), a (k, 2) polygon or a mask, got shape {a.shape}"
    )
