"""Walls in the film network: long straight lines, which films never make, and what lies beyond them.

By Plateau's laws the films of a dry foam meet three at a junction at 120 degrees; a film meets a
solid wall at 90 degrees, and the wall runs on straight through the junction. So a wall is a straight
line of the network (chains of watershed-line pixels between junctions) that runs for several bubble
diameters: a cell wall's edge, a container's side, the edge of a band. Found in three steps:

1. seeds (:func:`~analysis.reconstruction.wallseeds.straight_films`): lines whose directions at both ends
   continue straight into another line, within :data:`~analysis.reconstruction.wallseeds.STRAIGHT_DEG` of
   180 degrees;
2. lines (:func:`wall_lines`): collinear seeds gathered and fitted; then every line of the network
   lying along the fit (within :data:`LINE_TOL_PX` px or :data:`LINE_TOL_D` bubble diameters) is a
   piece of the wall whatever the angles at its junctions; pieces are joined across gaps of up to
   :data:`MAX_GAP` bubble diameters, and a run covering :data:`MIN_LENGTH` bubble diameters and
   :data:`MIN_SHARE` of its extent, its pieces along it (:data:`ALONG_DEG`), is a wall;
3. sides (:func:`find_walls`): the foam is on the side of a wall that faces the other walls (a
   container's sides face each other; not counted, those within :data:`MAX_GAP` bubble diameters of its
   line: the other edge of the same wall), or with a lone wall the side holding more of the cells.

A wall's pieces join no two bubbles into the mesh's cluster, and the cells beyond it (on its far side,
along it and up to :data:`MAX_GAP` bubble diameters past its ends: :func:`beyond_walls`) are not bubbles
(:func:`analysis.reconstruction.reconstruct.build_mesh`).

Measured, the development frames without a region of interest: walls read junction by junction (step 1
alone) left 1, 0, 0, 0, 0, 2, 0, 2, 8 false bubbles beyond the right-hand wall; now 0 on all nine. On
frames 8 and 9 films meet the wall from its two sides 7-9 px apart (frame 9: y 70-77 and 162-171): the
6 px piece between their junctions reads 20-23 degrees off straight on the pixel grid, which let the
band through; on frame 6 a 3 px piece kinks to a junction 2 px off the wall (22 and 42 degrees); on
frame 1 the pieces bow by a pixel (24-37 degrees at their ends) and wet bubbles' films run beside the
wall above the liquid (y 347-420), where no line lies on it: the wall's line is found above and below
that stretch and what lies beyond it is cut off. 2-5 walls a frame: x 41-45 (left), x 731-738 above
the wet row and 739-745 below it (the right-hand wall, 14 px out of plumb over the frame, bowed 1.5 px:
hence the 0.12 bubble diameter tolerance), x 760 (its outer edge). The foam's bubbles (481-488) and the
test region's counts unchanged; rejected, the films between the last dry row and the wet row of frame 9,
within 3 px of a line over 7 bubble diameters but their chords 12 degrees off it (walls' pieces 1-3).
A rendered relaxed foam in a box of 5-8 px dark walls with another foam's cells all round (more than
inside), upright or turned by 12 degrees: 255, 101 and 74 outside cells were in the mesh, now none, every
bubble inside found. The right halves of the development frames (x 400-768: the wall's two edges alone,
a bubble diameter apart) keep their 222-225 bubbles (7-27 if every other wall voted for the side).
Walls of 12 px and more (0.4 bubble diameters) made the bubbles along them the rim of a liquid pool
(:mod:`analysis.reconstruction.pools`), a quarter of the box's bubbles lost, or the frame read as a wet
foam: their dark bands are now regions of their own (:mod:`analysis.reconstruction.wallbands`), and the
lines along the bands' edges are the walls found here. A box drawn as a 1 px line on the outline of a foam
of 3 px films, with the other foam's films meeting it from outside: its junctions sit 1-2 px off the line,
on the side of the film meeting it there, so its pieces (8-40 px) zig-zag, their chords 5-14 degrees off
the side. Few pieces read as straight through both junctions and a seed's own chord misses the others: 1,
1, 2 and 1 of the four sides were found (four renders, upright and turned by 12 degrees). The lines
straight through a junction by their chords too, the seeds gathered along the line through two seeds'
midpoints (:func:`_seed_group`), and the pieces' chords read :data:`JUNCTION_SLACK` px straighter at each
end: 4, 3, 3 and 1 sides, the outside cells in the mesh 189, 57, 191, 103 -> 16, 20, 55, 103. The rest came
from the strips of the outside cells along the line, read as gaps between doubled films: their markers went
and the cells inside flooded across the line (its depth a third of a film's after the smoothing), which broke
the side. A strip beside a long straight line is no gap now (:mod:`analysis.reconstruction.strips`): 16, 55 -> 0 on
the upright renders of seeds 5 and 7 (dark and bright films), 30, 103 -> 0, 1 turned (seeds 6 with 70 px of outside
foam, and 8); still 20 on seed 6 turned with 50 px of outside foam (the smeared corners of the turned frame make
slivers of their own), and 27 and 16 on the upright renders of seeds 9 and 13, whose left side was found along its
lower 100-200 px only, 4 degrees off (its junctions 1-2 px off the line on alternate sides: the line fitted to a
few pieces, and the rest of the side beyond the tolerance). A wall found is now turned by up to
:data:`MAX_TURN_DEG` to the line along which the network covers the most (:func:`_best_turn`), where that covers a
bubble diameter more: 27, 16 -> 0; none outside on 24 of 25 renders of 1-3 px lines (seeds 5-14, upright and
turned, dark and bright films, whole frame and region found), the one above the 25th. It costs the 2048^2 bench
frame's mesh stage 0.071 -> 0.094 CPU s (whole steps of a degree first, then quarter steps). On the development
frames the outer edge of the right-hand wall (x 760) is found straighter and longer (frame 3: 150 + 199 px -> 481
px; frame 5: one line 1 degree off -> two along x 760-761), their bubbles the same; a turned line mostly along a
wall found already is no new wall (the left-hand wall's two edges, 5 px apart, made a diagonal one).
A frame mirrored with its empty margins (four copies of a render, empty strips 60-80 px wide between them)
has each copy's straight outline as walls; voted by the other walls, the side of those facing a strip was
the other copy, every cell was beyond some wall and the frame was refused: a wall with no cells along it on
one side (:data:`EMPTY_SIDE`) now faces an empty region, its foam is on the other side and nothing beyond it
is cut off (1024^2, 4 x 300 bubbles: refused -> the 300 of one copy, the mesh being one foam; 2048^2, 4 x
1250: refused -> 1250).
Cost on the 2048^2 bench frame (15,000 lines, 309 seeds, 4 walls): 13.5 ms, the seeds 1.5 ms of it
(numba; 13 ms in numpy before).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.reconstruction.wallseeds import STRAIGHT_DEG as STRAIGHT_DEG
from analysis.reconstruction.wallseeds import straight_films as straight_films

#: Shortest wall (bubble diameters): a straight run of the network's lines covering at least this length (gaps
#: not counted) is a wall.
MIN_LENGTH = 4.0
#: Longest gap (bubble diameters) bridged along a wall's line.
MAX_GAP = 2.0
#: Least length (bubble diameters) the lines straight through their junctions must cover along a line for
#: it to be tried as a wall.
MIN_SEEDS = 1.0
#: Least share of a wall's extent its lines cover.
MIN_SHARE = 0.6
#: Largest angle (degrees) between a wall's line and the chords of its pieces (their median, weighted by length):
#: a wall is straight piece by piece, whereas a chain of films lying along a line within the tolerance
#: zig-zags (the films between the last dry row and the wet row of the development frames: 12 degrees;
#: their walls 1-3 degrees).
ALONG_DEG = 5.0
#: Distance (px) a junction on a wall may sit off its line, towards the film meeting it there: the chords of a
#: wall's pieces are read this much straighter at each end.
JUNCTION_SLACK = 1.0
#: Largest distance (px, and at least this share of a bubble diameter) of a line's pixels from a wall's line
#: for it to be a piece of that wall.
LINE_TOL_PX, LINE_TOL_D = 2.0, 0.12


@dataclass
class Walls:
    """The walls of a film network.

    Attributes
    ----------
    films : (nf,) bool
        The network's lines that are pieces of a wall (lying along a wall's line). A line straight
        through both its junctions (:func:`straight_films`) that no wall's line runs along is a film
        straight by chance (the film between a bubble and a thin small bubble on the cluster's edge,
        an arc of the bubble's outline): it joins its two bubbles.
    lines : (m, 6) float
        One row per wall: a point on its line ``(cx, cy)`` (px), its unit direction ``(tx, ty)``, and the
        extent ``(lo, hi)`` (px along the direction from the point) its pieces cover, gaps included.
    foam_side : (m,) float
        +1 or -1: the side of each wall that holds the foam, along the normal ``(-ty, tx)``.
    faces_empty : (m,) bool
        Walls whose other side holds no cells along them: a foam's edge facing an empty region. Nothing
        beyond them is cut off (:func:`beyond_walls`): what lies past the empty region (another foam, as in a
        mirrored frame) is joined to this foam by no film.
    """

    films: np.ndarray
    lines: np.ndarray
    foam_side: np.ndarray
    faces_empty: np.ndarray


def _fit(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The total-least-squares line through the points ``p``: its centroid and unit direction."""
    c = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - c, full_matrices=False)
    return c, vt[0]


def _ranges(start: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The indices ``start[i] ... start[i] + n[i] - 1`` of every ``i``, concatenated, and where each run begins."""
    off = np.concatenate([[0], np.cumsum(n)[:-1]]).astype(np.int64)
    return np.repeat(start - off, n) + np.arange(int(n.sum())), off


def _chains(pix_offsets: np.ndarray, films: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pixel indices of the chains of ``films``, and the position in ``films`` of each."""
    n = pix_offsets[films + 1] - pix_offsets[films]
    return _ranges(pix_offsets[films], n)[0], np.repeat(np.arange(films.size), n)


def _pieces(
    c: np.ndarray,
    t: np.ndarray,
    vertex_xy: np.ndarray,
    film_ends: np.ndarray,
    pix_offsets: np.ndarray,
    pix_xy: np.ndarray,
    tol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The lines of the network along the line through ``c`` with direction ``t``: both junctions and every
    pixel of the chain within ``tol`` px of it, and longer along it than across. Returns the lines and the
    extent of each along it, ``lo`` and ``hi`` (px from ``c``)."""
    nrm = np.array([-t[1], t[0]])
    near = np.abs((vertex_xy[:, 0] - c[0]) * nrm[0] + (vertex_xy[:, 1] - c[1]) * nrm[1]) <= tol
    cand = np.flatnonzero(near[film_ends[:, 0]] & near[film_ends[:, 1]])
    ends = vertex_xy[film_ends[cand]] - c  # (k, 2, 2)
    ea, ee = ends @ t, ends @ nrm
    lo, hi, elo, ehi = ea.min(axis=1), ea.max(axis=1), ee.min(axis=1), ee.max(axis=1)
    pix, who = _chains(pix_offsets, cand)
    pa, pe = (pix_xy[pix] - c) @ t, (pix_xy[pix] - c) @ nrm
    np.minimum.at(lo, who, pa)
    np.maximum.at(hi, who, pa)
    np.minimum.at(elo, who, pe)
    np.maximum.at(ehi, who, pe)
    ok = (np.maximum(-elo, ehi) <= tol) & (hi - lo >= ehi - elo)
    return cand[ok], lo[ok], hi[ok]


def _runs_along(lo: np.ndarray, hi: np.ndarray, gap: float) -> list[tuple[np.ndarray, float, float, float]]:
    """The intervals ``[lo, hi]`` joined into runs across gaps up to ``gap``: each run's members (indices), its
    extent and the length its intervals cover."""
    order = np.argsort(lo, kind="stable")
    runs: list[tuple[np.ndarray, float, float, float]] = []
    cur: list[int] = []
    end, covered, start = -np.inf, 0.0, 0.0
    for i in order:
        if cur and lo[i] > end + gap:
            runs.append((np.array(cur), start, end, covered))
            cur = []
        if not cur:
            start, end, covered = float(lo[i]), float(lo[i]), 0.0
        covered += max(0.0, float(hi[i]) - max(float(lo[i]), end))
        end = max(end, float(hi[i]))
        cur.append(int(i))
    if cur:
        runs.append((np.array(cur), start, end, covered))
    return runs


def _weighted_median(x: np.ndarray, w: np.ndarray) -> float:
    """The median of ``x`` weighted by ``w`` (inf for no weight)."""
    o = np.argsort(x)
    cw = np.cumsum(w[o])
    if cw.size == 0 or cw[-1] <= 0:
        return float("inf")
    return float(x[o][np.searchsorted(cw, 0.5 * cw[-1])])


def _gather(
    c: np.ndarray,
    t: np.ndarray,
    ends: np.ndarray,
    first: np.ndarray,
    last: np.ndarray,
    pts: np.ndarray,
    free: np.ndarray,
    tol: float,
) -> np.ndarray:
    """The ``free`` seeds whose ends (``ends``, (k, 2, 2)) and pixels (``pts[first[i]:last[i]]``) all lie within ``tol``
    px of the line through ``c`` with unit direction ``t``."""
    nrm = np.array([-t[1], t[0]])
    near = np.flatnonzero((np.abs((ends - c) @ nrm).max(axis=1) <= tol) & free)
    if near.size == 0:
        return near
    at, off = _ranges(first[near], last[near] - first[near])
    far = np.maximum.reduceat(np.abs((pts[at] - c) @ nrm), off)
    return near[far <= tol]


def _seed_group(
    s: int,
    ends: np.ndarray,
    first: np.ndarray,
    last: np.ndarray,
    pts: np.ndarray,
    free: np.ndarray,
    tol: float,
    reach: float,
) -> np.ndarray:
    """The seeds gathered by seed ``s``: those along its chord (:func:`_gather`), or, where more of them lie along it,
    along the line through its midpoint and another free seed's within ``reach`` px, both chords within
    :data:`STRAIGHT_DEG` of that line. A thin wall's junctions sit a pixel or two off its line, on the side of the
    film meeting it, so a short piece's chord is several degrees off the wall (2 px over 15 px: 8 degrees) and
    misses the other pieces; the line through two pieces' midpoints, tens of px apart, does not."""
    mids, chord = ends.mean(axis=1), ends[:, 1] - ends[:, 0]
    unit = chord / np.maximum(np.hypot(chord[:, 0], chord[:, 1]), 1e-12)[:, None]
    best = _gather(mids[s], unit[s], ends, first, last, pts, free, tol)
    size = int((last[best] - first[best]).sum())
    cos = np.cos(np.radians(STRAIGHT_DEG))
    sep = mids - mids[s]
    dist = np.hypot(sep[:, 0], sep[:, 1])
    for j in np.flatnonzero(free & (dist <= reach) & (dist > 0) & (np.abs(unit @ unit[s]) >= cos)):
        u = sep[j] / dist[j]
        if abs(float(u @ unit[s])) < cos or abs(float(u @ unit[j])) < cos:
            continue
        grp = _gather(mids[s], u, ends, first, last, pts, free, tol)
        n = int((last[grp] - first[grp]).sum())
        if n > size:
            best, size = grp, n
    return np.union1d(best, [s])


#: Turns (degrees) of a wall's fitted line tried about its centre, in steps of :data:`TURN_STEP_DEG`, for the line
#: along which the network's lines cover the most: a thin wall's junctions sit 1-2 px off it on alternate sides, so
#: a line fitted to a few of its pieces can be several degrees off and miss the rest of the wall beyond the
#: tolerance.
MAX_TURN_DEG, TURN_STEP_DEG = 5.0, 0.25


def _best_turn(
    c: np.ndarray,
    t: np.ndarray,
    lo: float,
    hi: float,
    net: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    tol: float,
    reach: float,
) -> tuple[np.ndarray, np.ndarray] | None:
    """The line, turned by up to :data:`MAX_TURN_DEG` about ``c`` from the direction ``t`` and shifted across (to
    the offset holding the most junctions within ``tol`` px), along which the network's lines (``net``: vertex_xy,
    film_ends, pix_offsets, pix_xy) within ``tol`` cover the most length, over the extent ``lo .. hi`` (px along
    ``t`` from ``c``) continued by ``reach`` px; its point and direction, or None where the line through ``c``
    along ``t`` covers nearly as much (less than half ``reach`` less: a bubble diameter)."""
    vertex_xy, film_ends, pix_offsets, pix_xy = net
    nrm = np.array([-t[1], t[0]])
    p = vertex_xy - c
    a, e = p @ t, p @ nrm
    far = max(abs(lo), abs(hi)) + reach
    band = (a >= lo - reach) & (a <= hi + reach) & (np.abs(e) <= tol + far * np.sin(np.radians(MAX_TURN_DEG)))
    if band.sum() < 2:
        return None
    films = np.flatnonzero(band[film_ends[:, 0]] & band[film_ends[:, 1]])
    q = p[band]
    # the lines in the band, with their pixel chains, for _pieces to search
    n = pix_offsets[films + 1] - pix_offsets[films]
    sub_pix = pix_xy[_ranges(pix_offsets[films], n)[0]]
    sub_off = np.concatenate([[0], np.cumsum(n)]).astype(np.int64)
    at = np.flatnonzero(band)
    local = np.full(vertex_xy.shape[0], -1, dtype=np.int64)
    local[at] = np.arange(at.size)
    sub_xy, sub_ends = vertex_xy[at], local[film_ends[films]]  # the band's junctions alone, for speed

    def covered(th: float) -> tuple[float, np.ndarray, np.ndarray]:
        tt = np.array([np.cos(th) * t[0] - np.sin(th) * t[1], np.sin(th) * t[0] + np.cos(th) * t[1]])
        nn = np.array([-tt[1], tt[0]])
        off = np.sort(q @ nn)
        cnt = np.searchsorted(off, off + 2.0 * tol, side="right") - np.arange(off.size)
        j = int(np.argmax(cnt))
        cc = c + 0.5 * (off[j] + off[j + cnt[j] - 1]) * nn
        _, lo_, hi_ = _pieces(cc, tt, sub_xy, sub_ends, sub_off, sub_pix, tol)
        return max((r[3] for r in _runs_along(lo_, hi_, reach)), default=0.0), cc, tt

    _, lo0, hi0 = _pieces(c, t, sub_xy, sub_ends, sub_off, sub_pix, tol)
    base = max((r[3] for r in _runs_along(lo0, hi0, reach)), default=0.0)
    # whole steps first, then the quarter steps about the best of them
    step = np.radians(TURN_STEP_DEG)
    coarse = [covered(th) for th in np.radians(np.arange(-MAX_TURN_DEG, MAX_TURN_DEG + 0.5, 1.0))]
    k = int(np.argmax([r[0] for r in coarse]))
    th0 = np.radians(-MAX_TURN_DEG + k)
    fine = [covered(th0 + i * step) for i in (-3, -2, -1, 1, 2, 3)]
    cov, cc, tt = max([coarse[k], *fine], key=lambda r: r[0])
    return (cc, tt) if cov > base + 0.5 * reach else None  # (a bubble diameter more)


def _accepted(
    c: np.ndarray,
    t: np.ndarray,
    net: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    pieces: np.ndarray,
    tol: float,
    d: float,
) -> list[tuple[np.ndarray, float, bool, float, float]]:
    """The runs of the network's lines along the line through ``c`` with direction ``t`` that are walls (see
    :func:`wall_lines`): each run's lines, the length it covers, whether most of its length is already ``pieces`` of
    a wall, and its extent ``(a, b)`` (px along ``t`` from ``c``)."""
    vertex_xy, film_ends, pix_offsets, pix_xy = net
    got, lo, hi = _pieces(c, t, vertex_xy, film_ends, pix_offsets, pix_xy, tol)
    chord = vertex_xy[film_ends[got, 1]] - vertex_xy[film_ends[got, 0]]
    length = np.hypot(chord[:, 0], chord[:, 1])
    across = np.maximum(np.abs(chord @ np.array([-t[1], t[0]])) - 2.0 * JUNCTION_SLACK, 0.0)
    ang = np.degrees(np.arcsin(np.minimum(1.0, across / np.maximum(length, 1e-9))))
    out = []
    for run, a, b, covered in _runs_along(lo, hi, MAX_GAP * d):
        along = _weighted_median(ang[run], length[run]) <= ALONG_DEG
        if along and covered >= MIN_LENGTH * d and covered >= MIN_SHARE * (b - a):
            known = length[run][pieces[got[run]]].sum() >= 0.5 * length[run].sum()
            out.append((got[run], covered, bool(known), a, b))
    return out


def wall_lines(
    vertex_xy: np.ndarray,
    film_ends: np.ndarray,
    pix_offsets: np.ndarray,
    pix_xy: np.ndarray,
    seeds: np.ndarray,
    bubble_diameter: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The walls: long straight runs of the network's lines, started from the ``seeds`` (lines straight
    through their junctions).

    Seeds are taken longest first; each gathers the others whose pixels all lie within the tolerance
    (:data:`LINE_TOL_PX`, :data:`LINE_TOL_D`) of its chord's line or of the line through its midpoint and
    another seed's (:func:`_seed_group`), refitted to the pixels gathered. Then every line
    of the network along that line (:func:`_pieces`) is gathered, whatever the angles at its junctions, and
    the line refitted to them (two rounds). The pieces are joined into runs across gaps of up to
    :data:`MAX_GAP` bubble diameters; a run holding a seed, covering at least :data:`MIN_LENGTH` bubble
    diameters and :data:`MIN_SHARE` of its extent, its pieces' chords (less :data:`JUNCTION_SLACK` px at each
    end) along it, is a wall.

    Returns
    -------
    lines : (m, 6) float
        As :attr:`Walls.lines`.
    pieces : (nf,) bool
        The network's lines that are pieces of these walls.
    """
    nf = film_ends.shape[0]
    pieces = np.zeros(nf, dtype=bool)
    idx = np.flatnonzero(seeds & (pix_offsets[1:] - pix_offsets[:-1] > 1))
    if idx.size == 0:
        return np.zeros((0, 6)), pieces
    pix, owner = _chains(pix_offsets, idx)
    pts = pix_xy[pix]
    first = np.concatenate([[0], np.flatnonzero(np.diff(owner)) + 1])
    last = np.r_[first[1:], owner.size]
    ends = vertex_xy[film_ends[idx]]  # (k, 2, 2)
    tol = max(LINE_TOL_PX, LINE_TOL_D * bubble_diameter)
    free = np.ones(idx.size, dtype=bool)
    reach = MIN_LENGTH * bubble_diameter
    lines = []
    for s in np.argsort(first - last, kind="stable"):
        if not free[s]:
            continue
        free[s] = False
        grp = _seed_group(s, ends, first, last, pts, free, tol, reach)
        if grp.size == 1 and last[s] - first[s] < MIN_SEEDS * bubble_diameter:
            continue  # a lone short seed (its pixels cover less than their number)
        sel = pts[np.isin(owner, grp)]
        c, t = _fit(sel)
        free[grp] = False
        if np.unique(np.floor((sel - c) @ t)).size < MIN_SEEDS * bubble_diameter:
            continue  # straight through a junction or two by chance, as films in a foam are now and then
        for _ in range(2):
            got, lo, hi = _pieces(c, t, vertex_xy, film_ends, pix_offsets, pix_xy, tol)
            if got.size == 0:
                break
            pp, _ = _chains(pix_offsets, got)
            c, t = _fit(np.vstack([pix_xy[pp], vertex_xy[film_ends[got]].reshape(-1, 2)]))
        net = (vertex_xy, film_ends, pix_offsets, pix_xy)
        found = _accepted(c, t, net, pieces, tol, bubble_diameter) if got.size else []
        reach_gap = MAX_GAP * bubble_diameter
        # a wall fitted to a few of its pieces, turned to the line along which the network covers the most (not a
        # line that is no wall: turned, a chain of films across it made a wall a degree off it)
        turned = _best_turn(c, t, float(lo.min()), float(hi.max()), net, tol, reach_gap) if found else None
        if turned is not None:
            got, _, _ = _pieces(*turned, vertex_xy, film_ends, pix_offsets, pix_xy, tol)
            if got.size:
                pp, _ = _chains(pix_offsets, got)
                ct = _fit(np.vstack([pix_xy[pp], vertex_xy[film_ends[got]].reshape(-1, 2)]))
                # a turned line mostly along a wall found already (across its two edges) is no new wall
                other = [r for r in _accepted(*ct, net, pieces, tol, bubble_diameter) if not r[2]]
                if sum(r[1] for r in other) > sum(r[1] for r in found):
                    found, (c, t) = other, ct
        got, lo, hi = _pieces(c, t, vertex_xy, film_ends, pix_offsets, pix_xy, tol)
        free[np.isin(idx, got)] = False
        for run, _, _, a, b in found:
            lines.append([c[0], c[1], t[0], t[1], a, b])
            pieces[run] = True
    return np.array(lines).reshape(-1, 6), pieces


#: Largest share of the cells' area along a wall (within :data:`MAX_GAP` bubble diameters of it) on its emptier side
#: for that side to be empty: the wall is the edge of a foam facing no foam, and the foam is on its other side.
EMPTY_SIDE = 0.05


def _foam_side(
    lines: np.ndarray, cell_xy: np.ndarray, cell_area: np.ndarray, bubble_diameter: float
) -> tuple[np.ndarray, np.ndarray]:
    """The side of each wall holding the foam (+1 or -1 along its normal), and whether its other side is empty.

    A wall with no more than :data:`EMPTY_SIDE` of the cells' area (``cell_xy``, px; ``cell_area``, px^2) along
    it, within :data:`MAX_GAP` bubble diameters, on one side is a foam's edge facing an empty region: the foam
    is on its other side. Otherwise the side the other walls are on, as the walls of a container face each other
    (weighted by their lengths; walls within :data:`MAX_GAP` bubble diameters of its line do not count: its
    other pieces, the other edge of the same wall); where that does not decide, the side holding more of the
    cells' area."""
    m = lines.shape[0]
    side = np.ones(m)
    empty = np.zeros(m, dtype=bool)
    mid = lines[:, :2] + lines[:, 2:4] * (0.5 * (lines[:, 4] + lines[:, 5]))[:, None]
    length = lines[:, 5] - lines[:, 4]
    for i in range(m):
        c, t = lines[i, :2], lines[i, 2:4]
        nrm = np.array([-t[1], t[0]])
        # a foam's edge facing an empty region (no cells along it on one side) holds the foam on the other
        a, s = (cell_xy - c) @ t, (cell_xy - c) @ nrm
        reach = MAX_GAP * bubble_diameter  # as far along as beyond_walls cuts off
        along = (a >= lines[i, 4] - reach) & (a <= lines[i, 5] + reach) & (np.abs(s) <= reach)
        pos, neg = float(cell_area[along & (s > 0)].sum()), float(cell_area[along & (s < 0)].sum())
        if min(pos, neg) <= EMPTY_SIDE * max(pos, neg) and max(pos, neg) > 0:
            side[i], empty[i] = (1.0 if pos > neg else -1.0), True
            continue
        d = (np.delete(mid, i, axis=0) - c) @ nrm
        vote = float(np.sum(np.sign(d) * np.delete(length, i) * (np.abs(d) > MAX_GAP * bubble_diameter)))
        if vote == 0.0:
            s = (cell_xy - c) @ nrm
            vote = float(cell_area[s > 0].sum() - cell_area[s < 0].sum())
        side[i] = 1.0 if vote >= 0.0 else -1.0
    return side, empty


def find_walls(
    vertex_xy: np.ndarray,
    film_ends: np.ndarray,
    pix_offsets: np.ndarray,
    pix_xy: np.ndarray,
    bubble_diameter: float,
    cell_xy: np.ndarray,
    cell_area: np.ndarray,
) -> Walls:
    """The walls of a film network: long straight lines, their pieces, and the side of each that holds the foam.

    Films meet at 120 degrees, so a chain of the network's lines that runs straight for
    :data:`MIN_LENGTH` bubble diameters is no chain of films: it is a wall (a container's side, a wall's
    edge). It is found from its lines straight through their junctions (:func:`straight_films`), and
    then holds every line of the network along it (:func:`wall_lines`), whatever the angles at its
    junctions: a short piece between two films meeting the wall from its two sides a few px apart, or a
    piece bowed by a pixel, reads 20-40 degrees off straight on the pixel grid.

    Parameters
    ----------
    vertex_xy, film_ends, pix_offsets, pix_xy
        The network, as in :func:`straight_films`.
    bubble_diameter : float
        px.
    cell_xy : (k, 2) float, cell_area : (k,) float
        Centroids (px) and areas (px^2) of the candidate bubbles, for the foam's side of a lone wall.

    Returns
    -------
    Walls
    """
    seeds = straight_films(vertex_xy, film_ends, pix_offsets, pix_xy, bubble_diameter)
    lines, pieces = wall_lines(vertex_xy, film_ends, pix_offsets, pix_xy, seeds, bubble_diameter)
    side, empty = _foam_side(lines, cell_xy, cell_area, bubble_diameter)
    return Walls(pieces, lines, side, empty)


def beyond_walls(walls: Walls, xy: np.ndarray, reach: float) -> np.ndarray:
    """Which of the points ``xy`` ((k, 2), px) lie beyond a wall: on its far side from the foam, along its
    extent continued by ``reach`` px at both ends (a wall's line continues over a gap it would bridge, so
    :data:`MAX_GAP` bubble diameters).

    Returns
    -------
    (k,) bool
    """
    out = np.zeros(xy.shape[0], dtype=bool)
    for (cx, cy, tx, ty, lo, hi), side, empty in zip(walls.lines, walls.foam_side, walls.faces_empty, strict=True):
        if empty:
            continue
        d = xy - np.array([cx, cy])
        a = d @ np.array([tx, ty])
        out |= (side * (d @ np.array([-ty, tx])) < 0.0) & (a >= lo - reach) & (a <= hi + reach)
    return out
