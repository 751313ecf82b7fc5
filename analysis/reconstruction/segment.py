"""Watershed segmentation of a foam photograph into bubbles and a one-pixel film skeleton.

The paper's SI "Cellular Segmentation": background correction, then Meyer's
flooding (:func:`skimage.segmentation.watershed` with ``watershed_line=True``)
from markers in the bubble interiors, on the film intensity. The result is a
label image whose 0 pixels form a one-pixel-wide skeleton; -1 marks pixels
outside the region of interest. Bubbles cut by the image border or the region
of interest are flagged (``border``), regions far larger than the typical
bubble (liquid, the space around a cluster) are flagged (``oversize``);
neither is dropped from the labels, so their films with the foam remain.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit
from scipy import ndimage
from skimage.draw import polygon as draw_polygon
from skimage.filters import threshold_otsu

from analysis.reconstruction.frames import detect_polarity, to_grey
from analysis.reconstruction.imfilters import black_tophat, correct_background, gaussian
from analysis.reconstruction.roi import detect_roi

OUTSIDE = -1
LINE = 0
_CROSS = ndimage.generate_binary_structure(2, 1)
_SQUARE = ndimage.generate_binary_structure(2, 2)


class SegmentationError(ValueError):
    """An image in which no foam can be segmented (uniform, empty, no bubbles, no film network)."""


class NoFilmNetworkError(SegmentationError):
    """The bubbles are not separated by a connected network of thin films (e.g. a bubbly liquid)."""


@dataclass
class Segmentation:
    """Labelled bubbles of one frame (pixel units: x = column, y = row of the pixel centre).

    Attributes
    ----------
    labels : (rows, cols) int32
        Bubble label 1..n, 0 on the one-pixel watershed lines, -1 outside the region of interest.
    films : {"dark", "bright"}
        The polarity used.
    area : (n + 1,) float
        Pixel count of each label (index 0 unused).
    centroid : (n + 1, 2) float
        Centroid (x, y) of each label.
    border : (n + 1,) bool
        Label cut by the image border or the edge of the region of interest.
    oversize : (n + 1,) bool
        Label larger than ``max_area_factor`` times the median bubble area.
    fill : (n + 1,) float
        Fraction of each region covered by its bright interior (the rest is film).
    stats : dict
        Thresholds and counts, for reports.
    """

    labels: np.ndarray
    films: str
    area: np.ndarray
    centroid: np.ndarray
    border: np.ndarray
    oversize: np.ndarray
    fill: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def n_labels(self) -> int:
        """Number of labelled regions (bubbles, border bubbles and oversize regions)."""
        return int(self.area.shape[0] - 1)

    @property
    def bubbles(self) -> np.ndarray:
        """Labels of the whole bubbles: neither cut by the border nor oversize."""
        ok = ~(self.border | self.oversize)
        ok[0] = False
        return np.flatnonzero(ok)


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


@njit(cache=True)
def _region_sums(labels: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel count and sums of x (column) and y (row) of every label 1..n."""
    area = np.zeros(n + 1)
    sx = np.zeros(n + 1)
    sy = np.zeros(n + 1)
    rows, cols = labels.shape
    for r in range(rows):
        for c in range(cols):
            v = labels[r, c]
            if v > 0:
                area[v] += 1.0
                sx[v] += c
                sy[v] += r
    return area, sx, sy


@njit(cache=True)
def _quantize(g: np.ndarray, inv_step: np.float32) -> np.ndarray:  # pragma: no cover - numba
    """``g / step`` clipped to 0..65535 as uint16."""
    out = np.empty(g.shape, np.uint16)
    for r in range(g.shape[0]):
        for c in range(g.shape[1]):
            out[r, c] = np.uint16(min(max(g[r, c] * inv_step, np.float32(0.0)), np.float32(65535.0)))
    return out


@njit(cache=True)
def _interior(g, t, hat, th, step, mask):  # pragma: no cover - numba
    """Bubble interior: brighter than ``t``, not on a thin film (top-hat ``hat * step < th``), inside ``mask``."""
    out = np.empty(g.shape, np.bool_)
    use_hat = hat.shape == g.shape
    for r in range(g.shape[0]):
        for c in range(g.shape[1]):
            ok = g[r, c] > t and mask[r, c]
            if ok and use_hat:
                ok = np.float32(hat[r, c]) * np.float32(step) < th
            out[r, c] = ok
    return out


@njit(cache=True)
def _remap(markers: np.ndarray, remap: np.ndarray, n: int) -> np.ndarray:  # pragma: no cover - numba
    """Relabel ``markers`` in place through ``remap``; returns the pixel count of each new label 0..n."""
    count = np.zeros(n + 1)
    for r in range(markers.shape[0]):
        for c in range(markers.shape[1]):
            v = remap[markers[r, c]]
            markers[r, c] = v
            count[v] += 1.0
    return count


def segment(
    image: np.ndarray,
    *,
    roi: Any = None,
    films: str = "auto",
    background: float | None = 64.0,
    smooth: float = 1.0,
    film_size: float | None = 9.0,
    min_area: float = 12.0,
    min_area_fraction: float = 0.1,
    max_area_factor: float = 25.0,
) -> Segmentation:
    """Segment one photograph into bubbles separated by a one-pixel watershed skeleton.

    Parameters
    ----------
    image : array
        Grey or RGB image (any numeric type).
    roi : optional
        Region of interest, see :func:`roi_mask`; pixels outside it are label -1. ``"auto"``
        finds the rectangle between cell walls and above dark bands (:func:`analysis.reconstruction.roi.detect_roi`);
        ``stats["roi"]`` records the rectangle used.
    films : {"auto", "dark", "bright"}
        Film polarity; ``"auto"`` uses :func:`~analysis.reconstruction.frames.detect_polarity`.
    background : float or None
        Scale (px, about a bubble diameter or more) of the background correction; None skips it.
    smooth : float
        Gaussian smoothing (px) before thresholding and flooding; 0 for binary skeletons.
    film_size : float or None
        Widest film (px) picked up by a black top-hat, so that faint thin films count
        as film whatever their contrast; None uses the global (Otsu) threshold only.
    min_area, min_area_fraction : float
        Bubble interiors smaller than ``min_area`` (px^2) or than ``min_area_fraction`` of the
        median interior are noise (specks, slivers between doubled film images) and get no
        bubble of their own.
    max_area_factor : float
        Regions larger than this times the median bubble area are flagged ``oversize``.

    Raises
    ------
    SegmentationError
        For a uniform or empty image, an empty region of interest, or no bubble found.
    """
    grey = to_grey(image)
    if grey.ndim != 2 or min(grey.shape) < 8:
        raise SegmentationError(f"image of shape {grey.shape} is too small to hold a foam")
    if isinstance(roi, str):
        if roi != "auto":
            raise SegmentationError(f"region of interest must be a rectangle, polygon, mask or 'auto', not {roi!r}")

        roi = detect_roi(grey, films=films)
    mask = roi_mask(roi, grey.shape)
    if not mask.any():
        raise SegmentationError("the region of interest is empty")
    inside = grey[mask] if roi is not None else grey
    span = float(np.ptp(inside))
    if span < 1e-3:
        raise SegmentationError(f"the image is uniform (grey levels span {span:.2g}): no films to segment")
    pol = detect_polarity(inside.reshape(1, -1)) if films == "auto" else films
    if pol not in ("dark", "bright"):
        raise SegmentationError(f"films must be 'auto', 'dark' or 'bright', not {films!r}")
    g = grey.astype(np.float32) if pol == "dark" else np.float32(1.0) - grey.astype(np.float32)
    if background:
        g = correct_background(g, background)
    if smooth > 0:
        g = gaussian(g, smooth)
    vals = (g[mask] if roi is not None else g.ravel())[:: max(1, mask.size // 500000)]
    t = float(threshold_otsu(vals)) if np.ptp(vals) > 0 else float(vals.max())
    lo, hi = (float(v) for v in np.percentile(vals, [0.1, 99.9]))
    if film_size:
        # thin dark lines of any contrast: the black top-hat (closing minus image)
        size = max(3, int(film_size) | 1)
        # on 16-bit levels (half the memory traffic of float32, far finer than the noise)
        step = max(hi, 1e-6) / 60000.0
        hat = black_tophat(_quantize(g, np.float32(1.0 / step)), size)
        hv = (hat[mask] if roi is not None else hat.ravel())[:: max(1, mask.size // 200000)]
        hv = hv.astype(np.float32) * np.float32(step)
        # films stand out of the interior noise: a robust noise threshold, or Otsu if lower
        med = float(np.median(hv))
        noise = max(1.4826 * float(np.median(np.abs(hv - med))), 0.5 * step)
        th = float(threshold_otsu(hv)) if np.ptp(hv) > 0 else np.inf
        th = min(th, med + 6.0 * noise) if noise > 0 else th
    else:
        th, hat, step = np.inf, np.zeros((1, 1), np.uint16), 1.0
    interior = _interior(g, np.float32(t), hat, np.float32(th), np.float32(step), mask)
    markers, n = ndimage.label(interior, structure=_CROSS)
    if n:
        sizes = np.bincount(markers.ravel(), minlength=n + 1)
        big = sizes[1:][sizes[1:] >= min_area]
        floor = max(min_area, min_area_fraction * float(np.median(big))) if big.size else min_area
        keep = sizes >= floor
        keep[0] = False
        remap = np.zeros(n + 1, dtype=np.int32)
        remap[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
        n = int(keep.sum())
        marker_px = _remap(markers, remap, n)
    if n == 0:
        raise SegmentationError(f"no bubble found (no bright region of at least {min_area:g} px inside films)")
    levels = np.clip((hi - g) * np.float32(255.0 / max(hi - lo, 1e-12)), 0, 255).astype(np.uint8)
    labels = markers  # flooded in place
    if roi is not None:
        labels[~mask] = OUTSIDE
    flood_watershed(levels, labels, 256)
    area, sx, sy = _region_sums(labels, n)
    with np.errstate(invalid="ignore", divide="ignore"):
        cx = sx / area
        cy = sy / area
        fill = marker_px / area
    border = np.zeros(n + 1, dtype=bool)
    for strip in (labels[:3], labels[-3:], labels[:, :3], labels[:, -3:]):
        border[np.unique(strip[strip > 0])] = True
    if roi is not None:
        near = ndimage.binary_dilation(~mask, structure=_SQUARE, iterations=2)
        border[np.unique(labels[near & (labels > 0)])] = True
    med = float(np.median(area[1:][~border[1:]])) if (~border[1:]).any() else float(np.median(area[1:]))
    oversize = area > max_area_factor * med
    oversize[0] = False
    stats = {
        "threshold": t,
        "tophat_threshold": th,
        "films": pol,
        "roi": tuple(int(v) for v in roi) if isinstance(roi, tuple) else None,
        "n_labels": n,
        "n_border": int(border[1:].sum()),
        "n_oversize": int(oversize.sum()),
        "median_area": med,
    }
    return Segmentation(labels, pol, area, np.column_stack([cx, cy]), border, oversize, fill, stats)


def check_film_network(seg: Segmentation, *, min_fill: float = 0.45, min_bubbles: int = 3) -> None:
    """Raise :class:`NoFilmNetworkError` unless the bubbles are packed against each other by thin films.

    In a foam each watershed cell is mostly bubble interior with thin films around it
    (median ``fill`` well above one half, dry foams 0.7-0.95); bubbles dispersed in liquid
    leave most of each cell to the liquid, and a dark field gives no bubbles at all.
    """
    ok = seg.bubbles
    if ok.size < min_bubbles:
        raise NoFilmNetworkError(
            f"no connected film network: only {ok.size} whole bubble(s) found "
            f"({seg.n_labels} regions, {seg.stats['n_border']} cut by the border, {seg.stats['n_oversize']} oversize)"
        )
    med_fill = float(np.median(seg.fill[ok]))
    seg.stats["median_fill"] = med_fill
    if med_fill < min_fill:
        raise NoFilmNetworkError(
            f"no connected film network: bubbles fill a median {100 * med_fill:.0f}% of their cells "
            f"(a foam fills over {100 * min_fill:.0f}%): they are separated by liquid, not by thin films"
        )
