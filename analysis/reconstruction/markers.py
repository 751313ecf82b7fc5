"""Which connected interiors of a segmentation become a bubble's marker (one bubble each).

:func:`analysis.reconstruction.segment.segment` floods from these markers. The interiors
(:func:`analysis.reconstruction.thresholds.interior_masks`) are cut into 4-connected pieces; a
piece gets no bubble when it is a speck (under the area floor), or a sliver between the two
images of a doubled film in a frame whose films are doubled. Where the films are single, the
bright ridges that the film-scale top-hat takes for film (the narrow gap a small bubble squeezed
between larger ones leaves between its films) are added to the interiors first. After the flood,
:func:`sliver_cells` finds the cells that are slivers or fragments of doubled films all the same
(their markers looked like bubbles'), for the segmentation to flood again without them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.components import label_moments

#: A marker under 0.35 of the median marker size, more elongated than :data:`MAX_ELONGATION` (ratio of its
#: principal standard deviations) and thinner than :data:`SLIVER_WIDTH` bubble diameters (its smaller
#: standard deviation) lies between the two images of a doubled film: it gets no bubble where films are
#: doubled (:data:`MIN_SLIVER_SHARE`). Small bubbles are mostly round; bubbles squeezed along a wall are
#: thicker; small bubbles squeezed between large ones (a 1:10 bidisperse foam) are not, and are told from
#: slivers by the frame's share of such markers alone: their shape (elongation, width in film widths)
#: and the corner angles of their meshed cells overlap those of the development frames' slivers.
MAX_ELONGATION = 2.5
SLIVER_WIDTH = 0.045

#: Slivers come from the optics (two images of every film, e.g. where the films meet two plates at
#: slightly different places), so where films are doubled they are many: the rule above applies only
#: where such markers (over the area floor) are at least this share of the markers over it. Measured: the
#: development frames 0.17-0.19 (between the walls), 12 crops of 250x150 px 0.037-0.32 (fewest in the
#: lower, wetter rows), at x0.5 0.065, x0.6 0.090, x2 0.098, x4 0.20; photographs rendered from relaxed
#: foams (single films) 0 (polydisperse) and 0-0.017 (bidisperse 1:10: squeezed small bubbles, which are
#: bubbles). The limit is about the geometric mean of 0.017 and 0.037: a margin of 1.5 each way only.
MIN_SLIVER_SHARE = 0.025

#: Largest area floor of a marker (px^2 of the working image; of the input image where it is interpolated
#: to twice the size): a disc of 4 px. Bubbles ten times smaller than the median keep their marker: in a
#: 1:10 bidisperse foam with 5 px films the small bubbles' interiors are 15-40 px^2, under the 1/60 of the
#: (large) bubbles' diameter squared (32 px^2) that dropped 60 of them. On a reduced working image the
#: floor is 12 working px^2 only where films are doubled (:data:`MIN_SLIVER_SHARE`; their fragments are
#: 2-11 working px^2 at x2 and x4), else 12 input px^2 (at least 2 working px).
MAX_AREA_FLOOR = 12.0

#: Area floor of a marker (px^2 of the working image) where films are single (the sliver share under
#: :data:`MIN_SLIVER_SHARE`), when it is automatic: a 2x2 block. :data:`MAX_AREA_FLOOR` is set by the
#: fragments of doubled films (2-11 px^2), which single films do not make; the interiors of the smallest
#: bubbles are not much larger than it. Measured on photographs rendered from relaxed foams (films
#: 1.2-6 px, 20-68 px per bubble, x0.5-x4, rotated): no marker over this floor lies outside a true bubble
#: of its own (no frame gains a bubble), while a 1:10 bidisperse foam at 26 px per bubble (small bubbles
#: 8.5 px across) has a squeezed small bubble whose interior is 10 px^2 (118 -> 120 of 120 found), and
#: resized x0.5 (small bubbles 4.2 px across, markers on the doubled image) 93 -> 112 of 120.
SINGLE_FILM_FLOOR = 4.0


#: Where films are doubled (:data:`MIN_SLIVER_SHARE`), a flooded cell under this share of the median whole
#: cell is a fragment between the two images of the films at a vertex (a triangle of about the shift
#: squared), not a bubble: measured 23-44 px^2 on a relaxed 120-bubble foam rendered at 34 px per bubble
#: (3 px films, second image 5 px off at half the depth; median cell 900 px^2), 10 extra "bubbles" there,
#: while the small bubbles of a 1:10 bidisperse foam are 0.1-0.2 of the median (issue 13: bubbles 10x
#: smaller than the median are kept).
MIN_CELL_FRACTION = 0.05


def shape_moments(m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel count, elongation and smaller principal standard deviation of labelled pixel sets.

    Parameters
    ----------
    m : (6, n + 1) float
        Pixel count and sums of x, y, x^2, y^2, x y of each label (as
        :func:`analysis.reconstruction.components.image_moments` gives them).

    Returns
    -------
    count, elongation, width : (n + 1,) float
        Pixels; ratio of the principal standard deviations (>= 1); the smaller one (px).
    """
    cnt = np.maximum(m[0], 1.0)
    mc, mr = m[1] / cnt, m[2] / cnt
    vcc = m[3] / cnt - mc**2 + 1.0 / 12
    vrr = m[4] / cnt - mr**2 + 1.0 / 12
    vrc = m[5] / cnt - mr * mc
    tr, det = vrr + vcc, vrr * vcc - vrc**2
    disc = np.sqrt(np.maximum(tr * tr / 4 - det, 0.0))
    lo = np.sqrt(np.maximum(tr / 2 - disc, 1e-12))
    return m[0], np.sqrt(tr / 2 + disc) / lo, lo


@njit(cache=True)
def _relabel(markers: np.ndarray, remap: np.ndarray) -> None:  # pragma: no cover - numba
    """Relabel the markers (> 0) of ``markers`` in place through ``remap``; 0 and -1 (outside) stay."""
    for r in range(markers.shape[0]):
        for c in range(markers.shape[1]):
            v = markers[r, c]
            if v > 0:
                markers[r, c] = remap[v]


def keep_labels(markers: np.ndarray, keep: np.ndarray) -> int:
    """Keep the labels ``keep`` (bool, one per label 0..n; 0 is never kept) of ``markers``, renumbered
    1..k in their order, in place; the others become 0, and pixels outside (-1) stay. Returns k."""
    keep = keep.copy()
    keep[0] = False
    remap = np.zeros(keep.size, dtype=np.int32)
    k = int(keep.sum())
    remap[keep] = np.arange(1, k + 1, dtype=np.int32)
    _relabel(markers, remap)
    return k


def _choose(
    interior: np.ndarray, d_w: float, floor: float, least_fraction: float
) -> tuple[np.ndarray, int, np.ndarray, np.ndarray, np.ndarray, float, float]:
    """Label ``interior``; its pieces' sizes, the kept ones (over the floor), the slivers among them, the
    specks' floor from ``least_fraction`` and the slivers' share."""
    markers, n, mom, _ = label_moments(interior)  # 4-connected, numbered as scipy.ndimage.label does
    if n == 0:
        return markers, 0, np.zeros(1), np.zeros(1, bool), np.zeros(1, bool), floor, 0.0
    sizes, e, w = shape_moments(mom)
    big = sizes[1:][sizes[1:] >= floor]
    least = least_fraction * float(np.median(big)) if big.size else 0.0
    keep = sizes >= max(floor, least)
    small = sizes < 0.35 * float(np.median(big)) if big.size else np.zeros(n + 1, dtype=bool)
    sliver = small & keep & (e > MAX_ELONGATION) & (w < SLIVER_WIDTH * d_w)
    sliver[0] = keep[0] = False
    return markers, n, sizes, keep, sliver, least, int(sliver.sum()) / max(1, int(keep[1:].sum()))


def sliver_cells(mom: np.ndarray, d: float, edge: np.ndarray) -> np.ndarray:
    """The flooded cells that lie between the two images of one film, one bool per label 0..n.

    For frames whose films are doubled. The gap between a film and its second image that kept a marker
    (its marker was not a sliver's shape, or it is a bright ridge between the two images that the
    top-hat took for film) floods into a sliver cell: more elongated than :data:`MAX_ELONGATION` and
    thinner than :data:`SLIVER_WIDTH` bubble diameters (the smaller principal standard deviation).
    Cells under :data:`MIN_CELL_FRACTION` of the median whole cell are fragments of the two images at a
    vertex. Cells at the edge (``edge``, cut by it) are neither: the part of a bubble that a border
    cuts may be thin. Returns True for the cells to drop.

    Parameters
    ----------
    mom : (6, n + 1) float
        Moments of the cells (:func:`analysis.reconstruction.components.image_moments`).
    d : float
        Bubble diameter (px of the cells' image).
    edge : (n + 1,) bool
        Cells cut by the image border or the region of interest.
    """
    cnt, e, w = shape_moments(mom)
    whole = ~edge & (cnt > 0)
    whole[0] = False
    med = float(np.median(cnt[whole])) if whole.any() else 0.0
    return whole & (((e > MAX_ELONGATION) & (w < SLIVER_WIDTH * d)) | (cnt < MIN_CELL_FRACTION * med))


def select_markers(
    interior: np.ndarray,
    ridge: np.ndarray | None,
    d_w: float,
    px: float,
    floor: float,
    *,
    auto_floor: bool = True,
    min_area_fraction: float = 0.01,
) -> tuple[np.ndarray, int, dict[str, float]]:
    """Markers of the bubbles (labels 1..n, 0 elsewhere) from the interior pixels of a working image.

    Parameters
    ----------
    interior : (rows, cols) bool
        Interior pixels.
    ridge : (rows, cols) bool, optional
        Bright ridges the top-hat took for film; added to ``interior`` where the films are single
        (the sliver share under :data:`MIN_SLIVER_SHARE`), then the pieces are cut again.
    d_w : float
        Bubble diameter (working px).
    px : float
        Input px per working px.
    floor : float
        Area floor (working px^2).
    auto_floor : bool
        The floor is the automatic one: with single films it becomes at most :data:`SINGLE_FILM_FLOOR`
        (on a reduced image at most :data:`MAX_AREA_FLOOR` input px^2 too).
    min_area_fraction : float
        Pieces under this share of the median piece over the floor are specks too.

    Returns
    -------
    markers : (rows, cols) int32
        The markers, numbered 1..n.
    n : int
        Their number.
    info : dict
        ``floor`` (working px^2), ``n_slivers`` (dropped), ``sliver_share``, ``n_ridge_px`` (ridge pixels
        added), ``doubled`` (the films are doubled: the slivers were dropped).
    """
    markers, n, sizes, keep, sliver, least, share = _choose(interior, d_w, floor, min_area_fraction)
    n_sliver, n_ridge = int(sliver.sum()), 0
    doubled = bool(n and share >= MIN_SLIVER_SHARE)
    if doubled:  # doubled films: the slivers get no bubble
        keep &= ~sliver
        floor = max(floor, least)
    elif n:  # single films: these are squeezed small bubbles
        n_sliver = 0
        if ridge is not None and ridge.any():
            with_ridges = _choose(interior | ridge, d_w, floor, min_area_fraction)
            # the gaps between two images of one film are bright ridges too: where they make slivers, the
            # films are doubled after all (their gaps all top-hat) and the ridges get no markers
            if with_ridges[-1] < MIN_SLIVER_SHARE:
                markers, n, sizes, keep, _, least, _ = with_ridges
                n_ridge = int(np.count_nonzero(ridge & ~interior))
            else:
                share = with_ridges[-1]
        if auto_floor:
            # no fragments of doubled films to drop, only specks of noise: at most SINGLE_FILM_FLOOR working
            # px^2, and MAX_AREA_FLOOR input px^2 on a reduced image (at least 2 working px)
            floor = min(floor, SINGLE_FILM_FLOOR, max(MAX_AREA_FLOOR / (px * px), 2.0) if px > 1 else np.inf)
            keep = sizes >= max(floor, least)
            keep[0] = False
        floor = max(floor, least)
    if n:
        n = keep_labels(markers, keep)
    info = {"floor": floor, "n_slivers": n_sliver, "sliver_share": share, "n_ridge_px": n_ridge, "doubled": doubled}
    return markers, n, info
