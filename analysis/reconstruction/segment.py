"""Watershed segmentation of a foam photograph into bubbles and a one-pixel film skeleton.

The paper's SI "Cellular Segmentation": background correction, then Meyer's
flooding (:func:`skimage.segmentation.watershed` with ``watershed_line=True``)
from markers in the bubble interiors, on the film intensity. The result is a
label image whose 0 pixels form a one-pixel-wide skeleton; -1 marks pixels
outside the region of interest. Bubbles cut by the image border or the region
of interest are flagged (``border``), regions far larger than the typical
bubble (liquid, the space around a cluster) are flagged (``oversize``), cells without
gas (``no_gas``) and the frame's liquid pool, if it has one (``pool``,
:func:`analysis.reconstruction.pools.liquid_pools`); none is dropped from the labels, so
their films with the foam remain. A thick wall's dark band is flooded from a marker of its own
(:func:`analysis.reconstruction.wallbands.mark_wall_bands`, the last labels,
``stats["n_wall_bands"]``) and flagged with the border: it bounds the foam.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from scipy import ndimage

from analysis.reconstruction.cells import _border, _count_where, _lines, edge_strip
from analysis.reconstruction.cells import off_film_distance as off_film_distance
from analysis.reconstruction.components import image_moments
from analysis.reconstruction.film_network import MAX_FILM_FRACTION as MAX_FILM_FRACTION
from analysis.reconstruction.film_network import MAX_OFF_FILM_LIQUID as MAX_OFF_FILM_LIQUID
from analysis.reconstruction.film_network import check_film_network as check_film_network
from analysis.reconstruction.frames import detect_polarity, to_grey
from analysis.reconstruction.gas import MAX_NO_GAS_SHARE, gas_levels
from analysis.reconstruction.imfilters import black_tophat, correct_background, gaussian, square_max
from analysis.reconstruction.levels import _level_range, _levels, _quantize, _upsample_markers
from analysis.reconstruction.levels import full_levels as full_levels
from analysis.reconstruction.levels import working_factor as working_factor
from analysis.reconstruction.markers import (
    MAX_AREA_FLOOR,
    MAX_ELONGATION,
    MIN_SLIVER_SHARE,
    SLIVER_FLOODS,
    faint_cells,
    keep_flagged,
    ridge_fragments,
    select_markers,
    shape_moments,
    sliver_cells,
)
from analysis.reconstruction.pools import liquid_pools
from analysis.reconstruction.roi import detect_roi
from analysis.reconstruction.roi import roi_mask as roi_mask
from analysis.reconstruction.scale import ScaleError, block_mean, estimate_scale
from analysis.reconstruction.segmentation import LINE as LINE
from analysis.reconstruction.segmentation import OUTSIDE, Segmentation, SegmentationError
from analysis.reconstruction.segmentation import NoFilmNetworkError as NoFilmNetworkError
from analysis.reconstruction.strips import beside_a_wall
from analysis.reconstruction.thresholds import block_reduce, interior_masks, noise_grid, tophat_threshold
from analysis.reconstruction.waists import split_waists
from analysis.reconstruction.wallbands import dark_mask, mark_wall_bands
from analysis.reconstruction.watershed import flood_into
from analysis.reconstruction.watershed import flood_watershed as flood_watershed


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
    film_fwhm: float | None = None,
) -> Segmentation:
    """Segment one photograph into bubbles separated by a one-pixel watershed skeleton.

    The pixel scale is read from the image (:func:`analysis.reconstruction.scale.estimate_scale`)
    unless ``bubble_diameter`` and ``film_width`` are given; every "auto" parameter follows from it,
    so the result does not depend on the magnification. Frames with bubbles over 48 px are
    segmented on an image reduced by :func:`~analysis.reconstruction.levels.working_factor`
    (markers), and flooded at full resolution from there on levels made from the input itself
    (:func:`~analysis.reconstruction.levels.full_levels`), so the labels and skeleton have the
    input's size and follow its films;
    bubbles under 20 px get their markers on an image interpolated to twice the size.

    Parameters
    ----------
    image : array
        Grey or RGB image (any numeric type).
    roi : optional
        Region of interest, see :func:`~analysis.reconstruction.roi.roi_mask`; pixels outside it are
        label -1. ``"auto"`` finds the rectangle between cell walls and above dark bands
        (:func:`analysis.reconstruction.roi.detect_roi`); ``stats["roi"]`` records the rectangle used.
    films : {"auto", "dark", "bright"}
        Film polarity; ``"auto"`` uses :func:`~analysis.reconstruction.frames.detect_polarity`.
    background : float, "auto" or None
        Scale (px) of the background correction; "auto" is 2.4 bubble diameters; None skips it.
    smooth : float
        Gaussian smoothing (px of the working image) before thresholding and flooding; 0 for binary skeletons.
        A reduced working image is flooded at full resolution on
        :func:`~analysis.reconstruction.levels.full_levels` (smoothed over a quarter of a film width,
        none for 0).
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
        counts both; where the markers showed no doubled films, cells beside a long straight line, the strips a
        wall cuts off, are neither counted nor dropped: :mod:`~analysis.reconstruction.strips`); elsewhere they are
        squeezed small bubbles and are kept, and the bright ridges between two films that the top-hat took for
        film are interior too (``stats["n_ridge_px"]``, :func:`~analysis.reconstruction.markers.select_markers`).
    max_area_factor : float
        Regions larger than this times the median bubble area are flagged ``oversize`` (liquid, the
        space around a cluster); bubbles ten times the median are kept.
    bubble_diameter, film_width : float, optional
        The scale (px), overriding the estimate from the image.
    film_fwhm : float, optional
        The films' width reported (px, ``stats["film_fwhm"]``) where it is known (a sequence's first frame's,
        :func:`analysis.reconstruction.track.sequence_options`): used as is, not measured.

    Returns
    -------
    Segmentation
        Its ``stats`` hold the thresholds and counts, the liquid pool's figures and the shares of the
        cells left out of it (``off_film_liquid``, ``no_gas_share``, ``n_pool``, ``pool_px``, ``pool_box``,
        the pool found against :data:`~analysis.reconstruction.film_network.MAX_OFF_FILM_LIQUID`), the
        whole bubbles' median share brighter than half the film depth (``median_fill``; NaN without
        one) and ``cpu_s``.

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
        sc = estimate_scale(
            g_full, bubble_diameter=bubble_diameter, film_width=film_width, mask=mask, film_fwhm=film_fwhm
        )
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
        # the strip left outside a wall's edge must hold a marker of its own; dark runs up to a bubble diameter
        # are walls' edges, and up to two with something beyond them thick walls (the bubbles along them stay
        # whole: the segmentation finds the wall's band), wider ones or along the frame's edge bands
        m = max(3, int(round(0.35 * d)))
        roi = detect_roi(
            g_full, films="dark", margin=m, background=2.4 * d, min_run=max(4, int(0.15 * d)), wall=int(d),
            inner_wall=int(2 * d),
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
    markers, n, picked, candidate = select_markers(
        interior, ridge, d_w, px, floor, auto_floor=isinstance(min_area, str), min_area_fraction=min_area_fraction,
        image=g, film_width=w_w, inside=mask_w,
    )  # fmt: skip
    del ridge
    floor = picked["floor"]
    if n == 0:
        raise SegmentationError(f"no bubble found (no bright region of at least {floor * px * px:g} px inside films)")
    # two bubbles' interiors joined through a gap in the faint film between them: a marker each
    n_cut = n
    n, _ = split_waists(markers, n)
    if n > n_cut:
        candidate = np.concatenate([candidate, np.zeros(n - n_cut, dtype=bool)])
    n_cut = n - n_cut
    # thick walls: a marker of their own, so the bubbles along them end at the band's edge
    k_w = int(np.ceil(off_film_distance(sc.film_width, px) / px))
    n_walls, _ = mark_wall_bands(markers, dark_mask(g, half, mask_w), d_w, k_w, n, None if roi is None else mask_w)
    if n_walls:
        n += n_walls
        candidate = np.concatenate([candidate, np.zeros(max(0, n + 1 - candidate.size), dtype=bool)])
        kept = np.bincount(markers[markers > 0], minlength=n + 1) > 0  # the markers a band took are gone
        kept[n + 1 - n_walls :] = True
        if not kept[1:].all():
            n, candidate = keep_flagged(markers, kept, candidate[: n + 1])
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
        n_walls = int(present[n + 1 - n_walls :].sum()) if n_walls else 0  # still the last labels
        n, candidate = keep_flagged(markers, present, candidate)
    if f > 1:
        markers = _upsample_markers(markers, f, g_full.shape)
        half = _upsample_markers(half, f, g_full.shape)
    del g_full
    if roi is not None:
        markers[~mask] = OUTSIDE
    labels = np.empty_like(markers)  # the markers stay as they are, for a second flood without a copy
    doubled, n_slivers = picked["doubled"], 0
    # single films: the candidates are the new ridge markers, whose cells go where they are fragments (one flood
    # more where some do)
    rescued = np.zeros(n + 1, dtype=bool) if doubled else candidate
    candidate = candidate if doubled else np.zeros(n + 1, dtype=bool)
    extra = 0
    for attempt in range(SLIVER_FLOODS + 1):
        flood_into(levels, markers, 256, labels)
        mom, origin = image_moments(labels, n)
        border = _border(labels, mask, roi is not None, n, edge_strip(sc.bubble_diameter))
        border[n + 1 - n_walls :] = True  # a wall band bounds the foam
        if attempt == 0 and rescued.any():
            frag = ridge_fragments(labels, levels, mom[0], rescued)
            frag[n + 1 - n_walls :] = False
            if frag.any():
                n, candidate = keep_flagged(markers, ~frag, candidate)
                extra = 1
                continue
        if attempt == SLIVER_FLOODS - 1 + extra:
            break
        # doubled films (by the markers, or by the cells where the gaps top-hat as ridges): the slivers' and
        # fragments' markers go and the films' bubbles flood their cells
        thin, maybe = sliver_cells(mom, sc.bubble_diameter, border, candidate)
        least = MIN_SLIVER_SHARE * (~border[1:]).sum()  # so many gaps where the markers did not show them
        if not (doubled or (thin | maybe).sum() >= least) or not (thin | maybe).any():
            break
        if maybe.any():  # the candidates that the second image parts from the bubble they lie in
            thin |= maybe & faint_cells(labels, levels, mom[0])
        if not picked["doubled"] and thin.any():
            # where the markers showed no gaps, the strips a wall's thin line cuts off the cells beyond it are
            # none either: they stay, and the line with them (flooded across it, the wall's line is broken); not
            # the triangles between a wall and its second image where a film meets it (not elongated)
            ids = np.flatnonzero(thin & (shape_moments(mom)[1] > MAX_ELONGATION))
            wall = beside_a_wall(levels, labels, ids, (mom, origin), sc.bubble_diameter, sc.film_width, films="bright")
            thin[ids[wall]] = False
        doubled = doubled or thin.sum() >= least
        if not doubled or not thin.any():
            break
        thin[n + 1 - n_walls :] = False  # (the wall bands stay the last labels)
        n_slivers += int(thin.sum())
        n, candidate = keep_flagged(markers, ~thin, candidate)
    del markers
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
    no_gas, gas = gas_levels(g, labels, f, up, ~(border | oversize), float(np.median(sig)), sc.film_width)
    del g
    # the frame's liquid pool, if one connected body of liquid cells makes the rest a dry foam
    whole = ~(border | oversize)
    whole[0] = False
    pool, pools = liquid_pools(
        labels, no_gas, liquid, area, whole, max_liquid=MAX_OFF_FILM_LIQUID, max_no_gas=MAX_NO_GAS_SHARE
    )
    ok = whole & ~no_gas & ~pool  # the whole bubbles (Segmentation.bubbles)
    stats = {
        "bubble_diameter": sc.bubble_diameter,
        "film_width": sc.film_width,
        "film_fwhm": sc.film_fwhm,
        "scale_source": sc.source,
        "working_factor": px,
        "noise": float(np.median(sig)),
        "tophat_threshold": th,
        "films": pol,
        "roi": tuple(int(v) for v in roi) if isinstance(roi, tuple) else None,
        "n_labels": n,
        "n_border": int(border[1:].sum()) - n_walls,
        "n_oversize": int(oversize.sum()),
        "n_no_gas": int(no_gas.sum()),
        "gas_level_q05": gas,
        "median_area": med,
        "off_film_distance": k,
        "n_slivers": n_slivers,
        "sliver_share": picked["sliver_share"],
        "n_ridge_px": picked["n_ridge_px"],
        "n_waists": n_cut,
        "n_wall_bands": n_walls,
        # CPU s of this process (one core): the scale estimate, the foam region, the rest
        "cpu_s": {"scale": t1 - t0, "region": t2 - t1, "segment": time.process_time() - t2 + t0 - t_in},
        **pools,
        "median_fill": float(np.median(fill[ok])) if ok.any() else float("nan"),
    }
    centroid = np.column_stack([cx, cy])
    return Segmentation(labels, pol, area, centroid, border, oversize, fill, liquid, stats, no_gas, pool, levels)
