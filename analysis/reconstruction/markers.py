"""Which connected interiors of a segmentation become a bubble's marker (one bubble each).

:func:`analysis.reconstruction.segment.segment` floods from these markers. The interiors
(:func:`analysis.reconstruction.thresholds.interior_masks`) are cut into 4-connected pieces; a
piece gets no bubble when it is a speck (under the area floor). Where the films are single, the
bright ridges that the film-scale top-hat takes for film (the narrow gap a small bubble squeezed
between larger ones leaves between its films) are added to the interiors first, joined along diagonals
(:func:`bridge_diagonals`); a piece holding ridge pixels keeps its marker over the area floor alone (a thin
small bubble's ridge is 5-11 px^2, under the specks' floor of 1% of the median piece), and the markers the
ridges give only so are dropped where their cell is a fragment (:func:`ridge_fragments`). Whether they are
doubled is read from the pieces of a sliver's shape that do not lie between two films of the same
depth (:mod:`analysis.reconstruction.pairing`: a squeezed small bubble does). Where they are
doubled, the pieces of a sliver's shape (the gaps between a film and its second image, but also the
interiors of squeezed small bubbles that the second image cuts to that shape) are flooded like the
others; after the flood, :func:`sliver_cells` and :func:`faint_cells` find the cells that lie between
the two images of a film (parted from the larger bubble they lie in by a film fainter than the frame's
films: the second image), for the segmentation to flood again without their markers.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from scipy.spatial import cKDTree

from analysis.reconstruction.components import label_moments
from analysis.reconstruction.pairing import facing_the_edge, principal_axes, two_film_slivers
from analysis.reconstruction.strips import beside_a_wall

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
#: Bidisperse foams of other seeds make up to 0.167 (6 px films) of such markers between two films: those
#: are not counted (:data:`GAP_REACH`); without them 0-0.0248 (18 seeds, films 1-6 px; the largest with 1 px
#: films, whose squeezed bubbles' dark interiors are wider than
#: :data:`analysis.reconstruction.pairing.NARROW` film widths), the development frames 0.154-0.171.
#: Nor are the slivers beside a long straight line (:func:`analysis.reconstruction.strips.beside_a_wall`): the
#: strips that a wall drawn as a thin line cuts off the cells beyond it, 0.030-0.038 of the markers of four
#: single-film renders (a 1 px box line), which read them as doubled; on the development frames the slivers
#: beside a wall (most along their walls, 0-2 of a frame in the foam) leave 0.148-0.171 (their counts unchanged).
MIN_SLIVER_SHARE = 0.025

#: A sliver-shaped marker between two films of the same depth (a squeezed small bubble,
#: :func:`analysis.reconstruction.pairing.two_film_slivers`) counts for no doubled films, and stays a bubble's
#: marker unless at least :data:`MIN_GAPS_NEAR` of the other sliver-shaped markers (gaps) lie within
#: :data:`GAP_REACH` bubble diameters: where films are doubled, some gaps' second image is about as dark as the
#: film. Measured on the two-film slivers: the development frames' (42 on three frames) have 2-18 gaps that
#: near, those of single-film 1:10 bidisperse renders (166 on 30 frames) 0-2 (5 have 2).
GAP_REACH = 3.0
MIN_GAPS_NEAR = 2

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


#: Where films are doubled, a cell that a small width or size makes a candidate lies between the two images
#: of a film only if a film fainter than the films of the (larger) neighbour across it parts the two: the
#: second image, which cuts the gap off the bubble it lies in. A bubble's cell is bounded by the films' first
#: images all round (its marker's flood crosses the second images of its own films and stops at the first).
#: The limit is this share of the neighbour's films: the median contrast (level over the cells' median level,
#: films high) of the line they share, over the length-weighted mean of the neighbour's boundaries' contrasts
#: (local: a crop of the frame gives the same ratios), on boundaries of :data:`MIN_BOUNDARY` px or more.
#: Measured on candidates: gaps and fragments of rendered foams (second image at half the depth) 0.40-0.72;
#: squeezed small bubbles of rendered 1:10 bidisperse foams 0.86-1.07; the development frames' gaps spread to
#: 1.15 (their second image is in places about as dark as the first: :func:`sliver_cells` drops those whose
#: cells stay a sliver's shape).
FAINT_BOUNDARY = 0.9

#: Shortest boundary (line px) between two cells that :data:`FAINT_BOUNDARY` reads (fewer are noise).
MIN_BOUNDARY = 3

#: Floods of a frame whose films are doubled, at most: a sliver whose faintest boundary is with another
#: sliver (two gaps side by side, or a small bubble cut in two by its second image) is dropped, or kept,
#: once the smaller one has gone and its neighbours have flooded its place.
SLIVER_FLOODS = 3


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


@njit(cache=True)
def _pair_of(labels: np.ndarray, r: int, c: int, n: int) -> int:  # pragma: no cover - numba
    """Pair code ``lo * (n + 1) + hi`` of the two cells a line pixel parts (-1: none, or one only)."""
    rows, cols = labels.shape
    lo, hi = n + 1, 0
    for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
        rr, cc = r + dr, c + dc
        if 0 <= rr < rows and 0 <= cc < cols:
            v = labels[rr, cc]
            if v > 0:
                lo, hi = min(lo, v), max(hi, v)
    return lo * (n + 1) + hi if lo < hi else -1


@njit(cache=True)
def _line_pairs(labels: np.ndarray, levels: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """Pair code (:func:`_pair_of`) and level of every line pixel (label 0) between two cells."""
    rows, cols = labels.shape
    k = 0
    for r in range(rows):
        for c in range(cols):
            if labels[r, c] == 0 and _pair_of(labels, r, c, n) >= 0:
                k += 1
    code = np.empty(k, np.int64)
    lev = np.empty(k, np.int64)
    k = 0
    for r in range(rows):
        for c in range(cols):
            if labels[r, c] == 0:
                p = _pair_of(labels, r, c, n)
                if p >= 0:
                    code[k] = p
                    lev[k] = levels[r, c]
                    k += 1
    return code, lev


def faint_cells(labels: np.ndarray, levels: np.ndarray, area: np.ndarray) -> np.ndarray:
    """The cells that a film fainter than the frame's films parts from a neighbour, one bool per label 0..n.

    Where films are doubled, the second image parts a sliver or a fragment from the bubble it lies in; a
    bubble's cell is bounded by the first images all round (:data:`FAINT_BOUNDARY`). The cell flagged is the
    smaller of the two; of two the same size (a small bubble that its second image cuts into halves), the one
    of the higher label.

    Parameters
    ----------
    labels : (rows, cols) int32
        Flooded cells 1..n with one-pixel watershed lines (0) between them, < 0 outside.
    levels : (rows, cols) uint8
        The flooding levels (films high).
    area : (n + 1,) float
        The cells' pixel counts.
    """
    weak, across = weakest_boundary(labels, levels, area.size - 1)
    # the second image parts a gap from the (larger) bubble it lies in; of two halves of the same size (a small
    # bubble the second image cuts in two) the one of the higher label goes, for the other to flood the bubble
    own = np.arange(area.size)
    larger = (area[across] > area) | ((area[across] == area) & (across < own) & (across > 0))
    return (weak < FAINT_BOUNDARY) & larger


def weakest_boundary(labels: np.ndarray, levels: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Each cell's faintest boundary with another cell, relative to the frame's films.

    Parameters
    ----------
    labels : (rows, cols) int32
        Flooded cells 1..n with one-pixel watershed lines (0) between them, < 0 outside.
    levels : (rows, cols) uint8
        The flooding levels (films high, 0..255).
    n : int
        Number of cells.

    Returns
    -------
    weak : (n + 1,) float
        The lowest median level of the line pixels a cell shares with one neighbour (over boundaries of
        at least :data:`MIN_BOUNDARY` px), over the median level of all line pixels between two cells;
        ``inf`` for a cell without such a boundary (and label 0).
    across : (n + 1,) int
        The neighbour across that boundary (0 where there is none).
    """
    weak = np.full(n + 1, np.inf)
    across = np.zeros(n + 1, dtype=np.int64)
    code, lev = _line_pairs(labels, levels, n)
    if code.size == 0:
        return weak, across
    key = np.sort(code * 256 + lev)  # by boundary, then level (0..255)
    code, lev = key >> 8, (key & 255).astype(np.float64)
    start = np.flatnonzero(np.r_[True, code[1:] != code[:-1]])
    cnt = np.diff(np.r_[start, code.size])
    mid = lev[start + cnt // 2]  # each boundary's median level
    # contrasts over the bubbles' level (the median of the cells' pixels, mostly interior): the levels'
    # zero is wherever the frame's level range put it
    hist = np.bincount(levels[::2, ::2][labels[::2, ::2] > 0], minlength=256)
    base = float(np.searchsorted(np.cumsum(hist), hist.sum() / 2.0)) if hist.sum() else 0.0
    mid = mid - base
    ok = cnt >= MIN_BOUNDARY
    pair, mid, cnt = code[start[ok]], mid[ok], cnt[ok]
    if pair.size == 0:
        return weak, across
    a, b = pair // (n + 1), pair % (n + 1)
    # each cell's films: the mean contrast of its boundaries, weighted by their length
    tot = np.bincount(np.r_[a, b], weights=np.r_[mid * cnt, mid * cnt], minlength=n + 1)
    length = np.bincount(np.r_[a, b], weights=np.r_[cnt, cnt].astype(float), minlength=n + 1)
    own = tot / np.maximum(length, 1.0)
    # each boundary over the films of the neighbour across it (the bubble a gap lies in)
    cell, other, m2 = np.r_[a, b], np.r_[b, a], np.r_[mid, mid]
    rel = m2 / np.maximum(own[other], 1e-9)
    order = np.lexsort((rel, cell))
    cell, other, rel = cell[order], other[order], rel[order]
    first = np.r_[True, cell[1:] != cell[:-1]]
    weak[cell[first]] = rel[first]
    across[cell[first]] = other[first]
    return weak, across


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


def keep_flagged(markers: np.ndarray, keep: np.ndarray, flags: np.ndarray) -> tuple[int, np.ndarray]:
    """:func:`keep_labels`, and the per-label ``flags`` (bool, one per label 0..n) of the labels kept,
    renumbered as they are (0 False). Returns k and the flags, one per label 0..k."""
    keep = keep.copy()
    keep[0] = False
    return keep_labels(markers, keep), np.concatenate([[False], flags[keep]])


def _choose(
    interior: np.ndarray,
    d_w: float,
    floor: float,
    least_fraction: float,
    image: np.ndarray | None,
    w_w: float,
    inside: np.ndarray | None = None,
) -> tuple[np.ndarray, int, np.ndarray, np.ndarray, np.ndarray, float, float, np.ndarray]:
    """Label ``interior``; its pieces' sizes, the kept ones (over the floor), the slivers among them (not
    those between two films, where ``image`` is given), the specks' floor from ``least_fraction`` and the
    slivers' share."""
    markers, n, mom, origin = label_moments(interior)  # 4-connected, numbered as scipy.ndimage.label does
    if n == 0:
        return markers, 0, np.zeros(1), np.zeros(1, bool), np.zeros(1, bool), floor, 0.0, origin
    sizes, e, w = shape_moments(mom)
    big = sizes[1:][sizes[1:] >= floor]
    least = least_fraction * float(np.median(big)) if big.size else 0.0
    keep = sizes >= max(floor, least)
    small = sizes < 0.35 * float(np.median(big)) if big.size else np.zeros(n + 1, dtype=bool)
    sliver = small & keep & (e > MAX_ELONGATION) & (w < SLIVER_WIDTH * d_w)
    sliver[0] = keep[0] = False
    share = int(sliver.sum()) / max(1, int(keep[1:].sum()))
    if image is not None and sliver.any():
        # squeezed small bubbles (two films) count for no doubled films, and are no slivers away from the gaps
        ids = np.flatnonzero(sliver)
        ax = principal_axes(ids, (mom, origin))
        two = two_film_slivers(image, markers, ids, (mom, origin), d_w, w_w, ax)
        # a strip along the border or the region's edge has a line on one side only: a gap where the frame
        # shows gaps of its own elsewhere, the cut part of a bubble where it shows none
        edge = facing_the_edge(ids, (mom, origin), np.ones(image.shape, bool) if inside is None else inside, ax)
        # a strip that a wall's line cuts off a cell beyond it is no gap (and makes none of the edge's count)
        wall = np.zeros(ids.size, dtype=bool)
        if (~two).any():
            wall[~two] = beside_a_wall(image, markers, ids[~two], (mom, origin), d_w, w_w, ax[~two])
        if not (~two & ~edge & ~wall).any():
            two |= edge
        xy = ax[:, 1::-1]  # the centroids (x, y): principal_axes gives (row, col)
        near = np.zeros(ids.size, dtype=np.int64)
        if two.any() and not two.all():
            near[two] = cKDTree(xy[~two]).query_ball_point(xy[two], GAP_REACH * d_w, return_length=True)
        share = int((~two & ~wall).sum()) / max(1, int(keep[1:].sum()))
        sliver[ids[two & (near < MIN_GAPS_NEAR)]] = False
    return markers, n, sizes, keep, sliver, least, share, origin


def sliver_cells(
    mom: np.ndarray, d: float, edge: np.ndarray, candidate: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The flooded cells that lie, or may lie, between the two images of one film, one bool per label 0..n.

    For frames whose films are doubled. A cell flooded from a marker of a sliver's shape (``candidate``,
    :func:`select_markers`) is a gap when the cell is still more elongated than :data:`MAX_ELONGATION`: a
    squeezed small bubble whose interior the second image cut to that shape mostly regains a compact cell
    once its marker floods the crescents cut off (a small bubble cell elongated that much is lost with the
    gaps). Candidates, for :func:`faint_cells` to decide, are the other cells of such markers (cut by the
    edge or not); the whole cells thinner than :data:`SLIVER_WIDTH` bubble diameters (the smaller principal
    standard deviation: a gap that kept a marker, e.g. a bright ridge the top-hat took for film, or the
    triangle the two images leave at a vertex, which need not be elongated); and the whole cells under
    :data:`MIN_CELL_FRACTION` of the median whole cell (fragments). Cells cut by the edge (``edge``) are no
    candidates by their shape: the part of a bubble that a border cuts may be thin.

    Parameters
    ----------
    mom : (6, n + 1) float
        Moments of the cells (:func:`analysis.reconstruction.components.image_moments`).
    d : float
        Bubble diameter (px of the cells' image).
    edge : (n + 1,) bool
        Cells cut by the image border or the region of interest.
    candidate : (n + 1,) bool, optional
        Cells flooded from markers of a sliver's shape.

    Returns
    -------
    gap, maybe : (n + 1,) bool
        The cells to drop; the candidates.
    """
    cnt, e, w = shape_moments(mom)
    whole = ~edge & (cnt > 0)
    whole[0] = False
    med = float(np.median(cnt[whole])) if whole.any() else 0.0
    cand = whole & ((w < SLIVER_WIDTH * d) | (cnt < MIN_CELL_FRACTION * med))
    sure = np.zeros_like(cand)
    if candidate is not None:
        cand |= candidate & (cnt > 0)
        sure = candidate & (cnt > 0) & (e > MAX_ELONGATION)
    cand[0] = sure[0] = False
    return sure, cand & ~sure


def ridge_fragments(labels: np.ndarray, levels: np.ndarray, area: np.ndarray, rescued: np.ndarray) -> np.ndarray:
    """The cells of single films' rescued ridge markers that are fragments, one bool per label 0..n.

    A bright-ridge marker that the ridges give only under the specks' floor, or joined along a diagonal
    (:func:`select_markers`), marks a squeezed small bubble, or a tip or corner of a bubble that has a marker of
    its own, or the gap between two images of a film in a frame read as single-filmed: there a line fainter than
    the films parts its cell from that bubble's (:func:`faint_cells`: under :data:`FAINT_BOUNDARY` of the
    neighbour's films; measured 0.35-0.50 on such fragments of rendered 1:10 bidisperse foams, 0.98-1.02 on
    their squeezed small bubbles).

    Parameters
    ----------
    labels : (rows, cols) int32
        Flooded cells 1..n with one-pixel watershed lines (0) between them, < 0 outside.
    levels : (rows, cols) uint8
        The flooding levels (films high).
    area : (n + 1,) float
        The cells' pixel counts.
    rescued : (n + 1,) bool
        Cells flooded from the rescued ridge markers (:func:`select_markers`'s ``candidate``).
    """
    return rescued & faint_cells(labels, levels, area)


def bridge_diagonals(ridge: np.ndarray, interior: np.ndarray, image: np.ndarray | None) -> np.ndarray:
    """``ridge`` with its diagonal steps bridged, so that a diagonal ridge is one 4-connected piece.

    A bright ridge one pixel wide along a diagonal (a thin small bubble squeezed across the pixel grid) holds
    only diagonal neighbours: cut into 4-connected pieces it would give one small bubble several markers. Of
    the two pixels beside each diagonal step that is in neither ``ridge`` nor ``interior``, the brighter in
    ``image`` (the first where it is None) joins the ridge. Returns ``ridge`` itself where there is no such
    step.
    """
    cols = ridge.shape[1]
    r, c = np.nonzero(ridge[:-1])  # each ridge pixel's steps down to the right and to the left
    add_r, add_c = [], []
    for dc in (1, -1):
        ok = (c + dc >= 0) & (c + dc < cols)
        rr, cc = r[ok], c[ok]
        step = ridge[rr + 1, cc + dc]
        rr, cc = rr[step], cc[step]
        free = ~(ridge[rr, cc + dc] | interior[rr, cc + dc] | ridge[rr + 1, cc] | interior[rr + 1, cc])
        rr, cc = rr[free], cc[free]
        # beside the step: (r, c + dc) or (r + 1, c), the brighter
        first = np.ones(rr.size, dtype=bool) if image is None else image[rr, cc + dc] >= image[rr + 1, cc]
        add_r += [rr[first], rr[~first] + 1]
        add_c += [cc[first] + dc, cc[~first]]
    ar, ac = np.concatenate(add_r), np.concatenate(add_c)
    if ar.size == 0:
        return ridge
    out = ridge.copy()
    out[ar, ac] = True
    return out


def select_markers(
    interior: np.ndarray,
    ridge: np.ndarray | None,
    d_w: float,
    px: float,
    floor: float,
    *,
    auto_floor: bool = True,
    min_area_fraction: float = 0.01,
    image: np.ndarray | None = None,
    film_width: float = 1.0,
    inside: np.ndarray | None = None,
) -> tuple[np.ndarray, int, dict[str, float], np.ndarray]:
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
    image : (rows, cols) float, optional
        The working image (films dark): where given, the sliver-shaped markers that lie between two films
        of the same depth with gas between them (squeezed small bubbles,
        :func:`analysis.reconstruction.pairing.two_film_slivers`) count for no doubled films, and are no
        slivers unless other slivers lie near (:data:`GAP_REACH`).
    film_width : float
        Film width (working px), for ``image``.
    inside : (rows, cols) bool, optional
        The region of interest, for ``image``: the slivers along its edge or the image border
        (:func:`analysis.reconstruction.pairing.facing_the_edge`) count as gaps only where other slivers do.

    Returns
    -------
    markers : (rows, cols) int32
        The markers, numbered 1..n.
    n : int
        Their number.
    info : dict
        ``floor`` (working px^2), ``sliver_share``, ``n_ridge_px`` (ridge pixels added), ``doubled`` (the
        films are doubled; the slivers are counted where their cells are dropped, ``segment``'s ``n_slivers``).
    candidate : (n + 1,) bool
        Where the films are doubled, the markers of a sliver's shape (their cells decide,
        :func:`sliver_cells`); else the markers that the bright ridges give only under the specks' floor or
        joined along a diagonal (their cells decide, :func:`ridge_fragments`).
    """
    markers, n, sizes, keep, sliver, least, share, _ = _choose(
        interior, d_w, floor, min_area_fraction, image, film_width, inside
    )
    n_ridge = 0
    rescued = np.zeros(n + 1, dtype=bool)
    doubled = bool(n and share >= MIN_SLIVER_SHARE)
    if doubled:  # doubled films: the slivers' markers are candidates, for their cells to decide (sliver_cells)
        floor = max(floor, least)
    elif n:  # single films: these are squeezed small bubbles
        before = None  # the pieces of the ridges as they are, and their sizes
        if ridge is not None and ridge.any():
            with_ridges = _choose(interior | ridge, d_w, floor, min_area_fraction, image, film_width, inside)
            # the gaps between two images of one film are bright ridges too: where they make slivers, the
            # films are doubled after all (their gaps all top-hat) and the ridges get no markers
            if with_ridges[6] < MIN_SLIVER_SHARE:
                before, n, before_sizes, _, _, least, _, before_origin = with_ridges
                markers, sizes = before, before_sizes
                joined = bridge_diagonals(ridge, interior, image)  # a diagonal ridge is one piece
                if joined is not ridge:
                    ridge = joined
                    markers, n, mom, _ = label_moments(interior | ridge)
                    sizes = mom[0]
                n_ridge = int(np.count_nonzero(ridge & ~interior))
            else:
                share = with_ridges[6]
        if auto_floor:
            # no fragments of doubled films to drop, only specks of noise: at most SINGLE_FILM_FLOOR working
            # px^2, and MAX_AREA_FLOOR input px^2 on a reduced image (at least 2 working px)
            floor = min(floor, SINGLE_FILM_FLOOR, max(MAX_AREA_FLOOR / (px * px), 2.0) if px > 1 else np.inf)
        keep = sizes >= max(floor, least)
        if before is not None and ridge is not None:
            # the pieces that hold ridge pixels keep their marker over the floor alone (a squeezed small bubble's
            # ridge is under the specks' floor); those that hold no piece that the ridges gave over both floors
            # unjoined are new, for their cells to decide (ridge_fragments)
            ridged = np.bincount(np.maximum(markers[ridge & ~interior], 0), minlength=n + 1) > 0
            keep |= ridged & (sizes >= floor)
            old = np.flatnonzero(before_sizes >= max(floor, least))
            old = old[old > 0]  # each one's first pixel, in the joined pieces
            held = np.zeros(n + 1, dtype=bool)
            held[markers[before_origin[1, old].astype(np.int64), before_origin[0, old].astype(np.int64)]] = True
            rescued = keep & ~held
        keep[0] = rescued[0] = False
        floor = max(floor, least)
    candidate = np.zeros(1, dtype=bool)
    if n:
        n, candidate = keep_flagged(markers, keep, sliver if doubled else rescued)
    info = {"floor": floor, "sliver_share": share, "n_ridge_px": n_ridge, "doubled": doubled}
    return markers, n, info, candidate
