"""From the one-pixel watershed skeleton to vertices and films (SI "Vertex/Edge Identification").

Every skeleton pixel is classified by its 3x3 neighbourhood: a pixel that sees
exactly two regions lies on the film between them; one that sees three or more
lies at a vertex (branch point). Touching branch pixels form one vertex, placed
at their centroid; a vertex where four or more films meet (a T1 in progress, or
two vertices closer than the film width) is recognised and split into
three-fold vertices joined by a zero-length film between the two closest
opposite bubbles, as the mesh has three-fold vertices only
(:mod:`analysis.reconstruction.junctions`). The pixels of a film
form its chain between its two vertices; each film is fitted both as a straight
chord and as a circular arc through its two vertices (signed arc height,
curvature and RMS residuals). Coordinates are pixels, x = column, y = row.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy import ndimage

from analysis.reconstruction.components import _root, _union
from analysis.reconstruction.filmcentre import SecondImage, centre_lines
from analysis.reconstruction.junctions import split_junctions
from analysis.reconstruction.rimjunctions import _seg_dist, outer_films, rim_junctions
from analysis.reconstruction.segmentation import LINE, OUTSIDE
from analysis.reconstruction.vertexfit import _csr, refine_vertices

_NONE = np.iinfo(np.int64).max


@dataclass
class Network:
    """The film network of one frame.

    Attributes
    ----------
    vertex_xy : (nv, 2) float
        Vertex positions (px).
    vertex_labels : (nv, 8) int64
        The regions meeting at each vertex (sorted, padded with a large sentinel; -1 = outside).
    vertex_fold : (nv,) int
        How many films met at the branch point before splitting (4 = a four-fold junction).
    film_pair : (nf, 2) int64
        The two regions a film separates (sorted).
    film_ends : (nf, 2) int64
        Its two vertices ``u, v``.
    pix_offsets : (nf + 1,) int64, pix_xy : (n, 2) float
        The film's pixel chain ``pix_xy[pix_offsets[f]:pix_offsets[f+1]]``, ordered from u to v.
    chord, height, curvature : (nf,) float
        Chord length (px); arc height (px), positive bulging to the right of ``u -> v``
        (x right, y down: to the right as seen on the screen turned upside down, i.e. the
        mesh convention in these coordinates); signed curvature 2 sin(theta)/c (1/px).
    arc_residual, chord_residual : (nf,) float
        RMS distance (px) of the chain pixels from the fitted arc and from the chord.
    bad_labels : set of int
        Regions whose boundary could not be read as one closed chain of films.
    uncertain : set of (int, int)
        Region pairs whose contact is below the resolution: opposite regions at a four-fold
        vertex (one pair got the zero-length film, the other did not; either may be true).
    second_image : SecondImage or None
        The second image of the frame's films (:mod:`~analysis.reconstruction.filmcentre`); None: they show once.
    """

    vertex_xy: np.ndarray
    vertex_labels: np.ndarray
    vertex_fold: np.ndarray
    film_pair: np.ndarray
    film_ends: np.ndarray
    pix_offsets: np.ndarray
    pix_xy: np.ndarray
    chord: np.ndarray
    height: np.ndarray
    curvature: np.ndarray
    arc_residual: np.ndarray
    chord_residual: np.ndarray
    bad_labels: set[int] = field(default_factory=set)
    uncertain: set[tuple[int, int]] = field(default_factory=set)
    second_image: SecondImage | None = None

    @property
    def n_four_fold(self) -> int:
        """Number of branch points where four or more films met."""
        return int((self.vertex_fold >= 4).sum())


@njit(cache=True)
def _insert_sorted(buf, m, v):  # pragma: no cover - numba
    """Insert ``v`` into the sorted ``buf[:m]`` unless it is there; returns the new count."""
    for j in range(m):
        if buf[j] == v:
            return m
    j = m
    while j > 0 and buf[j - 1] > v:
        buf[j] = buf[j - 1]
        j -= 1
    buf[j] = v
    return m + 1


@njit(cache=True)
def _block_regions(lab, line, r, c, buf, m):  # pragma: no cover - numba
    """Regions around a 2x2 block of line pixels holding ``(r, c)`` (its 4x4 window, sorted into ``buf``) when
    they are three or more (a junction without a pixel of its own); else ``m`` with ``buf`` unchanged."""
    rows, cols = lab.shape
    tmp = np.empty(8, np.int64)
    for r0 in range(r - 1, r + 1):
        for c0 in range(c - 1, c + 1):
            if r0 < 1 or c0 < 1 or r0 + 2 >= rows or c0 + 2 >= cols:
                continue
            if lab[r0, c0] != line or lab[r0 + 1, c0] != line or lab[r0, c0 + 1] != line or lab[r0 + 1, c0 + 1] != line:
                continue
            n = 0
            for rr in range(r0 - 1, r0 + 3):
                for cc in range(c0 - 1, c0 + 3):
                    v = lab[rr, cc]
                    if v != line and n < 8:
                        n = _insert_sorted(tmp, n, v)
            if n >= 3:
                buf[:n] = tmp[:n]
                return n
    return m


@njit(cache=True)
def _classify(lab: np.ndarray, line: int, n: int):  # pragma: no cover - numba
    """Per skeleton pixel (``n`` of them, padded image): row, column, count of distinct neighbour regions,
    the two smallest of them ``(n, 2)``; and all of them, sorted, ``(m, 8)`` for the ``m`` branch pixels."""
    rows, cols = lab.shape
    pr = np.empty(n, np.int64)
    pc = np.empty(n, np.int64)
    cnt = np.zeros(n, np.int64)
    two = np.full((n, 2), _NONE, np.int64)
    many = np.empty((n // 4 + 16, 8), np.int64)
    buf = np.empty(8, np.int64)
    k = 0
    nm = 0
    for r in range(1, rows - 1):
        for c in range(1, cols - 1):
            if lab[r, c] != line:
                continue
            m = 0
            for dr in range(-1, 2):
                for dc in range(-1, 2):
                    v = lab[r + dr, c + dc]
                    if v != line:  # at most 8 values
                        m = _insert_sorted(buf, m, v)
            if m < 3:  # four films meeting at a 2x2 block of line pixels: each pixel sees two regions
                m = _block_regions(lab, line, r, c, buf, m)
            pr[k] = r
            pc[k] = c
            cnt[k] = m
            for j in range(min(m, 2)):
                two[k, j] = buf[j]
            if m >= 3:
                if nm == many.shape[0]:
                    grown = np.empty((2 * nm, 8), np.int64)
                    grown[:nm] = many
                    many = grown
                many[nm, :] = _NONE
                many[nm, :m] = buf[:m]
                nm += 1
            k += 1
    return pr, pc, cnt, two, many[:nm]


@njit(cache=True)
def _branch_groups(shape, pr, pc, isj):  # pragma: no cover - numba
    """Touching branch pixels (8-connected) as vertices.

    ``pr, pc`` are the skeleton pixels in raster order, ``isj`` marks the branch pixels. Returns ``(jid, nj, at)``:
    the vertex of each branch pixel, numbered in raster order of their first pixel (as :func:`scipy.ndimage.label`),
    their count, and the branch pixel at each pixel (-1: none; for :func:`_film_contacts`).
    """
    rows, cols = shape
    at = np.full(rows * cols, -1, np.int32)  # branch pixel index at each pixel
    nb = 0
    for i in range(pr.size):
        if isj[i]:
            at[pr[i] * cols + pc[i]] = nb
            nb += 1
    parent = np.arange(nb)
    k = 0
    for i in range(pr.size):
        if not isj[i]:
            continue
        r, c = pr[i], pc[i]
        for dr, dc in ((-1, -1), (-1, 0), (-1, 1), (0, -1)):
            rr, cc = r + dr, c + dc
            if rr < 0 or cc < 0 or cc >= cols:
                continue
            o = at[rr * cols + cc]
            if o < 0:
                continue
            _union(parent, o, k)  # the smaller root wins
        k += 1
    comp = np.empty(nb, np.int64)
    nj = 0
    for i in range(nb):
        a = _root(parent, i)
        if a == i:
            comp[i] = nj
            nj += 1
        else:
            comp[i] = comp[a]
    return comp, nj, at


@njit(cache=True)
def _film_contacts(at, cols, comp, nj, fr, fc, pid):  # pragma: no cover - numba
    """The sorted unique keys ``film * (nj + 1) + vertex`` of the film pixels' (``fr, fc``, of films ``pid``)
    8-neighbours that are branch pixels (``at``, ``comp``, ``nj``: :func:`_branch_groups`)."""
    keys = np.empty(8 * fr.size, np.int64)
    m = 0
    for i in range(fr.size):
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                if dr == 0 and dc == 0:
                    continue
                o = at[(fr[i] + dr) * cols + fc[i] + dc]
                if o >= 0:
                    keys[m] = pid[i] * (nj + 1) + comp[o]
                    m += 1
    return np.unique(keys[:m])


@njit(cache=True)
def _group_pairs(a: np.ndarray, b: np.ndarray, big: int) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
    """``np.unique(a * big + b, return_inverse=True)`` for ``0 <= a, b < big``, by two counting sorts
    (on ``b``, then stably on ``a``): linear time."""
    n = a.size
    order = np.empty(n, np.int64)
    tmp = np.empty(n, np.int64)
    cnt = np.zeros(big + 1, np.int64)
    for key, src, dst in ((b, np.arange(n), tmp), (a, tmp, order)):
        cnt[:] = 0
        for i in range(n):
            cnt[key[i] + 1] += 1
        for v in range(big):
            cnt[v + 1] += cnt[v]
        for i in range(n):
            j = src[i]
            dst[cnt[key[j]]] = j
            cnt[key[j]] += 1
    uniq = np.empty(n, np.int64)
    inv = np.empty(n, np.int64)
    m = -1
    for i in range(n):
        j = order[i]
        k = a[j] * big + b[j]
        if m < 0 or uniq[m] != k:
            m += 1
            uniq[m] = k
        inv[j] = m
    return uniq[: m + 1], inv


@njit(cache=True)
def _fit_films(pix, order, start, p, q, iters):  # pragma: no cover - numba
    nf = p.shape[0]
    h_out = np.zeros(nf)
    arc_rms = np.zeros(nf)
    chord_rms = np.zeros(nf)
    for f in range(nf):
        s0, s1 = start[f], start[f + 1]
        m = s1 - s0
        if m == 0:
            continue
        dx, dy = q[f, 0] - p[f, 0], q[f, 1] - p[f, 1]
        c = np.sqrt(dx * dx + dy * dy)
        cs = c if c > 0 else 1.0
        tx, ty = dx / cs, dy / cs
        nx, ny = ty, -tx  # right of p -> q
        mx, my = 0.5 * (p[f, 0] + q[f, 0]), 0.5 * (p[f, 1] + q[f, 1])
        aa = cs * cs / 4.0
        xs = np.empty(m)
        ys = np.empty(m)
        gy, gg, yy = 0.0, 0.0, 0.0
        for i in range(m):
            k = order[s0 + i]
            rx, ry = pix[k, 0] - mx, pix[k, 1] - my
            x = rx * tx + ry * ty
            y = rx * nx + ry * ny
            xs[i], ys[i] = x, y
            g = max(1.0 - x * x / aa, 0.0)
            gg += g * g
            gy += g * y
            yy += y * y
        h = gy / gg if gg > 1e-9 else 0.0
        h = min(max(h, -0.45 * cs), 0.45 * cs)
        den0 = h * h - aa
        kap = 2.0 * h / (den0 if abs(den0) > 1e-12 else -1e-12)
        eps = 1e-4 / cs
        for _ in range(iters):
            num, den = 0.0, 0.0
            for i in range(m):
                x, y = xs[i], ys[i]
                r0 = (kap * (x * x + y * y - aa) - 2.0 * y) / (
                    np.sqrt((kap * x) ** 2 + (kap * y - 1.0) ** 2) + np.sqrt(1.0 + kap * kap * aa)
                )
                k1 = kap + eps
                r1 = (k1 * (x * x + y * y - aa) - 2.0 * y) / (
                    np.sqrt((k1 * x) ** 2 + (k1 * y - 1.0) ** 2) + np.sqrt(1.0 + k1 * k1 * aa)
                )
                dr = (r1 - r0) / eps
                num += r0 * dr
                den += dr * dr
            if den > 0:
                kap -= num / den
        h_out[f] = -(aa * kap) / (1.0 + np.sqrt(1.0 + aa * kap * kap))
        ss = 0.0
        for i in range(m):
            x, y = xs[i], ys[i]
            r0 = (kap * (x * x + y * y - aa) - 2.0 * y) / (
                np.sqrt((kap * x) ** 2 + (kap * y - 1.0) ** 2) + np.sqrt(1.0 + kap * kap * aa)
            )
            ss += r0 * r0
        arc_rms[f] = np.sqrt(ss / m)
        chord_rms[f] = np.sqrt(yy / m)
    return h_out, arc_rms, chord_rms


@njit(cache=True)
def _chain_order(pix, owner, p, q):  # pragma: no cover - numba
    """Pixel order grouping films and, within a film, along its chord from p to q; and the film offsets."""
    order, start = _csr(owner, p.shape[0])
    for f in range(p.shape[0]):
        s0, s1 = start[f], start[f + 1]
        if s1 - s0 < 2:
            continue
        idx = order[s0:s1].copy()
        t = (pix[idx, 0] - p[f, 0]) * (q[f, 0] - p[f, 0]) + (pix[idx, 1] - p[f, 1]) * (q[f, 1] - p[f, 1])
        order[s0:s1] = idx[np.argsort(t, kind="mergesort")]
    return order, start


def fit_arcs(
    pix_xy: np.ndarray, owner: np.ndarray, p: np.ndarray, q: np.ndarray, iters: int = 4
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fit circular arcs through the end points ``p[f] -> q[f]`` to the pixels of each film.

    ``owner[i]`` is the film of pixel ``pix_xy[i]``. The one free parameter per film, the
    signed curvature, starts from the least-squares parabola and is refined by Gauss-Newton
    on the exact geometric distance to the circle. Returns ``(height, arc_rms, chord_rms)``:
    the arc height (positive to the right of ``p -> q``) and the RMS distances of the pixels
    from the arc and from the chord. Films without pixels get height 0.
    """
    nf = p.shape[0]
    order, start = _csr(np.asarray(owner, dtype=np.int64), nf)
    return _fit_films(
        np.ascontiguousarray(pix_xy, dtype=np.float64), order, start,
        np.ascontiguousarray(p, dtype=np.float64), np.ascontiguousarray(q, dtype=np.float64), int(iters),
    )  # fmt: skip


def _background_pieces(
    fr: np.ndarray,
    fc: np.ndarray,
    pid: np.ndarray,
    pkeys: np.ndarray,
    big: int,
    ncon: np.ndarray,
    background: np.ndarray | None,
    excluded: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray] | None:
    """The film pixels' pairs with each contact between a region and the background cut into its pieces.

    Two bubbles share one film; a bubble and the background around a free cluster (the regions
    ``background``, and the pixels outside the region of interest) share one film per stretch of the
    bubble's boundary between other bubbles: where a small bubble sits on the cluster's edge, the large
    bubble behind it meets the background on either side of it. The pixels of such a pair of the
    background and a bubble (a region not ``excluded``) that has not two vertex contacts (``ncon``) are
    cut into their 8-connected pieces, each a pair of its own (appended to
    ``pkeys``). Returns the new ``(pid, pkeys)``, or None when no pair is cut.
    """
    a, b = pkeys // big - 1, pkeys % big - 1
    bg_a, bg_b = a < 0, b < 0
    if background is not None:
        bg_a |= background[np.clip(a, 0, background.size - 1)]
        bg_b |= background[np.clip(b, 0, background.size - 1)]
    if excluded is not None:  # the other side a bubble
        ok_a, ok_b = (
            (a > 0) & ~excluded[np.clip(a, 0, excluded.size - 1)],
            (b > 0) & ~excluded[np.clip(b, 0, excluded.size - 1)],
        )
    else:
        ok_a, ok_b = a > 0, b > 0
    todo = np.flatnonzero(((bg_a & ok_b) | (bg_b & ok_a)) & (ncon != 2))
    if todo.size == 0:
        return None
    pid = pid.copy()
    extra: list[int] = []
    for k in todo.tolist():
        idx = np.flatnonzero(pid == k)
        r, c = fr[idx] - fr[idx].min(), fc[idx] - fc[idx].min()
        img = np.zeros((int(r.max()) + 1, int(c.max()) + 1), dtype=bool)
        img[r, c] = True
        piece, n = ndimage.label(img, structure=np.ones((3, 3), dtype=bool))
        p = piece[r, c]
        for j in range(2, n + 1):
            pid[idx[p == j]] = pkeys.size + len(extra)
            extra.append(int(pkeys[k]))
    if not extra:
        return None
    return pid, np.concatenate([pkeys, np.array(extra, dtype=pkeys.dtype)])


def extract_network(
    labels: np.ndarray,
    centroid: np.ndarray | None = None,
    excluded: np.ndarray | None = None,
    max_residual: float = 1.0,
    background: np.ndarray | None = None,
    dark: np.ndarray | None = None,
    film_width: float = 2.0,
) -> Network:
    """Vertices and films of a label image (0 = one-pixel skeleton, -1 = outside, > 0 regions).

    ``centroid[label]`` (x, y) chooses how four-fold vertices are split (the two closest
    opposite bubbles get the new zero-length film); without it, the first pairing is used.
    ``excluded[label]`` marks regions that will be the mesh's outside: a film along one of
    them whose pixels stray more than ``max_residual`` px (RMS) from one arc is cut at its
    farthest pixel into films joined by a two-fold corner vertex (allowed on the outside),
    up to four times. ``background[label]`` marks the regions of the background around the foam (those
    cut by the frame's border): a bubble may meet it along several films, each its own
    (:func:`_background_pieces`); two other regions sharing more than one stretch of line are bad.
    With ``dark`` (the frame's darkness, films high) the line pixels are moved to their films' centres, a
    second image of the films taken out (:func:`~analysis.reconstruction.filmcentre.centre_lines`, its window
    set by ``film_width`` px), before the vertices and arcs are fitted.
    """
    lab = np.pad(labels.astype(np.int32, copy=False), 1, constant_values=OUTSIDE)
    pr, pc, cnt, labs2, jl = _classify(lab, LINE, int(np.count_nonzero(lab[1:-1, 1:-1] == LINE)))
    # --- vertices: touching branch pixels; films: skeleton pixels between exactly two regions, by the pair
    isj = cnt >= 3
    isf = cnt == 2
    big = int(max(lab.max(), 1)) + 2
    fa, fb = labs2[isf, 0], labs2[isf, 1]
    pkeys, pid = _group_pairs(fa + 1, fb + 1, big)  # np.unique of the pair keys, with the inverse
    fr, fc = pr[isf], pc[isf]
    jid, nj, at = _branch_groups(lab.shape, pr, pc, isj)
    ck = _film_contacts(at, lab.shape[1], jid, nj, fr, fc, pid)
    jn = np.maximum(np.bincount(jid, minlength=nj), 1)[:, None]
    jxy = np.column_stack([np.bincount(jid, weights=w - 1.0, minlength=nj) for w in (pc[isj], pr[isj])]) / jn
    pk = np.repeat(jid, 8) * big + (jl.ravel() + 1)
    pk = np.unique(pk[jl.ravel() != _NONE])
    pairs = np.column_stack([pk // big, pk % big - 1])
    vlab: list = [None] * nj  # regions at each vertex: None = those in ``pairs``; lists for changed/new vertices
    con = np.column_stack([ck // (nj + 1), ck % (nj + 1)])
    ncon = np.bincount(con[:, 0], minlength=pkeys.size)
    split = _background_pieces(fr, fc, pid, pkeys, big, ncon, background, excluded)
    if split is not None:  # the background shares several films with a bubble: each piece is a film of its own
        pid, pkeys = split
        ck = _film_contacts(at, lab.shape[1], jid, nj, fr, fc, pid)  # the vertices stay: they are the branch pixels
        con = np.column_stack([ck // (nj + 1), ck % (nj + 1)])
        ncon = np.bincount(con[:, 0], minlength=pkeys.size)
    good_pair = ncon == 2
    bad: set[int] = set()
    for k in np.flatnonzero(~good_pair):
        bad.update({int(pkeys[k] // big - 1), int(pkeys[k] % big - 1)})
    # films = good pairs; endpoints from the contact list
    gp = np.flatnonzero(good_pair)
    remap = np.full(pkeys.size, -1, dtype=np.int64)
    remap[gp] = np.arange(gp.size)
    cg = con[good_pair[con[:, 0]]]
    ends = cg[:, 1].reshape(-1, 2)  # con is sorted by pair, two rows per good pair
    film_pair = np.column_stack([pkeys[gp] // big - 1, pkeys[gp] % big - 1])
    owner = remap[pid]
    # the films' pixels film by film (stable: each film's in raster order, as every kernel below reads them
    # through a counting sort by film, :func:`~analysis.reconstruction.vertexfit._csr`), so that those reads
    # run along the arrays instead of across a frame's worth of pixels (the results are the same bits)
    keep = np.flatnonzero(owner >= 0)
    keep = keep[np.argsort(owner[keep], kind="stable")]
    pix = np.column_stack([fc[keep] - 1.0, fr[keep] - 1.0])
    owner = owner[keep]
    jxy0 = jxy
    jxy = refine_vertices(jxy, ends, pix, owner)
    second = None
    if dark is not None and owner.size:
        # the line pixels moved to their films' centres (a second image taken out), the vertices fitted again
        p, q = jxy[ends[:, 0]], jxy[ends[:, 1]]
        edge = None if excluded is None else excluded if background is None else excluded & ~background
        pix, second = centre_lines(dark, pix, owner, p, q, fit_arcs(pix, owner, p, q)[0], film_width, film_pair, edge)
        jxy = refine_vertices(jxy0, ends, pix, owner)
        # acute junctions on the rim where the films' arcs meet, not where their merged dark band parts
        jxy = rim_junctions(jxy, jxy0, ends, pix, owner, outer_films(film_pair, excluded), film_width)
    # two nearby branch points whose refined positions swapped sides would make their films cross: keep them put
    flip = ((jxy[ends[:, 1]] - jxy[ends[:, 0]]) * (jxy0[ends[:, 1]] - jxy0[ends[:, 0]])).sum(axis=1) <= 0
    if flip.any():
        jxy[ends[flip].ravel()] = jxy0[ends[flip].ravel()]
    # --- split vertices where four or more films meet
    fold = np.bincount(ends.ravel(), minlength=nj)
    jxy, ends, film_pair, parents, uncertain, regions = split_junctions(
        jxy, ends, film_pair, fold, pix, owner, centroid
    )
    nv = jxy.shape[0]
    vlab += [None] * (nv - nj)
    for j, ls in regions.items():
        vlab[j] = ls
    fold = np.concatenate([fold, fold[parents]]) if nv > nj else fold
    # --- fit; films along excluded regions (the outside) that are no single arc get corners
    p, q = jxy[ends[:, 0]], jxy[ends[:, 1]]
    h, arc_rms, chord_rms = fit_arcs(pix, owner, p, q)
    for _ in range(4):
        bent = arc_rms > max_residual
        if excluded is not None:
            out = (film_pair < 0) | excluded[np.clip(film_pair, 0, excluded.size - 1)]
            bent &= out.any(axis=1)
        else:
            bent &= (film_pair < 0).any(axis=1)
        if not bent.any():
            break
        nf0 = ends.shape[0]
        jxy, ends, film_pair, owner = _add_corners(np.flatnonzero(bent), jxy, ends, film_pair, pix, owner, vlab)
        fold = np.concatenate([fold, np.full(jxy.shape[0] - fold.size, 2)])
        p, q = jxy[ends[:, 0]], jxy[ends[:, 1]]
        # refit the films that were cut and the new ones (a film's fit depends on its own pixels and ends only)
        redo = np.concatenate([np.flatnonzero(bent), np.arange(nf0, ends.shape[0])])
        local = np.full(ends.shape[0], -1, dtype=np.int64)
        local[redo] = np.arange(redo.size)
        sel = local[owner] >= 0
        fits = fit_arcs(pix[sel], local[owner[sel]], p[redo], q[redo])
        h, arc_rms, chord_rms = (np.concatenate([x, np.zeros(ends.shape[0] - nf0)]) for x in (h, arc_rms, chord_rms))
        for x, y in zip((h, arc_rms, chord_rms), fits, strict=True):
            x[redo] = y
    nv = jxy.shape[0]
    # --- order each chain from u to v
    order, offsets = _chain_order(pix, owner, p, q)
    pix, owner = pix[order], owner[order]
    c = np.hypot(*(q - p).T)
    theta = 2.0 * np.arctan2(2.0 * h, np.where(c > 0, c, 1.0))
    curv = np.where(c > 0, 2.0 * np.sin(theta) / np.where(c > 0, c, 1.0), 0.0)
    vl = np.full((nv, 8), _NONE, dtype=np.int64)
    pos = np.arange(pairs.shape[0]) - np.searchsorted(pairs[:, 0], pairs[:, 0])
    first8 = pos < 8
    vl[pairs[first8, 0], pos[first8]] = pairs[first8, 1]
    for j, ls in enumerate(vlab):
        if ls is not None:
            ls = sorted(ls)[:8]
            vl[j] = _NONE
            vl[j, : len(ls)] = ls
    return Network(
        jxy, vl, fold[:nv], film_pair, ends, offsets, pix, c, h, curv, arc_rms, chord_rms, bad, uncertain, second
    )


def _add_corners(
    films: np.ndarray,
    vxy: np.ndarray,
    ends: np.ndarray,
    film_pair: np.ndarray,
    pix: np.ndarray,
    owner: np.ndarray,
    vlab: list,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cut each of ``films`` at its pixel farthest from its chord (a new two-fold vertex there).

    The pixels go to whichever of the two new chords is nearer; ``vlab`` gets the new vertices' regions.
    """
    xy: list[np.ndarray] = list(vxy)
    ends = ends.copy()
    new_ends: list[list[int]] = []
    new_pairs: list[np.ndarray] = []
    owner = owner.copy()
    nf = ends.shape[0]
    order, starts = _csr(owner, nf)
    for f in films.tolist():
        idx = order[starts[f] : starts[f + 1]]
        if idx.size < 5:
            continue
        u, v = ends[f]
        a, b = np.asarray(xy[u]), np.asarray(xy[v])
        pts = pix[idx]
        d = b - a
        c = max(float(np.hypot(*d)), 1e-9)
        dist = np.abs((pts[:, 0] - a[0]) * d[1] - (pts[:, 1] - a[1]) * d[0]) / c
        far = np.hypot(*(pts - a).T) + np.hypot(*(pts - b).T) - c + dist  # off the chord, or beyond its ends
        k = int(np.argmax(far))
        s = pts[k]
        w = len(xy)
        xy.append(s.astype(float))
        vlab.append(sorted(int(x) for x in film_pair[f]))
        g = nf + len(new_ends)
        new_ends.append([w, v])
        new_pairs.append(film_pair[f])
        ends[f] = [u, w]
        d1 = _seg_dist(pts, a, s)
        d2 = _seg_dist(pts, s, b)
        second = d2 < d1
        second[k] = False
        owner[idx[second]] = g
    if not new_ends:
        return np.array(xy), ends, film_pair, owner
    ends = np.vstack([ends, np.array(new_ends, dtype=np.int64)])
    film_pair = np.vstack([film_pair, np.array(new_pairs, dtype=np.int64)])
    return np.array(xy), ends, film_pair, owner
