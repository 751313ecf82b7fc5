"""Vertices at acute junctions on the foam's rim: where the films' own arcs meet, not where their dark bands part.

Inside a dry foam every junction is a 120 degree one, and :func:`~analysis.reconstruction.vertexfit.refine_vertices`
places it within about 0.1 px. On the rim of a foam pinned in a box the outer films meet the box's line, and the
inner films meet them, at any angle: where two films meet at an angle theta, their dark bands (each ``w`` px wide)
run together into one band until their centre lines are about ``1.75 w`` apart, ``1.75 w / (2 sin(theta / 2))`` px
from the junction (10 px for 3 px films at 30 degrees). The watershed's branch point lies where the band parts,
the centre pixels inside the band lie on its middle line, not on either film, and the joint arc fit placed such a
vertex a median 0.45 px off at 80-100 degrees, 0.83 px at 60-80 and 1.82 px below 60 (0.13 px at 120).

:func:`rim_junctions` places each three-fold vertex on a film to the outside whose smallest angle between its films
is below :data:`ACUTE` again: the pixels of its films within the merged band (:data:`BAND` widths over
``2 sin(theta / 2)``, plus :data:`MARGIN` px) are left out and the vertex is fitted jointly with the arcs of its
films through their other ends, so it lies where the arcs drawn from the films' clear parts meet. A film to
the outside that is no single arc (round a box's corner, which gets its own vertex later,
:func:`~analysis.reconstruction.skeleton.extract_network`) is cut at its pixel farthest from its chord for the fit:
bent, its arc pulled the vertex beside the corner 1-2.5 px off. The angle is the one of the films' arcs fitted to
their pixels beyond :data:`FAR` widths of their ends, and the pixels left out follow it over :data:`ROUNDS`
rounds. A vertex moves only where its films' pixels beyond the band lie closer to their arcs through the new place
than through the old (:data:`GAIN`), onto its films' band (within a film width of their pixels), and where the arcs
fitted through it leave every vertex in their chords' order (two bubbles' outlines bent to half circles on a liquid
crossed at their cusp); the other vertices keep their places. The rim is the films along a box, a wall
or the space outside (:func:`outer_films`): a bubble cut by the frame's border meets its neighbours at 120 degrees
like any other, and its short films read angles of 50-100 degrees there (on the development frames 75 of 139 rim
vertices moved 0.3-6.7 px when they counted). What stays on the development frames is their foam's lower rim on
the liquid: there two bottom bubbles' outlines meet at 50-80 degrees and run together into the liquid's dark band,
and 7 of the 977 vertices of frame 1's test region move 0.4-5.3 px up the dark cusp between them, towards where
they meet as one film (its bubbles and corners the same).

Measured on renders of relaxed 120-bubble foams at 34 px per bubble (``tests/data/relaxed_foams`` and four more,
films 2-4 px, 6 pinned in a box and one free; the reconstruction's three-fold rim vertices by the smallest angle at
the true vertex, median error (90th percentile)): below 60 degrees 57 vertices 1.82 (4.54) -> 0.39 (1.41) px, 60-80
43 0.83 (1.15) -> 0.18 (0.43), 80-100 47 0.45 (0.75) -> 0.16 (0.31), 115-125 107 0.13 -> 0.13; the inner vertices
and the bubbles found the same. On 10 renders not tuned on (films 1-6 px, boxes turned by 15-45 degrees, 25 and
50 px per bubble, other noise seeds): 88 1.62 (5.22) -> 86 0.49 (2.15) px, 90 0.76 (1.18) -> 0.24 (0.53), 76 0.42
(0.82) -> 78 0.20 (0.48), 110 0.15 -> 110 0.15. The arc heights of the pinned foams 0.05-0.10 px median as before,
their 90th percentile 0.15-0.40 -> 0.14-0.30 px; the free foams' unchanged. The largest errors left are at
junctions below 30 degrees, whose bands run together over 5-20 px.

Cost on ``foam bench``'s 2048^2 frame of 5000 bubbles (its rim is the frame's border: 256 three-fold rim vertices,
246 of them moved; 1359 films and 25741 pixels in the problem): 39.7 -> 37.7 CPU ms in the reconstruction (one core,
medians of 5 frames, 4 runs interleaved; the function alone 39.7 -> 37.1 ms, medians of 7 calls, 3 runs). The
pixels' distances to their films' ends are computed once and anew each round only at the ends the last round
moved, and the rounds stop where one gives the last fit's acute vertices and pixels again (the same fit again; 3
of the 4 renders of the rim tests, free and pinned, stop 1-2 rounds early, the bench frame runs all 4). The four
joint fits are 13 ms of it, the frame 0.97-1.03 s either way (within the noise).
"""

from __future__ import annotations

import numpy as np

from analysis.reconstruction.vertexfit import _csr, _normal_blocks, arc_distance, joint_arc_fit

#: An excluded region along this many films or more is a wall (the development frames' cut bubbles: 9 at most;
#: a box's outside: 36-39 films at 120 bubbles).
WALL_FILMS = 12

#: A rim vertex whose smallest angle (degrees) between its films' arcs is below this is placed anew.
ACUTE = 100.0

#: The films' directions come from their pixels beyond this many film widths of both their ends.
FAR = 2.0

#: Two films' bands read as one until their centre lines are this many film widths apart (1.75 measured;
#: the margin below covers the rest).
BAND = 1.25

#: px added to the merged band's length.
MARGIN = 2.0

#: A film to the outside whose pixels lie further than this (px, RMS) from its arc is cut for the fit.
BENT = 1.0

#: Rounds of (angles, pixels left out, joint fit).
ROUNDS = 4

#: A vertex moves only where its films' pixels beyond the band lie closer to their arcs (RMS) by this factor.
GAIN = 1.0

#: Largest move (px) from the branch point; a vertex the fit moves further keeps its place.
MAX_MOVE = 8.0


def outer_films(film_pair: np.ndarray, excluded: np.ndarray | None) -> np.ndarray:
    """Which films (nf,) lie along a box, a wall or the space outside the foam: their other side is -1, or an
    ``excluded`` region along :data:`WALL_FILMS` films or more (a bubble cut by the frame's border is no wall: its
    films meet at Plateau's 120 degrees like any other)."""
    out = np.asarray((film_pair < 0).any(axis=1), dtype=bool)
    if excluded is not None and excluded.size and film_pair.size:
        r = np.clip(film_pair, 0, excluded.size - 1)
        along = np.bincount(film_pair[film_pair >= 0], minlength=excluded.size)[r]
        out |= ((film_pair >= 0) & excluded[r] & (along >= WALL_FILMS)).any(axis=1)
    return out


def _seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (px) of points ``p`` (n, 2) from the segment ``a``-``b``."""
    d = b - a
    t = np.clip(((p - a) @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
    return np.hypot(*(p - a - t[:, None] * d).T)


def _heights(xy: np.ndarray, ends: np.ndarray, pix: np.ndarray, owner: np.ndarray, steps: int = 1) -> np.ndarray:
    """Arc heights (px, positive to the right of ``u -> v``) of the films through their ends: ``steps`` Gauss-Newton
    steps of the curvature from the chord (one: the start of :func:`~analysis.reconstruction.vertexfit.joint_arc_fit`;
    four: as :func:`~analysis.reconstruction.skeleton.fit_arcs`, for films bent to half circles)."""
    nf = ends.shape[0]
    order, start = _csr(owner, nf)
    k = np.zeros(nf)
    for _ in range(steps):
        a, g = _normal_blocks(xy, ends, k, pix, order, start, 0.5, True)
        k = k - np.where(a[:, 4, 4] > 0, g[:, 4] / np.where(a[:, 4, 4] > 0, a[:, 4, 4], 1.0), 0.0)
    aa = 0.25 * ((xy[ends[:, 1]] - xy[ends[:, 0]]) ** 2).sum(axis=1)
    return -(aa * k) / (1.0 + np.sqrt(1.0 + aa * k * k))


def _three_fold(ends: np.ndarray, nv: int) -> tuple[np.ndarray, np.ndarray]:
    """The three-fold vertices (m,) and, for each, its three film ends (m, 3) as indices into the films' ends
    listed at u then at v (``ends[:, 0]``, then ``ends[:, 1]``), in film order."""
    vert = np.concatenate([ends[:, 0], ends[:, 1]])
    order = np.argsort(vert, kind="stable")
    fold = np.bincount(vert, minlength=nv)
    first = np.concatenate([[0], np.cumsum(fold)[:-1]])
    three = np.flatnonzero(fold == 3)
    return three, order[first[three, None] + np.arange(3)]


def _curvature(height: np.ndarray, aa: np.ndarray) -> np.ndarray:
    """Signed curvature (1/px) of arcs of ``height`` (px) over chords of squared half-length ``aa`` (px^2), the
    sign of :func:`~analysis.reconstruction.vertexfit.arc_distance`."""
    return 2.0 * height / np.where(np.abs(height * height - aa) > 1e-12, height * height - aa, -1e-12)


def smallest_angles(xy: np.ndarray, ends: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Per vertex (nv,), the smallest angle (degrees) between the tangents of its films' arcs; 180 unless three-fold.

    ``height`` (nf,) are the arc heights (px, positive to the right of ``u -> v``); a tangent turns from the chord
    towards the bulge by ``2 atan(2 h / c)``.
    """
    nv = xy.shape[0]
    d = xy[ends[:, 1]] - xy[ends[:, 0]]
    c = np.maximum(np.hypot(*d.T), 1e-9)
    t = d / c[:, None]
    n = np.column_stack([t[:, 1], -t[:, 0]])
    phi = 2.0 * np.arctan2(2.0 * height, c)
    cs, sn = np.cos(phi)[:, None], np.sin(phi)[:, None]
    tan = np.vstack([cs * t + sn * n, -cs * t + sn * n])  # at u, then at v, pointing along the film
    out = np.full(nv, 180.0)
    three, k = _three_fold(ends, nv)
    if three.size:
        tt = tan[k]  # (m, 3, 2)
        cos = np.stack([(tt[:, i] * tt[:, j]).sum(axis=1) for i, j in ((0, 1), (1, 2), (0, 2))], axis=1)
        out[three] = np.degrees(np.arccos(np.clip(cos.max(axis=1), -1.0, 1.0)))
    return out


def _cut_bent(xy, ends, pix, owner, films):
    """Each of ``films`` cut at its pixel farthest from its chord: new vertices appended to ``xy``, the second
    pieces appended to ``ends`` and their pixels given to them in ``owner`` (copies)."""
    order, start = _csr(owner, ends.shape[0])
    xy, ends, owner = list(xy), ends.copy(), owner.copy()
    new: list[list[int]] = []
    for f in films.tolist():
        idx = order[start[f] : start[f + 1]]
        if idx.size < 5:
            continue
        u, v = ends[f]
        a, b = xy[u], xy[v]
        pts = pix[idx]
        d = b - a
        c = max(float(np.hypot(*d)), 1e-9)
        off = np.abs((pts[:, 0] - a[0]) * d[1] - (pts[:, 1] - a[1]) * d[0]) / c
        k = int(np.argmax(np.hypot(*(pts - a).T) + np.hypot(*(pts - b).T) - c + off))
        w = len(xy)
        xy.append(pts[k].astype(float))
        second = _seg_dist(pts, pts[k], b) < _seg_dist(pts, a, pts[k])
        second[k] = False
        owner[idx[second]] = ends.shape[0] + len(new)
        new.append([w, int(v)])
        ends[f, 1] = w
    if new:
        ends = np.vstack([ends, np.array(new, dtype=ends.dtype)])
    return np.array(xy), ends, owner


def rim_junctions(
    xy: np.ndarray,
    vxy: np.ndarray,
    ends: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    outer: np.ndarray,
    film_width: float,
) -> np.ndarray:
    """Vertices (px) with the acute junctions on the rim placed where their films' arcs meet (module docstring).

    ``xy`` (nv, 2) are the vertices placed by :func:`~analysis.reconstruction.vertexfit.refine_vertices`, ``vxy``
    the branch-point centroids, ``ends`` (nf, 2) the films' vertices, ``pix`` (n, 2) the films' centre pixels and
    ``owner`` (n,) their films, ``outer`` (nf,) the films along the outside (:func:`outer_films`) and
    ``film_width`` (px) the films' width. Returns a copy of ``xy`` with the acute rim vertices moved.
    """
    nv = xy.shape[0]
    ends = np.asarray(ends, dtype=np.int64)
    owner = np.asarray(owner, dtype=np.int64)
    out = np.array(xy, dtype=np.float64)
    cand = np.zeros(nv, dtype=bool)
    cand[ends[outer].ravel()] = True
    cand &= np.bincount(ends.ravel(), minlength=nv) == 3
    if not cand.any() or owner.size == 0:
        return out
    # the problem is local: the films within three films of a three-fold rim vertex, and their pixels
    near, films = cand.copy(), cand[ends].any(axis=1)
    for _ in range(3):
        films = near[ends].any(axis=1)
        near[ends[films].ravel()] = True
    verts, sub = np.flatnonzero(near), np.flatnonzero(films)
    vmap = np.full(nv, -1, dtype=np.int64)
    vmap[verts] = np.arange(verts.size)
    fmap = np.full(ends.shape[0], -1, dtype=np.int64)
    fmap[sub] = np.arange(sub.size)
    sel = fmap[owner] >= 0
    pts = np.asarray(pix, dtype=np.float64)[sel]
    out[verts] = _place(out[verts], vxy[verts], vmap[ends[sub]], pts, fmap[owner[sel]], outer[sub], cand[verts],
                        max(float(film_width), 1.0))  # fmt: skip
    return out


def _place(xy, vxy, ends, pix, owner, outer, cand, w):
    """:func:`rim_junctions` on a problem of its own (vertices, films and pixels renumbered); ``cand`` marks the
    three-fold rim vertices, ``w`` is the film width (px)."""
    nv = xy.shape[0]
    # films along the outside that are no single arc, cut for the fit (their corners are put in later)
    h0 = _heights(xy, ends, pix, owner)
    c0 = np.hypot(*(xy[ends[:, 1]] - xy[ends[:, 0]]).T)
    aa = 0.25 * c0 * c0
    k0 = _curvature(h0, aa)
    res = arc_distance(xy[ends[owner, 0]], xy[ends[owner, 1]], k0[owner], pix)
    rms = np.sqrt(np.bincount(owner, res * res, ends.shape[0]) / np.maximum(np.bincount(owner, None, ends.shape[0]), 1))
    xy1, ends1, owner1 = _cut_bent(xy, ends, pix, owner, np.flatnonzero(outer & (rms > BENT)))
    n1 = xy1.shape[0]
    cand1 = np.concatenate([cand, np.zeros(n1 - nv, dtype=bool)])
    u, v = ends1[owner1, 0], ends1[owner1, 1]
    ru0, rv0 = np.hypot(*(pix - xy1[u]).T), np.hypot(*(pix - xy1[v]).T)
    d_end = np.minimum(ru0, rv0)
    acute = np.zeros(n1, dtype=bool)
    cur = xy1.copy()
    free = np.zeros(n1, dtype=bool)  # the vertices the last round moved: cur is xy1 at the others
    keep = np.ones(owner1.size, dtype=bool)
    last: tuple[np.ndarray, np.ndarray] | None = None  # the acute vertices and pixels kept of the last fit
    for _ in range(ROUNDS):
        far = keep & (d_end > FAR * w)
        ang = smallest_angles(cur, ends1, _heights(cur, ends1, pix[far], owner1[far]))
        acute |= (ang < ACUTE) & cand1
        if not acute.any():
            return xy
        # the merged band of each acute vertex: its films' pixels nearer it than their other end, within reach
        reach = np.where(acute, BAND * w / (2.0 * np.sin(np.radians(np.clip(ang, 15.0, 180.0)) / 2.0)) + MARGIN, -1.0)
        ru, rv = ru0.copy(), rv0.copy()  # anew only from the ends the last round moved (the same values)
        mu, mv = free[u], free[v]
        ru[mu] = np.hypot(*(pix[mu] - cur[u[mu]]).T)
        rv[mv] = np.hypot(*(pix[mv] - cur[v[mv]]).T)
        keep = ~(((ru <= rv) & (ru < reach[u])) | ((rv < ru) & (rv < reach[v])))
        # the same acute vertices and pixels as the last fit's: the same fit, and so every round after it
        if last is not None and np.array_equal(last[0], acute) and np.array_equal(last[1], keep):
            break
        last = (acute.copy(), keep)
        # the joint fit on the films within two films of the acute vertices and of the cut films' corners (the
        # rest hold the far ends), those free, the others tied to their places as by refine_vertices
        free = acute.copy()
        free[nv:] = True
        near = np.zeros(n1, dtype=bool)
        near[ends1[free[ends1].any(axis=1)].ravel()] = True
        sub = np.flatnonzero(near[ends1].any(axis=1))
        local = np.full(ends1.shape[0], -1, dtype=np.int64)
        local[sub] = np.arange(sub.size)
        sel = keep & (local[owner1] >= 0)
        tie = np.where(free, 1e-3, 0.05)
        new = joint_arc_fit(xy1, ends1[sub], pix[sel], local[owner1[sel]], prior=tie)
        bad = ~np.isfinite(new).all(axis=1)
        bad[:nv] |= np.hypot(*(new[:nv] - vxy).T) > MAX_MOVE
        new[bad] = xy1[bad]
        cur = np.where(free[:, None], new, xy1)
    # a vertex keeps its place unless its films' arcs through the new one fit their pixels beyond the band better
    better = _misfit(cur, ends1, pix[keep], owner1[keep]) < GAIN * _misfit(xy1, ends1, pix[keep], owner1[keep])
    # and only onto its films' dark band: within a film width of one of their centre pixels (the merged band's
    # pixels included), not into a bubble or across another film
    gap = np.full(n1, np.inf)
    np.minimum.at(gap, u, np.hypot(*(pix - cur[u]).T))
    np.minimum.at(gap, v, np.hypot(*(pix - cur[v]).T))
    move = np.flatnonzero((acute & better & (gap <= w))[:nv])
    # nor where the arcs through the new place (fitted to all their pixels, as the network's are) leave a vertex in
    # another order than their chords: two films would cross there (the strongly bent outlines of two bubbles
    # on a liquid, meeting in a cusp)
    if move.size:
        pos = xy1.copy()
        pos[move] = cur[move]
        crossed = _crossed(pos, ends1, _heights(pos, ends1, pix, owner1, 4))
        refused = np.zeros(n1, dtype=bool)
        refused[ends1[crossed[ends1].any(axis=1)].ravel()] = True
        move = move[~refused[move]]
    out = xy.copy()
    out[move] = cur[:nv][move]
    return out


def _crossed(xy: np.ndarray, ends: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Per vertex (nv,): whether the tangents of its three films' arcs go round it in another order than their chords
    (so two of them cross near it); False unless three-fold."""
    nv = xy.shape[0]
    d = xy[ends[:, 1]] - xy[ends[:, 0]]
    c = np.maximum(np.hypot(*d.T), 1e-9)
    base = np.arctan2(d[:, 1], d[:, 0])
    phi = 2.0 * np.arctan2(2.0 * height, c)  # towards the normal (t_y, -t_x): clockwise in (x, y)
    tan = np.concatenate([base - phi, base + np.pi + phi])
    chord = np.concatenate([base, base + np.pi])
    out = np.zeros(nv, dtype=bool)
    three, k = _three_fold(ends, nv)
    if three.size:

        def parity(a: np.ndarray) -> np.ndarray:  # of the permutation sorting three angles: their cyclic order
            o = np.argsort(np.mod(a, 2.0 * np.pi), axis=1)
            return ((o[:, 0] > o[:, 1]).astype(int) + (o[:, 0] > o[:, 2]) + (o[:, 1] > o[:, 2])) % 2

        out[three] = parity(tan[k]) != parity(chord[k])
    return out


def _misfit(xy, ends, pix, owner):
    """Per vertex, the RMS distance (px) of its films' pixels from the films' arcs through ``xy``."""
    nv, nf = xy.shape[0], ends.shape[0]
    h = _heights(xy, ends, pix, owner)
    aa = 0.25 * ((xy[ends[:, 1]] - xy[ends[:, 0]]) ** 2).sum(axis=1)
    k = _curvature(h, aa)
    r = arc_distance(xy[ends[owner, 0]], xy[ends[owner, 1]], k[owner], pix)
    ss, n = np.bincount(owner, r * r, nf), np.bincount(owner, None, nf)
    vs = np.bincount(ends.ravel(), np.repeat(ss, 2), nv)
    vn = np.bincount(ends.ravel(), np.repeat(n, 2), nv)
    return np.sqrt(vs / np.maximum(vn, 1.0))
