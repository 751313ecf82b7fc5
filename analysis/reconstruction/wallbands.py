"""Thick walls in the image: dark bands far wider than a film, of uniform width, long, straight and open.

A film is a dark line about one film width wide (:mod:`analysis.reconstruction.scale`); at a three-fold
junction its dark band is a little wider (the Plateau border of a dry foam: an inscribed radius of about
0.6 film widths). A solid wall seen in transmission (a container's side, a cell wall) is a dark band as
long as the frame and as wide as the wall, tens of film widths. Flooded like a film, its half on each side
of the watershed line is dark and farther from the line than any film's pixels: the cells along it read as
running into liquid (the rim of a liquid pool, :mod:`analysis.reconstruction.pools`), and a turned box
of 12 px walls makes the whole frame read as a wet foam. So the band's core gets a marker of its own
(:func:`mark_wall_bands`): the flood meets it at the band's edge, the bubbles along the wall end there,
and the band is a region that is no bubble (it is flagged as the foam region's border). What lies beyond
it is found from the network's lines along its edges (:mod:`analysis.reconstruction.walls`).

A band is a wall, not a pool or a wet foam's liquid, when its core (the dark pixels, :func:`dark_mask`,
deeper than :data:`MIN_DEPTH_D` bubble diameters and than the off-film distance) is

- of **uniform width**: eroded by a little more than half its mean width (twice its area over its
  perimeter), less than :data:`MAX_THICK_SHARE` of it is left (a disc's mean width is its radius: 16%
  of a pool is left);
- **long**: its length (half its perimeter) at least :data:`MIN_LENGTH_D` bubble diameters, as the
  walls found as lines (:data:`analysis.reconstruction.walls.MIN_LENGTH`);
- without a **bubble-sized hole** (:data:`HOLE_D`): a box encloses the foam, many bubbles; the liquid
  between a wet foam's round bubbles surrounds each of them;
- **straight**: :data:`MIN_STRAIGHT_SHARE` of it along straight segments of its skeleton at least
  :data:`MIN_LENGTH_D` bubble diameters long (the liquid outline under the wet bottom row of the
  development frames, joined to the left-hand wall's edge, is uniform, long and open, but scalloped), read
  away from the frame's edge where most of it lies there: where a turned wall runs out of the frame, its core
  follows the frame's edge (a box of 50 px walls turned by 20 degrees, 50 px of cells outside it: 0.74 of
  the core along straight stretches, no band, and the frame refused as a wet foam, 3.4% liquid; over the
  development frames' whole frame, the dark band along their bottom edge, y 581-751, is now a band on 8 of 9
  frames, their bubbles the same).

Measured: a rendered relaxed foam of 120 bubbles (30-34 px) in a box of 12, 20 and 40 px walls drawn
outward from its outer films, another foam's cells all round, upright and turned by 12 degrees, films
dark and inverted, over the whole frame and in the region found: before, the frames with 12 px walls
were refused as wet foams (2.0-2.6% of the cells' area liquid off the films), 20 and 40 px walls lost
35-36 of the 120 bubbles as a pool's rim (79-97 cells set aside) over the whole frame, 38 and 50 in the
region found; now all 120 are found, none outside the box, in every case but the 40 px box turned within
the region found (82 of 120, 70 before: the rectangle cuts the turned box's sides; since the turned bands are read
across, 118-119, and 120 since a band the region's edge cuts is marked up to that edge). The development
frames: no band in the test region; 1-2 in the region found (the right-hand wall's grey band, the
left-hand wall's lower stretch), none over the whole frame; their bubbles unchanged (456-461 in the test
region, 479-489 and 481-491). Walls wider than a bubble: the local decision reads the middle of a 50 px band (1.5
bubble diameters) as interior and puts bubbles' markers there; their cells, pure liquid inside the band, made a box
of 50 px walls turned by 20 degrees read as a wet foam (2.3-3.3% of the cells' area liquid off the films, seeds
11-13 turned by +-20 degrees). A marker lying mostly on a band's core is now the band's (:data:`SWALLOW_SHARE`):
116-118 of 120 found, none outside; on the development frames' region found, the cells without gas in the
right-hand wall's grey band 13, 12, 9, 12 -> 4, 3, 2, 4 (frames 3, 5, 6, 9), their bubbles the same. On the 2048^2
bench frame (no wall): 8 ms for the dark mask and 25 ms for the search, the cheap erosion finding 554 px of
junctions, none in a piece long enough to hold a wall (the Euclidean distance over the whole frame, done first,
took 70 ms).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage
from skimage.draw import line as draw_line
from skimage.morphology import skeletonize
from skimage.transform import probabilistic_hough_line

from analysis.reconstruction.components import component_boxes
from analysis.reconstruction.imfilters import distance_transform, square_min

#: Least depth (bubble diameters) of a wall's dark pixels inside the dark mask: bands under twice this
#: wide are left to the watershed (the 5-8 px walls of 29-34 px bubbles, 0.17-0.27 bubble diameters,
#: and the development frames' 8 px wall edges on 26 px bubbles are found as lines of the network).
MIN_DEPTH_D = 0.15

#: Least length (bubble diameters) of a wall band.
MIN_LENGTH_D = 4.0

#: Largest share of a band's core left after an erosion by a little more than half its mean width.
MAX_THICK_SHARE = 0.1

#: Distance (px) beyond half a band's width from its straight skeleton segments within which its core is a wall's.
STRAIGHT_TOL = 2.0

#: Least share of a wall band's core along its straight stretches.
MIN_STRAIGHT_SHARE = 0.8

#: Least share of a bubble's marker on a wall band's core for the marker to be the band's (the middle of a band
#: wider than a bubble, read as interior by the local decision; the markers of the bubbles along a wall lie on
#: their bright interiors, off the core).
SWALLOW_SHARE = 0.5

#: Sides (bubble diameters) of the squares whose areas bound a bubble-sized hole: a wall band encloses
#: none (a box encloses the foam, many bubbles; texture in a wall leaves specks), whereas the liquid
#: between a wet foam's round bubbles encloses each of them.
HOLE_D = (0.25, MIN_LENGTH_D)


def _square_erode(mask: np.ndarray, r: int) -> np.ndarray:
    """``mask`` eroded by a square of side ``2 r + 1`` (bool)."""
    if r <= 0:
        return mask.copy()
    return square_min(np.ascontiguousarray(mask).view(np.uint8), 2 * r + 1).view(bool)  # 0 or 1: no copy


def _is_band(comp: np.ndarray, bubble_diameter: float) -> tuple[bool, float, float, int]:
    """Whether the core ``comp`` (bool, one connected component with a 1 px empty frame) is a wall's:
    returns the decision, its mean width and length (px) and its holes."""
    area = float(comp.sum())
    edge = float((comp & ~_square_erode(comp, 1)).sum())  # its pixels with a neighbour outside
    width = 2.0 * area / max(edge, 1.0)
    length = 0.5 * edge
    left = float(_square_erode(comp, int(np.floor(0.6 * width)) + 1).sum())
    gaps, k = ndimage.label(~comp)
    size = np.bincount(gaps.ravel(), minlength=k + 1)[1:]
    size = size[np.arange(k) != gaps[0, 0] - 1]  # the outside (the frame around it) is no hole
    lo, hi = (HOLE_D[0] * bubble_diameter) ** 2, (HOLE_D[1] * bubble_diameter) ** 2
    holes = int(((size >= lo) & (size < hi)).sum())  # bubbles enclosed by liquid
    ok = left <= MAX_THICK_SHARE * area and length >= MIN_LENGTH_D * bubble_diameter and holes == 0
    return ok, width, length, holes


def dark_mask(g: np.ndarray, half: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The dark pixels of ``g`` (films dark, background-corrected) inside ``mask``: not ``half`` (darker than half
    the local film depth), or darker than halfway between the films' median level and the cells' (the
    middle of a band wider than a bubble has no bright pixel near it, and reads as a cell's interior to the
    local decision). The medians from about 250000 pixels."""
    step = max(1, int(np.sqrt(g.size / 250000.0)))
    gs, hs = g[::step, ::step], half[::step, ::step]
    if hs.all() or not hs.any():
        return ~half & mask
    level = 0.5 * (float(np.median(gs[~hs])) + float(np.median(gs[hs])))
    out = np.less(g, np.float32(level))
    out |= ~half  # (one full-size temporary: 64 MB of an 8192^2 frame)
    out &= mask
    return out


def _straight(core: np.ndarray, width: float, bubble_diameter: float) -> np.ndarray:
    """The pixels of ``core`` (bool) along its straight stretches: within half its mean ``width`` (px) and
    :data:`STRAIGHT_TOL` px of a segment of its skeleton at least :data:`MIN_LENGTH_D` bubble diameters long
    (:func:`skimage.transform.probabilistic_hough_line`, gaps of up to half a bubble diameter bridged)."""
    # the skeleton of a band with films' bumps wiggles by a pixel: widened to 3 px, the segments' walk follows it
    skel = ndimage.binary_dilation(skeletonize(core), np.ones((3, 3), bool))
    long, gap = int(MIN_LENGTH_D * bubble_diameter), max(1, int(0.5 * bubble_diameter))
    segs = probabilistic_hough_line(skel, threshold=10, line_length=long, line_gap=gap, rng=0)
    if not segs:
        return np.zeros_like(core)
    drawn = np.ones(core.shape, bool)
    for (x0, y0), (x1, y1) in segs:
        rr, cc = draw_line(y0, x0, y1, x1)
        drawn[rr, cc] = False
    return distance_transform(drawn) <= 0.5 * width + STRAIGHT_TOL


def _near_edge(shape: tuple[int, ...], at: tuple[int, int], size: tuple[int, ...], reach: float) -> np.ndarray:
    """Which pixels of the window of ``size`` at ``at`` (row, column) of a frame of ``shape`` lie within ``reach``
    px of the frame's edge."""
    r = np.arange(at[0], at[0] + size[0])
    c = np.arange(at[1], at[1] + size[1])
    k = int(np.ceil(reach))
    return ((r < k) | (r >= shape[0] - k))[:, None] | ((c < k) | (c >= shape[1] - k))[None, :]


def mark_wall_bands(
    markers: np.ndarray,
    dark: np.ndarray,
    bubble_diameter: float,
    off_film: int,
    n: int,
    region: np.ndarray | None = None,
) -> tuple[int, list[tuple[float, float, int]]]:
    """Give each thick wall band of the image a marker of its own, labels ``n + 1 ... n + m``.

    Parameters
    ----------
    markers : (rows, cols) int32
        The bubbles' markers 1..n (0 elsewhere); changed in place where a wall band's marker goes (on pixels
        that hold no bubble's marker). A bubble's marker lying for :data:`SWALLOW_SHARE` or more on a band's core
        (the middle of a band wider than a bubble, read as interior) becomes the band's: its label is left
        without pixels, for the caller to drop.
    dark : (rows, cols) bool
        The dark pixels (darker than half the local film depth) inside the region of interest.
    bubble_diameter : float
        px of ``markers``.
    off_film : int
        px of ``markers``: dark pixels farther than this from a watershed line are liquid
        (:func:`analysis.reconstruction.cells.off_film_distance`). A wall's marker is its band eroded by
        this or :data:`MIN_DEPTH_D` bubble diameters, whichever is more; the rim left is flooded from both
        sides, so the cells along the wall hold about half of it.
    n : int
        The bubbles' markers.
    region : (rows, cols) bool, optional
        The region of interest (``dark`` is False outside it). A band found that the region's edge cuts goes
        on beyond it: its marker grows into the pixels that are as deep as its core only if those outside the
        region count as dark (by at most its depth), so it reaches the edge, as it reaches the frame's edge;
        what is a band is decided inside the region alone (a rectangle cutting a wall's grey band a few px from
        its edge makes none). Else the rim left along the edge, dark and unmarked, joined the cells at a corner
        of the band to the region's edge: a box of 40 px walls turned by 12 degrees, whose corners the region
        found cuts, lost the bubble in each cut corner (118, 119, 119 of 120 on three seeds).

    Returns
    -------
    m : int
        Wall bands marked.
    bands : list of (width, length, holes)
        Each band's core mean width and length (px) and the holes it encloses (for the report).
    """
    depth = max(int(off_film), int(np.ceil(MIN_DEPTH_D * bubble_diameter)))
    deep = dark if region is None or region.all() else dark | ~region  # (the band goes on beyond the region)
    # a pixel deeper than ``depth`` has the square of half-side depth / sqrt(2) around it dark: that cheap
    # erosion finds where to look (none in a foam without walls), the Euclidean distance decides there
    pre = _square_erode(dark, int(depth / np.sqrt(2.0)))
    rr, cc = np.flatnonzero(pre.any(axis=1)), np.flatnonzero(pre.any(axis=0))
    if rr.size == 0:
        return 0, []
    # a wall's core holds a straight segment MIN_LENGTH_D diameters long: the specks at films' junctions
    # (a 2048^2 frame of 5000 bubbles: 554 px in all) cannot; where no piece is that long (a foam without
    # walls), their boxes by runs say so without labelling the frame (the 2048^2 bench frame: this function
    # 0.048 -> 0.013 CPU s, scipy's label and find_objects 0.038 s against the boxes' 0.004 s)
    shortest = MIN_LENGTH_D * bubble_diameter - 2 * depth
    box = component_boxes(pre[rr[0] : rr[-1] + 1, cc[0] : cc[-1] + 1])
    if not (np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1]) >= shortest).any():
        return 0, []
    eight = np.ones((3, 3), bool)
    prelab, _ = ndimage.label(pre[rr[0] : rr[-1] + 1, cc[0] : cc[-1] + 1], structure=eight)
    del pre
    m, bands = 0, []
    sizes: np.ndarray | None = None  # the bubbles' markers' pixels, counted once a band holds some
    for j, psl in enumerate(ndimage.find_objects(prelab), start=1):
        if psl is None or np.hypot(psl[0].stop - psl[0].start, psl[1].stop - psl[1].start) < shortest:
            continue  # (as above)
        r0, r1 = max(0, rr[0] + psl[0].start - depth - 1), min(dark.shape[0], rr[0] + psl[0].stop + depth + 1)
        c0, c1 = max(0, cc[0] + psl[1].start - depth - 1), min(dark.shape[1], cc[0] + psl[1].stop + depth + 1)
        mine = np.zeros((r1 - r0, c1 - c0), bool)  # this component of the cheap erosion, in the window
        sub = prelab[max(0, r0 - rr[0]) : r1 - rr[0], max(0, c0 - cc[0]) : c1 - cc[0]] == j
        mine[
            max(0, rr[0] - r0) : max(0, rr[0] - r0) + sub.shape[0],
            max(0, cc[0] - c0) : max(0, cc[0] - c0) + sub.shape[1],
        ] = sub
        inner = distance_transform(dark[r0:r1, c0:c1]) > depth
        lab, _ = ndimage.label(inner & mine, structure=eight)
        # what is core only as if the band went on beyond the region's edge: an accepted band's marker grows into it
        grow = None if deep is dark else (distance_transform(deep[r0:r1, c0:c1]) > depth) & dark[r0:r1, c0:c1] & ~inner
        for i, sl in enumerate(ndimage.find_objects(lab), start=1):
            if sl is None:
                continue
            part = lab[sl] == i
            ok, width, length, holes = _is_band(np.pad(part, 1), bubble_diameter)
            # where the band runs out of the frame, its core's outline follows the frame's edge, not the band (a
            # turned box's corners cut off): read straight away from the edge, if most of the core lies there
            judged = part & ~_near_edge(dark.shape, (r0 + sl[0].start, c0 + sl[1].start), part.shape, width + depth)
            if judged.sum() < 0.5 * part.sum():
                judged = part
            if not ok or (judged & _straight(part, width, bubble_diameter)).sum() < MIN_STRAIGHT_SHARE * judged.sum():
                continue  # not straight: e.g. the liquid outline of a wet row of bubbles joined to a wall
            if grow is not None:  # (by as much as the core lacks there, its depth: not along the region's edge)
                core = lab == i
                full = core | (grow & (distance_transform(~core) <= depth + 1))
                sl = ndimage.find_objects(full.view(np.uint8))[0]
                part = full[sl]
            # the marker is the core: the band's rim, ``depth`` px, is flooded from both sides, its line in the
            # middle (a marker reaching nearer the band's edge made regions touch diagonally, without a line)
            win = markers[r0 + sl[0].start : r0 + sl[0].stop, c0 + sl[1].start : c0 + sl[1].stop]  # a view
            # a bubble's marker lying mostly on the core is the middle of a band wider than a bubble, which the
            # local decision read as interior: the band's (else the cells flooded from them in a 50 px wall
            # turned by 20 degrees, 50-130 px of liquid each, made a dry foam read as a wet one)
            held = win[part]
            held = held[(held > 0) & (held <= n)]
            swallowed = np.zeros(0, np.int64)
            if held.size:
                if sizes is None:
                    sizes = np.bincount(markers[(markers > 0) & (markers <= n)], minlength=n + 1)
                on = np.bincount(held, minlength=n + 1)
                swallowed = np.flatnonzero(on >= SWALLOW_SHARE * np.maximum(sizes, 1))
                swallowed = swallowed[swallowed > 0]
            part &= win == 0
            if not part.any() and not swallowed.size:
                continue
            m += 1
            win[part] = n + m
            if swallowed.size:
                lut = np.zeros(n + m + 1, bool)
                lut[swallowed] = True
                markers[lut[np.clip(markers, 0, n + m)]] = n + m
                if sizes is not None:
                    sizes[swallowed] = 0
            bands.append((width, length, holes))
    return m, bands
