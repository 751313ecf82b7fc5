"""Sliver-shaped markers along a wall: the strips of cells that a thin straight line cuts.

A wall drawn as a thin line across a foam (a box's side, the edge of a cell) cuts the cells it crosses:
those beyond it keep strips between the line and their films parallel to it, thin and elongated, of a
sliver's shape (:mod:`analysis.reconstruction.markers`). Their two bounding lines differ in depth (the
thin line against a film), as a gap between a film and its second image does
(:mod:`analysis.reconstruction.pairing`), so they counted as gaps and a few of them read a frame of single
films as doubled. What tells them from gaps is the length of the line beside them: a film, and the second
image along it, end at the film's junctions (half a bubble diameter or so) and the next film turns by 60
degrees, whereas a wall runs straight for several bubble diameters (:mod:`analysis.reconstruction.walls`).
:func:`beside_a_wall` looks, on each side of a sliver, for a straight dark line :data:`LENGTH_D` bubble
diameters long through the line that bounds it there, and wants one on one side only: a gap between a wall's
film and its second image has one on both.

Measured (markers of a sliver's shape not between two films, :func:`analysis.reconstruction.pairing.two_film_slivers`):
on four renders of a foam in a box drawn as a 1 px line (:func:`foamtesting.foam_in_a_box`; seeds 5-8, upright
and turned by 12 degrees) the 21 strips along the line score 0.87-1.0 (the share of the line's points that are
dark, :data:`MIN_DARK`); on the first three development frames (109-120 such markers each) 6-8 a frame score
over 0.85, most along their walls, 0-2 in the foam (x 60-720 px; their largest there 0.81-0.97). A line 4
bubble diameters long lost strips near the box's corners (0.74); a rise of a quarter of the depth
(:data:`RISE`) let 3-5 a frame pass in the development frames' foam, the darkness alone about 30% of their
slivers. Cost: 3-4 ms for 12-16 markers.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from analysis.reconstruction.pairing import principal_axes, profile_across
from analysis.reconstruction.sampling import bilinear

#: Length (bubble diameters) of the straight dark line beside a sliver on a wall: the wall's own line runs on
#: (:data:`analysis.reconstruction.walls.MIN_LENGTH` is 4), a film ends within about one.
LENGTH_D = 3.0

#: Least share of that line's points darker than halfway from the local gas level to the bounding line's depth.
MIN_DARK = 0.85

#: ... and brighter by this share of that depth at one film width (+1 px) across on one side at least: a line, not
#: a dark patch.
RISE = 0.5

#: Turns (degrees) of the line tried about the sliver's own axis, and its offsets (px) across it: a short
#: sliver's axis is a few degrees off the wall's, its bounding line a pixel off the darkest point found.
MAX_TURN_DEG, TURN_STEP_DEG = 8.0, 1.0
MAX_SHIFT_PX, SHIFT_STEP_PX = 1.0, 0.5


@njit(cache=True)
def _beside(
    g, sign, markers, ids, axes, reach, window, length, turns, shifts, aside, rise_share, min_dark
):  # pragma: no cover
    """Whether a dark straight line runs beside each of ``ids`` (see :func:`beside_a_wall`; numba); ``sign * g`` is
    the image with films dark."""
    rows, cols = markers.shape
    out = np.zeros(ids.size, np.bool_)
    half = 16.0 + reach
    ns = int(2 * half / 0.5) + 1
    vals = np.empty(ns)
    inm = np.zeros(ns, dtype=np.bool_)
    nu = int(length) + 1
    spare = nu - int(np.ceil(min_dark * nu))  # points off the line a line may have
    for k in range(ids.size):
        lab = ids[k]
        cr, cc, nr, nc = axes[k, 0], axes[k, 1], axes[k, 2], axes[k, 3]
        r0, r1 = max(0, int(cr) - window), min(rows, int(cr) + window + 1)
        c0, c1 = max(0, int(cc) - window), min(cols, int(cc) + window + 1)
        near = g[r0:r1:2, c0:c1:2].copy().ravel().astype(np.float64)
        gas = sign * np.percentile(sign * near, 90.0)
        # across the sliver through its centroid: its extent, and the darkest point beyond it on each side
        a, b = profile_across(g, sign, markers, lab, cr, cc, nr, nc, half, vals, inm)
        if a < 0:
            continue
        steps = int(2 * reach)
        found = np.zeros(2, np.bool_)
        for side in range(2):
            lo, hi = (max(0, a - steps), a + 1) if side == 0 else (b, min(ns, b + steps + 1))
            j = lo
            for i in range(lo, hi):
                if vals[i] < vals[j]:
                    j = i
            depth = gas - vals[j]
            if depth <= 0:
                continue
            level, rise = gas - 0.5 * depth, rise_share * depth
            s0 = -half + 0.5 * j
            for ti in range(turns.size):
                if found[side]:
                    break
                ct, st = np.cos(turns[ti]), np.sin(turns[ti])
                # the sliver's axis (-nc, nr) and its normal (nr, nc), turned by turns[ti]
                ar, ac = -nc * ct - nr * st, nr * ct - nc * st
                br, bc = ac, -ar
                for si in range(shifts.size):
                    if found[side]:
                        break
                    pr, pc = cr + (s0 + shifts[si]) * nr, cc + (s0 + shifts[si]) * nc
                    # the line from the sliver's centre forward, backward, or centred on it
                    for start in (-length, -0.5 * length, 0.0):
                        off = 0
                        for u in range(nu):
                            if off > spare:
                                break
                            t = start + u
                            rr, ci = pr + t * ar, pc + t * ac
                            if rr < 0 or rr > rows - 1 or ci < 0 or ci > cols - 1:
                                off = nu
                                break
                            v = sign * bilinear(g, ci, rr, True)
                            if v >= level:
                                off += 1
                                continue
                            # a line, not a dark patch: brighter beside it on one side at least
                            v1 = sign * bilinear(g, ci + aside * bc, rr + aside * br, True)
                            v2 = sign * bilinear(g, ci - aside * bc, rr - aside * br, True)
                            if max(v1, v2) < v + rise:
                                off += 1
                        if off <= spare:
                            found[side] = True
                            break
        # a wall on one side and a film on the other: a gap between a wall and its second image has two
        out[k] = found[0] != found[1]
    return out


def beside_a_wall(
    image: np.ndarray,
    markers: np.ndarray,
    ids: np.ndarray,
    moments: tuple[np.ndarray, np.ndarray],
    d: float,
    film_width: float,
    axes: np.ndarray | None = None,
    films: str = "dark",
) -> np.ndarray:
    """Which sliver-shaped markers (or cells) lie beside a long straight dark line (a wall), one bool per ``ids``.

    Across the sliver through its centroid, the darkest point within ``film_width + 4`` px of it on either
    side is its bounding line there. Through it, turned by up to :data:`MAX_TURN_DEG` about the sliver's
    axis and shifted by up to :data:`MAX_SHIFT_PX` across, a straight line :data:`LENGTH_D` bubble
    diameters long (from the sliver's centre forward, backward or centred) with at least :data:`MIN_DARK`
    of its points (1 px apart) darker than halfway from the local gas level (the upper decile within a
    bubble diameter) to that point's level, and darker by :data:`RISE` of that depth than the image one film
    width (+1 px) across on one side at least (a line, not a dark patch), is a wall beside it.

    Parameters
    ----------
    image, markers, ids, moments, d, film_width, axes
        As for :func:`analysis.reconstruction.pairing.two_film_slivers` (px of ``image``); ``markers`` may be
        flooded cells.
    films : {"dark", "bright"}
        The films' polarity in ``image`` ("bright" for the flooding levels, films high).

    Returns
    -------
    (k,) bool
    """
    ids = np.asarray(ids, dtype=np.int64)
    if ids.size == 0:
        return np.zeros(0, dtype=bool)
    if films not in ("dark", "bright"):
        raise ValueError(f"films must be 'dark' or 'bright', not {films!r}")
    g = np.ascontiguousarray(image)
    ax = principal_axes(ids, moments) if axes is None else axes
    turns = np.radians(np.arange(-MAX_TURN_DEG, MAX_TURN_DEG + 0.5 * TURN_STEP_DEG, TURN_STEP_DEG))
    turns = turns[np.argsort(np.abs(turns), kind="stable")]  # the sliver's own axis first
    shifts = np.arange(-MAX_SHIFT_PX, MAX_SHIFT_PX + 0.5 * SHIFT_STEP_PX, SHIFT_STEP_PX)
    shifts = shifts[np.argsort(np.abs(shifts), kind="stable")]
    return _beside(
        g,
        1.0 if films == "dark" else -1.0,
        np.ascontiguousarray(markers),
        ids,
        ax,
        float(film_width) + 4.0,
        max(2, int(round(d))),
        LENGTH_D * float(d),
        turns,
        shifts,
        float(film_width) + 1.0,
        RISE,
        MIN_DARK,
    )
