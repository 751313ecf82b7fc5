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

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numba import njit
from scipy import ndimage
from skimage.draw import polygon as draw_polygon

from analysis.reconstruction.components import image_moments
from analysis.reconstruction.frames import detect_polarity, to_grey
from analysis.reconstruction.gas import MAX_NO_GAS_SHARE, MIN_GAS_LEVEL, gas_levels
from analysis.reconstruction.imfilters import black_tophat, correct_background, gaussian, square_max, square_min
from analysis.reconstruction.markers import MAX_AREA_FLOOR, MIN_SLIVER_SHARE, keep_labels, select_markers, sliver_cells
from analysis.reconstruction.pools import MAX_POOLS, liquid_pools
from analysis.reconstruction.roi import detect_roi
from analysis.reconstruction.scale import ScaleError, block_mean, estimate_scale
from analysis.reconstruction.thresholds import block_reduce, interior_masks, noise_grid, tophat_threshold
from analysis.reconstruction.watershed import flood_watershed

OUTSIDE = -1
LINE = 0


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
        Fraction of each region brighter than half the local film depth (the rest is film or liquid).
    no_gas : (n + 1,) bool
        Region whose brightest point stays under :data:`~analysis.reconstruction.gas.MIN_GAS_LEVEL`
        of the way from the films' level to the whole cells' median brightest level: no gas behind
        it (a liquid pool between separated bubbles, a textured band), so no bubble
        (:func:`~analysis.reconstruction.gas.gas_levels`). Default: no region flagged.
    pool : (n + 1,) bool
        Region of the frame's liquid pool: its cells without gas and the cells on its rim that run
        into the liquid (:func:`~analysis.reconstruction.pools.liquid_pools`, set by
        :func:`check_film_network`). Default: no region flagged.
    liquid : (n + 1,) float
        Fraction of each region darker than half the local film depth and farther than
        :func:`off_film_distance` from every watershed line: liquid that no thin film explains
        (Plateau borders, liquid between separated bubbles).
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
    liquid: np.ndarray = field(default_factory=lambda: np.zeros(1))
    stats: dict[str, Any] = field(default_factory=dict)
    no_gas: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    pool: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def __post_init__(self) -> None:
        if self.no_gas.size == 0:  # no gas levels read (a segmentation made elsewhere): every region may hold gas
            self.no_gas = np.zeros(self.border.shape, dtype=bool)
        if self.pool.size == 0:
            self.pool = np.zeros(self.border.shape, dtype=bool)

    @property
    def n_labels(self) -> int:
        """Number of labelled regions (bubbles, border bubbles and oversize regions)."""
        return int(self.area.shape[0] - 1)

    @property
    def bubbles(self) -> np.ndarray:
        """Labels of the whole bubbles: neither cut by the border, nor oversize, nor without gas, nor in a pool."""
        ok = ~(self.border | self.oversize | self.no_gas | self.pool)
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


@njit(cache=True)
def _quantize(g, origin, scale, top, out):  # pragma: no cover - numba
    """``(g - origin) * scale`` clipped to ``0..top`` (float32), truncated into the integer array ``out``."""
    zero = np.float32(0.0)
    for r in range(g.shape[0]):
        for c in range(g.shape[1]):
            out[r, c] = min(max((g[r, c] - origin) * scale, zero), top)
    return out


def _level_range(g: np.ndarray, mask: np.ndarray) -> tuple[float, float]:
    """The 0.1 and 99.9 percentiles of ``g`` inside ``mask`` (on at most ~500000 of its pixels)."""
    vals = (g.ravel() if mask.all() else g[mask])[:: max(1, mask.size // 500000)]
    lo, hi = (float(v) for v in np.percentile(vals, [0.1, 99.9]))
    return lo, hi


def _levels(g: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Flooding levels of ``g`` (films dark) as uint8, films high: ``hi`` -> 0, ``lo`` -> 255."""
    return _quantize(
        g, np.float32(hi), np.float32(-255.0 / max(hi - lo, 1e-12)), np.float32(255.0), np.empty(g.shape, np.uint8)
    )


def working_factor(bubble_diameter: float) -> int:
    """Block size of the working image: bubbles larger than 48 px are segmented at about 32 px per diameter."""
    return 1 if bubble_diameter <= 48.0 else max(1, int(round(bubble_diameter / 32.0)))


def full_levels(
    g_full: np.ndarray, film_width: float, background: float | None, mask: np.ndarray, smooth: bool = True
) -> np.ndarray:
    """Flooding levels at full resolution (uint8, films high): the input (films dark) smoothed over a
    quarter of a film width (at least 1 px; not when ``smooth`` is False), background-corrected over
    ``background`` px (None: not), stretched between its 0.1 and 99.9 percentiles inside ``mask``.

    The watershed lines then run along the films' centre lines as the input shows them. Levels
    interpolated from the working image (blocks of ``f`` px, smoothed over a working pixel) put them
    where the blurred working image has its ridges instead, off the films by up to a few px near the
    vertices. Measured on the relaxed 120-bubble foam of ``tests/data/relaxed_foams`` rendered at 50,
    100, 150 and 250 px per bubble (``f`` = 2, 3, 5, 9; films 1-6 px): median error of the three-fold
    vertices 0.40, 0.55-0.59, 1.30, 2.86-2.99 px before, 0.23, 0.17-0.22, 0.15, 0.10-0.11 px with these
    levels; median arc-height error 0.16, 0.31-0.35, 0.69, 1.28 px before, 0.13, 0.10, 0.09, 0.06 px
    after; the outer films read as one arc again (at 250 px 134-151 two-fold corners before, 4-15 after).
    Cost: one separable Gaussian and one background division over the frame's pixels.
    """
    g = gaussian(g_full, max(1.0, 0.25 * film_width)) if smooth else g_full
    if background:
        g = correct_background(g, background)
    return _levels(g, *_level_range(g, mask))


def _upsample_markers(markers: np.ndarray, f: int, shape: tuple[int, int]) -> np.ndarray:
    """Markers of the working image repeated onto the full ``shape``; the ragged edge is left to flood (0)."""
    out = np.zeros(shape, dtype=np.int32)
    r, c = markers.shape
    out[: r * f, : c * f] = np.repeat(np.repeat(markers, f, axis=0), f, axis=1)
    return out


def _border(labels: np.ndarray, mask: np.ndarray, has_roi: bool, n: int) -> np.ndarray:
    """Labels 0..n within 3 px of the image border, or (``has_roi``) within 2 px of the outside of ``mask``."""
    border = np.zeros(n + 1, dtype=bool)
    for strip in (labels[:3], labels[-3:], labels[:, :3], labels[:, -3:]):
        border[np.unique(strip[strip > 0])] = True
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


def _auto(value: Any, derived: float, per: float) -> float | None:
    """``derived`` (working px) for "auto", None for None, else the given value in full-resolution px / ``per``."""
    if isinstance(value, str):
        if value != "auto":
            raise SegmentationError(f"expected a number, None or 'auto', got {value!r}")
        return derived
    return None if value is None else float(value) / per


def segment(
    image: np.ndarray,
    *,
    roi: Any = None,
    films: str = "auto",
    background: float | str | None = "auto",
    smooth: float = 1.0,
    film_size: float | str | None = "auto",
    min_area: float | str = "auto",
    min_area_fraction: float = 0.01,
    max_area_factor: float = 100.0,
    bubble_diameter: float | None = None,
    film_width: float | None = None,
) -> Segmentation:
    """Segment one photograph into bubbles separated by a one-pixel watershed skeleton.

    The pixel scale is read from the image (:func:`analysis.reconstruction.scale.estimate_scale`)
    unless ``bubble_diameter`` and ``film_width`` are given; every "auto" parameter follows from it,
    so the result does not depend on the magnification. Frames with bubbles over 48 px are
    segmented on an image reduced by :func:`working_factor` (markers), and flooded at full
    resolution from there on levels made from the input itself (:func:`full_levels`), so the
    labels and skeleton have the input's size and follow its films;
    bubbles under 20 px get their markers on an image interpolated to twice the size.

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
    background : float, "auto" or None
        Scale (px) of the background correction; "auto" is 2.4 bubble diameters; None skips it.
    smooth : float
        Gaussian smoothing (px of the working image) before thresholding and flooding; 0 for binary skeletons.
        A reduced working image is flooded at full resolution on :func:`full_levels` (smoothed over a
        quarter of a film width, none for 0).
    film_size : float, "auto" or None
        Widest film (px) picked up by a black top-hat, so that faint thin films count as film
        whatever their contrast; "auto" is a third of a bubble diameter (at least twice the film
        width plus one); None turns the top-hat off.
    min_area, min_area_fraction : float
        Bubble interiors smaller than ``min_area`` (px^2; "auto" is 1/60 of a bubble diameter
        squared, at most :data:`~analysis.reconstruction.markers.MAX_AREA_FLOOR` px^2 of the
        working image) or than ``min_area_fraction`` of the median interior are noise (specks) and
        get no bubble of their own. Neither do small, elongated, thin markers (slivers between two
        images of one film) in a frame where they are at least
        :data:`~analysis.reconstruction.markers.MIN_SLIVER_SHARE` of the markers
        (``stats["sliver_share"]``), nor there (or where that share of the cells are) cells that are slivers
        or fragments (:func:`~analysis.reconstruction.markers.sliver_cells`, flooded again; ``stats["n_slivers"]``
        counts both); elsewhere they are squeezed small
        bubbles and are kept, and the bright ridges between two films that the top-hat took for
        film are interior too (``stats["n_ridge_px"]``, :func:`~analysis.reconstruction.markers.select_markers`).
    max_area_factor : float
        Regions larger than this times the median bubble area are flagged ``oversize`` (liquid, the
        space around a cluster); bubbles ten times the median are kept.
    bubble_diameter, film_width : float, optional
        The scale (px), overriding the estimate from the image.

    Raises
    ------
    SegmentationError
        For a uniform or empty image, an empty region of interest, or no bubble found.
    """
    t_in = time.process_time()
    grey = to_grey(image, dtype=np.float32)  # a new array, inverted in place for bright films
    grey_shape = grey.shape
    if grey.ndim != 2 or min(grey.shape) < 8:
        raise SegmentationError(f"image of shape {grey.shape} is too small to hold a foam")
    auto_roi = isinstance(roi, str)
    if auto_roi:
        if roi != "auto":
            raise SegmentationError(f"region of interest must be a rectangle, polygon, mask or 'auto', not {roi!r}")
        roi = None
    mask = roi_mask(roi, grey.shape)
    if not mask.any():
        raise SegmentationError("the region of interest is empty")
    inside = grey[mask] if roi is not None else grey
    span = float(np.ptp(inside))
    if span < 1e-3:
        raise SegmentationError(f"the image is uniform (grey levels span {span:.2g}): no films to segment")
    if films == "auto":
        rr, cc = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        pol = detect_polarity(grey[rr[0] : rr[-1] + 1, cc[0] : cc[-1] + 1])  # 2D: illumination divided out
    else:
        pol = films
    if pol not in ("dark", "bright"):
        raise SegmentationError(f"films must be 'auto', 'dark' or 'bright', not {films!r}")
    g_full = grey if pol == "dark" else np.subtract(np.float32(1.0), grey, out=grey)
    del grey, inside
    t0 = time.process_time()
    try:
        sc = estimate_scale(g_full, bubble_diameter=bubble_diameter, film_width=film_width, mask=mask)
    except ScaleError as exc:
        raise SegmentationError(str(exc)) from None
    t1 = time.process_time()
    f = working_factor(sc.bubble_diameter)
    up = 2 if sc.bubble_diameter < 20.0 else 1  # small bubbles: markers found on a doubled image
    px = f / up  # full-resolution px per working px
    corrected = None  # the background-corrected frame, when the region and the segmentation both use it
    if auto_roi:
        # walls and dark bands out, at this frame's scale (the polarity is that of the whole frame)
        d = sc.bubble_diameter
        if px == 1 and isinstance(background, str) and background == "auto":
            corrected = correct_background(g_full, 2.4 * d)
        # the strip left outside a wall's edge must hold a marker of its own
        m = max(3, int(round(0.35 * d)))
        roi = detect_roi(
            g_full, films="dark", margin=m, background=2.4 * d, min_run=max(4, int(0.15 * d)), wall=int(d),
            corrected=corrected,
        )  # fmt: skip
        if roi == (0, 0, g_full.shape[1], g_full.shape[0]):
            roi = None
        mask = roi_mask(roi, g_full.shape)
    t2 = time.process_time()
    d_w, w_w = sc.bubble_diameter / px, max(1.0, sc.film_width / px)
    if up > 1:
        g = ndimage.zoom(g_full, up, order=1, mode="nearest", grid_mode=True)
        mask_w = np.repeat(np.repeat(mask, up, axis=0), up, axis=1)
    else:
        g = block_mean(g_full, f)
        mask_w = mask if f == 1 else block_reduce(mask, f, "min")[: g.shape[0], : g.shape[1]]
    if min(g.shape) < 8:
        raise SegmentationError(
            f"a {grey_shape[1]}x{grey_shape[0]} px image is too small for {sc.bubble_diameter:g} px bubbles"
        )
    bg = _auto(background, 2.4 * d_w, px)
    if bg:
        g = corrected if corrected is not None else correct_background(g, bg)
    del corrected
    gs = gaussian(g, smooth) if smooth > 0 else None
    sig, nb = noise_grid(g, d_w, smooth, gs)
    if gs is not None:
        g = gs
    del gs
    lo, hi = _level_range(g, mask_w)
    sig = np.maximum(sig, np.float32(1e-4 * max(hi, 1e-6)))
    fs = _auto(film_size, max(d_w / 3.0, 2.0 * w_w + 1.0), px)
    hat, step, th = None, 1.0, np.inf
    if fs:
        # thin dark lines of any contrast: the black top-hat (closing minus image),
        # on 16-bit levels (half the memory traffic of float32, far finer than the noise)
        step = max(hi, 1e-6) / 60000.0
        q16 = _quantize(g, np.float32(0.0), np.float32(1.0 / step), np.float32(65535.0), np.empty(g.shape, np.uint16))
        hat = black_tophat(q16, max(3, int(fs) | 1))
        del q16
        th = float(np.median(tophat_threshold(sig)))
    # interiors; the films' share at half their local depth tells thin films (a foam) from liquid between bubbles
    interior, half, ridge = interior_masks(g, mask_w, d_w, (sig, nb), hat, step, int(np.ceil(w_w)) + 1)
    del hat
    # the area floor: 1/60 of a bubble diameter squared, but never above MAX_AREA_FLOOR input pixels' worth
    floor = _auto(min_area, min(d_w * d_w / 60.0, MAX_AREA_FLOOR * max(1.0, 1.0 / px) ** 2), px * px) or 0.0
    markers, n, picked = select_markers(
        interior, ridge, d_w, px, floor, auto_floor=isinstance(min_area, str), min_area_fraction=min_area_fraction
    )
    del ridge
    floor = picked["floor"]
    if n == 0:
        raise SegmentationError(f"no bubble found (no bright region of at least {floor * px * px:g} px inside films)")
    # flooding levels, films high: from the input itself at full resolution where the working image is reduced
    if f > 1:
        levels = full_levels(g_full, sc.film_width, bg * px if bg else None, mask, smooth > 0)
    else:
        levels = _levels(g, lo, hi)
    if up > 1:
        levels = block_mean(levels, up).astype(np.uint8)
        markers = np.ascontiguousarray(markers[::up, ::up])
        half = half[::up, ::up]
        present = np.zeros(n + 1, dtype=bool)
        present[markers.ravel()] = True
        n = keep_labels(markers, present)
    if f > 1:
        markers = _upsample_markers(markers, f, g_full.shape)
        half = _upsample_markers(half.astype(np.int32), f, g_full.shape) > 0
    del g_full
    labels = markers.copy()  # flooded in place
    for attempt in range(2):
        if roi is not None:
            labels[~mask] = OUTSIDE
        flood_watershed(levels, labels, 256)
        mom, origin = image_moments(labels, n)
        border = _border(labels, mask, roi is not None, n)
        # doubled films (by the markers, or by the cells where the gaps top-hat as ridges): the slivers' and
        # fragments' markers go and the films' bubbles flood their cells
        thin = sliver_cells(mom, sc.bubble_diameter, border)
        doubled = picked["doubled"] or thin.sum() >= MIN_SLIVER_SHARE * (~border[1:]).sum()
        if attempt or not doubled or not thin.any():
            break
        picked["n_slivers"] += int(thin.sum())
        n = keep_labels(markers, ~thin)
        labels = markers
    area, sx, sy = mom[0], mom[1] + mom[0] * origin[0], mom[2] + mom[0] * origin[1]
    # the dark pixels farther than half a film width (+1 px) from every watershed line: liquid, not film
    k = off_film_distance(sc.film_width, px)
    half_px, off_px = _count_where(labels, half, square_max(_lines(labels), 2 * k + 1), n)
    del half
    with np.errstate(invalid="ignore", divide="ignore"):
        cx, cy, fill, liquid = sx / area, sy / area, half_px / area, off_px / area
    med = float(np.median(area[1:][~border[1:]])) if (~border[1:]).any() else float(np.median(area[1:]))
    oversize = area > max_area_factor * med
    oversize[0] = False
    no_gas, gas = gas_levels(g, labels, f, up, ~(border | oversize), float(np.median(sig)))
    del g
    stats = {
        "bubble_diameter": sc.bubble_diameter,
        "film_width": sc.film_width,
        "scale_source": sc.source,
        "working_factor": px,
        "noise": float(np.median(sig)),
        "tophat_threshold": th,
        "films": pol,
        "roi": tuple(int(v) for v in roi) if isinstance(roi, tuple) else None,
        "n_labels": n,
        "n_border": int(border[1:].sum()),
        "n_oversize": int(oversize.sum()),
        "n_no_gas": int(no_gas.sum()),
        "gas_level_q05": gas,
        "median_area": med,
        "off_film_distance": k,
        "n_slivers": picked["n_slivers"],
        "sliver_share": picked["sliver_share"],
        "n_ridge_px": picked["n_ridge_px"],
        # CPU s of this process (one core): the scale estimate, the foam region, the rest
        "cpu_s": {"scale": t1 - t0, "region": t2 - t1, "segment": time.process_time() - t2 + t0 - t_in},
    }
    return Segmentation(labels, pol, area, np.column_stack([cx, cy]), border, oversize, fill, liquid, stats, no_gas)


#: Largest share of the whole bubbles' cells that may be liquid off the films
#: (:attr:`Segmentation.liquid`, summed over the cells) in a foam of thin films. Measured: the
#: development foam's nine frames 0.0057-0.0063 (its wet bottom row of bubbles; the foam between
#: the walls above it 0.0013), that foam at x0.5, x0.6, x2, x4, cropped and inverted at most 0.0063,
#: the epithelium skeletons at most 0.0039, photographs rendered from relaxed dry foams (films of
#: 1-6 px, x0.5 to x4, crops, inverted, rotated; bidisperse ones at 68 and 136 px per bubble) at most
#: 0.0064; the sparkling-wine frames 041, 060, 077 give 0.0178, 0.0135, 0.0181 (060 at x0.25 0.0268).
#: The limit is 1.4x the wettest dry figure and 1/1.5 of the driest wine frame. Not caught: the wine
#: frame 060's top-left quarter (0.0047); the centre half of frame 041 (0.0064) is caught by
#: :data:`MAX_FILM_FRACTION`.
MAX_OFF_FILM_LIQUID = 0.009

#: Largest ratio of the estimated film width to the estimated bubble diameter in a foam of thin films.
#: Films a quarter of a bubble wide hold about half the frame: liquid, not films. Measured: the
#: development foam (x0.5 to x4, crops, inverted) 0.040-0.105, the epithelium 0.013, photographs
#: rendered from relaxed dry foams 0.014-0.150 (6 px films on 34 px bubbles); the sparkling-wine
#: frame 041's centre half 0.38 and top-left quarter 0.41 (segmented with the wrong polarity: tiles of
#: the liquid's texture), the other wine frames and variants 0.06-0.16.
MAX_FILM_FRACTION = 0.25


def check_film_network(
    seg: Segmentation,
    *,
    max_liquid: float = MAX_OFF_FILM_LIQUID,
    min_bubbles: int = 3,
    source: str | None = None,
) -> None:
    """Raise :class:`NoFilmNetworkError` unless the bubbles are packed against each other by thin films.

    In a foam of thin films every dark pixel of a cell lies within half a film width of the
    watershed line that runs along the film (:func:`off_film_distance`); in a wet foam or a
    bubbly liquid the liquid collects in Plateau borders and gaps between separated bubbles,
    away from any line. The share of the whole bubbles' cells that is such liquid
    (``stats["off_film_liquid"]``) must stay under ``max_liquid`` (:data:`MAX_OFF_FILM_LIQUID`,
    whose docstring gives the measured margins). The median share of a cell brighter than half
    the film depth (``stats["median_fill"]``) is recorded but not used: a dry foam with 6 px films
    on 34 px bubbles fills 0.69 of its cells, as much as a wine frame. Films wider than
    :data:`MAX_FILM_FRACTION` of the bubble diameter (both as estimated) are refused too, and so are
    frames where more than :data:`~analysis.reconstruction.gas.MAX_NO_GAS_SHARE` of the whole cells
    hold no gas outside the frame's one connected liquid pool (``stats["no_gas_share"]``,
    :func:`~analysis.reconstruction.gas.gas_levels`: liquid spread between round bubbles cut into
    cells). The pool (:func:`~analysis.reconstruction.pools.liquid_pools`: its cells without gas and
    the rim cells that run into it) is flagged ``seg.pool`` and left out of the whole bubbles and of
    the liquid share: a dry foam beside a puddle is reconstructed. Wet foams are refused, not
    reconstructed: a mesh of thin films would misplace their vertices by the Plateau borders' size.

    Parameters
    ----------
    seg : Segmentation
        The frame's segmentation.
    max_liquid : float
        Largest share of liquid off the films (0..1).
    min_bubbles : int
        Fewest whole bubbles.
    source : str, optional
        The frame's name (a file), put at the head of the message.

    Raises
    ------
    NoFilmNetworkError
        Naming ``source``, the measured share and the limit.
    """
    head = f"{source}: " if source else ""
    whole = ~(seg.border | seg.oversize)
    whole[0] = False
    seg.pool, pools = liquid_pools(
        seg.labels, seg.no_gas, seg.liquid, seg.area, whole, max_liquid=max_liquid, max_no_gas=MAX_NO_GAS_SHARE
    )
    seg.stats.update(pools)
    ok = seg.bubbles
    if ok.size < min_bubbles:
        raise NoFilmNetworkError(
            f"{head}no connected film network: only {ok.size} whole bubble(s) found "
            f"({seg.n_labels} regions, {seg.stats['n_border']} cut by the border, {seg.stats['n_oversize']} oversize)"
        )
    seg.stats["median_fill"] = float(np.median(seg.fill[ok]))
    d, w = float(seg.stats.get("bubble_diameter", np.inf)), float(seg.stats.get("film_width", 0.0))
    if w > MAX_FILM_FRACTION * d:
        raise NoFilmNetworkError(
            f"{head}no connected film network: the films are {w:.3g} px wide on {d:.3g} px bubbles, more than "
            f"{MAX_FILM_FRACTION:g} of a bubble diameter: liquid between bubbles, not thin films"
        )
    off = pools["off_film_liquid"]
    if off > max_liquid:
        k = seg.stats.get("off_film_distance", "?")
        raise NoFilmNetworkError(
            f"{head}no connected film network: {100 * off:.2f}% of the bubbles' cells is liquid farther than "
            f"{k} px from every film (a foam of thin films has at most {100 * max_liquid:.2f}%): the bubbles are "
            "separated by liquid, not by thin films"
        )
    share = pools["no_gas_share"]
    if share > MAX_NO_GAS_SHARE:
        raise NoFilmNetworkError(
            f"{head}no connected film network: {100 * share:.1f}% of the whole cells hold no gas (their brightest "
            f"point under {MIN_GAS_LEVEL:g} of the way from the films' level to the cells'; a foam of thin films has "
            f"at most {100 * MAX_NO_GAS_SHARE:g}%, and no {MAX_POOLS} connected pools hold the rest): liquid "
            "spread between bubbles, not thin films"
        )
