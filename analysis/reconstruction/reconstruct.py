"""One photograph to one `FoamMesh` (pixel units): segmentation, skeleton, arc fits, assembly.

The mesh holds the whole bubbles (not cut by the image border or the region of
interest, not oversize, with a boundary that reads as one closed chain of films);
the films they share with excluded regions form its outside, pinned by default
(the rest of the foam holds them) or free. Bubble ``k`` of the mesh is region
``FrameResult.bubble_label[k]`` of the segmentation; mesh vertex ``i`` is network
vertex ``FrameResult.vertex_index[i]``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

import foammesh as fm
from analysis.reconstruction.components import labels_extent
from analysis.reconstruction.film_network import check_film_network
from analysis.reconstruction.frames import read_frame
from analysis.reconstruction.quality import quality_report
from analysis.reconstruction.segment import segment
from analysis.reconstruction.segmentation import Segmentation, SegmentationError
from analysis.reconstruction.skeleton import Network, extract_network
from analysis.reconstruction.untangle import untangle
from analysis.reconstruction.walls import MAX_GAP, beyond_walls, find_walls


@dataclass
class FrameResult:
    """Everything reconstructed from one frame.

    Attributes
    ----------
    segmentation : Segmentation
    network : Network
    mesh : FoamMesh
        Pixel units; bubble k is region ``bubble_label[k]``, vertex i is ``vertex_index[i]``.
    bubble_label : (nb,) int
    vertex_index : (nv,) int
    film_index : (nf,) int
        Network film of each mesh film.
    stats : dict
        Counts for reports; ``stats["cpu_s"]`` the CPU seconds of each stage (``scale``, ``region``,
        ``segment``, ``network``, ``mesh``); ``stats["quality"]`` is the frame's quality report
        (:func:`analysis.reconstruction.quality.quality_report`).
    """

    segmentation: Segmentation
    network: Network
    mesh: fm.FoamMesh
    bubble_label: np.ndarray
    vertex_index: np.ndarray
    film_index: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


@njit(cache=True)
def _walk_cycles(fp, ends, cand, xy, pix_off, pix):  # pragma: no cover - numba
    """Boundary cycle of every candidate region, counter-clockwise (numba).

    Returns flat arrays ``(vert, film, forward)`` over all cycles, ``offsets``, the
    region of each cycle and the regions that failed (a vertex not met by exactly two of
    its films, or more than one loop).
    """
    nf = fp.shape[0]
    nl = cand.shape[0]
    cnt = np.zeros(nl + 1, np.int64)
    for f in range(nf):
        for s in range(2):
            b = fp[f, s]
            if b > 0 and b < nl and cand[b]:
                cnt[b + 1] += 1
    start = np.cumsum(cnt)
    fill = start[:-1].copy()
    inc = np.empty(start[-1], np.int64)
    for f in range(nf):
        for s in range(2):
            b = fp[f, s]
            if b > 0 and b < nl and cand[b]:
                inc[fill[b]] = f
                fill[b] += 1
    nv = xy.shape[0]
    at0 = np.full(nv, -1, np.int64)
    at1 = np.full(nv, -1, np.int64)
    vert = np.empty(start[-1], np.int64)
    film = np.empty(start[-1], np.int64)
    fwd = np.empty(start[-1], np.bool_)
    offsets = [0]
    owner = []
    failed = []
    k = 0
    for b in range(1, nl):
        if not cand[b]:
            continue
        s0, s1 = start[b], start[b + 1]
        m = s1 - s0
        if m < 2:
            failed.append(b)
            continue
        ok = True
        for i in range(s0, s1):
            f = inc[i]
            for e in range(2):
                v = ends[f, e]
                if at0[v] < 0:
                    at0[v] = f
                elif at1[v] < 0:
                    at1[v] = f
                else:
                    ok = False
        if ok:
            for i in range(s0, s1):
                f = inc[i]
                for e in range(2):
                    if at1[ends[f, e]] < 0:
                        ok = False
        if ok:
            f = inc[s0]
            cur = ends[f, 1]
            vert[k] = ends[f, 0]
            film[k] = f
            fwd[k] = True
            n = 1
            while n < m:
                g = at0[cur] if at0[cur] != film[k + n - 1] else at1[cur]
                if g == inc[s0]:
                    break
                vert[k + n] = cur
                film[k + n] = g
                fwd[k + n] = ends[g, 0] == cur
                cur = ends[g, 1] if ends[g, 0] == cur else ends[g, 0]
                n += 1
            if n != m or cur != vert[k]:
                ok = False
        for i in range(s0, s1):
            f = inc[i]
            at0[ends[f, 0]] = -1
            at1[ends[f, 0]] = -1
            at0[ends[f, 1]] = -1
            at1[ends[f, 1]] = -1
        if not ok:
            failed.append(b)
            continue
        # orientation: the polygon through the vertices and the films' pixel chains (the region's own
        # boundary; the vertex polygon, even with the arcs' midpoints, winds the wrong way round a small
        # two-sided region whose two fitted arcs bulge the same way)
        area2 = 0.0
        for i in range(m):
            f = film[k + i]
            px, py = xy[vert[k + i], 0], xy[vert[k + i], 1]
            a0, a1 = pix_off[f], pix_off[f + 1]
            for j in range(a1 - a0):
                t = a0 + j if fwd[k + i] else a1 - 1 - j
                qx, qy = pix[t, 0], pix[t, 1]
                area2 += px * qy - qx * py
                px, py = qx, qy
            qx, qy = xy[vert[k + (i + 1) % m], 0], xy[vert[k + (i + 1) % m], 1]
            area2 += px * qy - qx * py
        if area2 < 0:
            # reverse: edge i (v_i -> v_{i+1}) becomes v_{i+1} -> v_i, in reversed order
            tv = vert[k : k + m].copy()
            tf = film[k : k + m].copy()
            tw = fwd[k : k + m].copy()
            for i in range(m):
                j = m - 1 - i
                vert[k + i] = tv[(j + 1) % m]
                film[k + i] = tf[j]
                fwd[k + i] = not tw[j]
        k += m
        offsets.append(k)
        owner.append(b)
    return (
        vert[:k],
        film[:k],
        fwd[:k],
        np.array(offsets),
        np.array(owner, dtype=np.int64),
        np.array(failed, dtype=np.int64),
    )


def _foam_clusters(net: Network, labels: np.ndarray, walls: np.ndarray, empty: np.ndarray | None = None) -> np.ndarray:
    """The labels of the separate foams among ``labels``: the sets of bubbles connected
    through shared films (one mesh component each), not through the lines that are ``walls``, of which
    those that hold a bubble with every film shared with bubbles of its set (the largest always kept),
    and those whose every film is shared within the set or faces an ``empty`` region (a bool per label: a
    region no film crosses, the background round a raft), one and the same region, none a wall's.

    A frame may hold several foams (e.g. copies with empty strips between them); each is kept. What a
    cluster without one inner bubble is, a few cells that only walls or excluded regions join to the
    foam (1-3 of them beside a wall in the development frames' whole frames), is left out; a few bubbles
    apart in an empty region, a double or triple bubble beside a raft, are bounded by films all round and
    stay (a raft of 170 bubbles with 18 such bubbles round it: 0 -> 18 in the mesh).
    """
    if labels.size < 2:
        return labels
    fp = net.film_pair
    both = np.isin(fp[:, 0], labels) & np.isin(fp[:, 1], labels)
    ok = both & ~walls
    a = np.searchsorted(labels, fp[ok, 0])
    b = np.searchsorted(labels, fp[ok, 1])
    g = coo_matrix((np.ones(a.size), (a, b)), shape=(labels.size, labels.size))
    _, comp = connected_components(g, directed=False)
    # a bubble is inner when none of its films faces a non-bubble or is a wall's
    side = np.concatenate([fp[~ok, 0], fp[~ok, 1]])
    side = side[np.isin(side, labels)]
    inner = np.ones(labels.size, dtype=bool)
    inner[np.searchsorted(labels, side)] = False
    keep = np.zeros(int(comp.max()) + 1, dtype=bool)
    keep[comp[inner]] = True
    if empty is not None:
        # the clusters with a film that is a wall's or faces anything but an empty region, or facing two such
        # regions (cells along a line across the empty region, not a few bubbles in it)
        u, v = fp[~ok, 0], fp[~ok, 1]
        mine = np.where(np.isin(u, labels), u, v)
        out = np.where(mine == u, v, u)
        open_ = walls[~ok] | ~np.isin(mine, labels) | np.isin(out, labels) | ~_flag(empty, out)
        c = comp[np.searchsorted(labels, mine[~open_])]
        pairs = np.unique(np.column_stack([c, out[~open_]]), axis=0)
        apart = np.ones(keep.size, dtype=bool)
        apart[comp[np.searchsorted(labels, mine[open_ & np.isin(mine, labels)])]] = False
        apart[pairs[1:, 0][pairs[1:, 0] == pairs[:-1, 0]]] = False  # (sorted by cluster)
        keep |= apart
    keep[np.bincount(comp).argmax()] = True
    return labels[keep[comp]]


def _flag(flags: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """``flags[ids]``, False where an id is not a label (0, -1 outside the region, beyond ``flags``)."""
    ok = (ids > 0) & (ids < flags.size)
    out = np.zeros(ids.size, dtype=bool)
    out[ok] = flags[ids[ok]]
    return out


def build_mesh(
    seg: Segmentation, net: Network, *, boundary: str = "pinned"
) -> tuple[fm.FoamMesh, np.ndarray, np.ndarray, np.ndarray, dict[str, int]]:
    """Assemble the mesh of the whole bubbles; returns ``(mesh, bubble_label, vertex_index, film_index, counts)``.

    Heights are the fitted arc heights, scaled down towards the chord for films whose arcs
    would cross (see :mod:`analysis.reconstruction.untangle`), so the mesh passes ``check(geometry=True)``
    unless ``counts["n_still_crossing"]`` is positive; each cycle is oriented counter-clockwise in (x, y)
    so "positive = bulging away from the bubble" is "to the right of the directed edge". The mesh holds
    every separate foam of the frame (``counts["n_foams"]`` components, each with its own outside): every
    cluster of bubbles joined through films that holds a bubble bounded by the cluster's bubbles alone or
    whose films all face its own bubbles or an empty (``oversize``) region, and the largest cluster. Walls
    (long straight lines of the network,
    :func:`analysis.reconstruction.walls.find_walls`, ``counts["n_walls"]``) bound them: the cells beyond a
    wall, on its far side from the foam, are not bubbles (``counts["n_beyond_wall"]``), and the wall's
    pieces (``counts["n_wall_films"]``) join no bubbles, so the few cells only they join to a foam are left
    out too (``counts["n_outside_main_cluster"]``).
    """
    cand = np.array(sorted(set(seg.bubbles.tolist()) - net.bad_labels), dtype=np.int64)
    # regions at a vertex that could not be made three-fold are dropped too
    deg = np.bincount(net.film_ends.ravel(), minlength=net.vertex_xy.shape[0])
    over = np.flatnonzero(deg > 3)
    if over.size:
        hit = np.isin(net.film_ends, over).any(axis=1)
        cand = np.setdiff1d(cand, net.film_pair[hit].ravel())
    mask = np.zeros(seg.n_labels + 1, dtype=bool)
    mask[cand] = True
    vert, film, fwd, offsets, owner, failed = _walk_cycles(
        net.film_pair, net.film_ends, mask, net.vertex_xy, net.pix_offsets, net.pix_xy
    )
    d = float(seg.stats.get("bubble_diameter", 0.0))
    walls = find_walls(
        net.vertex_xy, net.film_ends, net.pix_offsets, net.pix_xy, d, seg.centroid[owner], seg.area[owner]
    )
    beyond = beyond_walls(walls, seg.centroid[owner], MAX_GAP * d)
    labels = _foam_clusters(net, np.sort(owner[~beyond]), walls.films, seg.oversize)
    if labels.size == 0:
        raise SegmentationError(
            f"no whole bubble with a closed film boundary ({seg.n_labels} regions, "
            f"{seg.stats['n_border']} cut by the border, {seg.stats['n_oversize']} oversize)"
        )
    n_other = owner.size - int(beyond.sum()) - labels.size
    keep_c = np.flatnonzero(np.isin(owner, labels))
    keep_c = keep_c[np.argsort(owner[keep_c])]
    lens = np.diff(offsets)[keep_c]
    bounds = np.concatenate([[0], np.cumsum(lens)])
    # the kept cycles' entries, in order: cycle c's run offsets[c]..offsets[c + 1]
    sel = np.arange(bounds[-1]) - np.repeat(bounds[:-1] - offsets[keep_c], lens)
    vert, film, fwd = vert[sel], film[sel], fwd[sel]
    used_v, vloc = np.unique(vert, return_inverse=True)
    hh = np.where(fwd, net.height[film], -net.height[film])
    vloc = vloc.ravel()
    runs = list(zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True))
    cycles = [vloc[a:b] for a, b in runs]
    heights = [hh[a:b] for a, b in runs]
    eids = [film[a:b] for a, b in runs]
    xy = net.vertex_xy
    mesh = fm.FoamMesh.from_cycles(
        xy[used_v], cycles, heights=heights, edge_ids=eids, boundary=boundary, gap=1.0, oriented=True
    )
    mesh.check()
    ends = mesh.film_ends()
    n_foams = connected_components(
        coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(mesh.xy.shape[0],) * 2), directed=False
    )[0]
    flat = untangle(mesh)  # arcs fitted across a neighbouring film are flattened until none cross
    # mesh film f was created in first-seen order of the edge labels: recover the network film
    film_index = np.unique(film)
    counts = {
        "n_cycle_failures": int(failed.size),
        "n_dropped_at_vertex": int(over.size),
        "n_outside_main_cluster": n_other,
        "n_foams": int(n_foams),
        "n_wall_films": int(walls.films.sum()),
        "n_walls": int(walls.lines.shape[0]),
        "n_beyond_wall": int(beyond.sum()),
        **flat,
    }
    return mesh, np.sort(owner[keep_c]), used_v.astype(np.int64), film_index, counts


def foam_extent(labels: np.ndarray, bubble_label: np.ndarray) -> dict[str, Any]:
    """The pixels of the mesh bubbles' cells: ``foam_px`` (their count) and ``foam_box`` (``(x0, y0, x1, y1)``,
    px, ends exclusive; None without bubbles), the part of the frame that holds the foam reconstructed."""
    keep = np.zeros(int(labels.max()) + 1, dtype=bool)
    keep[bubble_label] = True
    px, box = labels_extent(labels, keep)
    return {"foam_px": px, "foam_box": box}


def lone_bubbles(seg: Segmentation, net: Network) -> np.ndarray:
    """The whole bubbles whose boundary holds no junction: one closed film round them (a lone bubble apart from the
    foam, or one inside another's cell), no film of the network. The mesh's topology holds such a bubble (three
    two-fold vertices on its film, as :func:`foammesh.from_polygons` builds a single bubble), but the network gives
    its loop no vertex: it is left out, counted as ``stats["n_lone"]`` (labels, ascending)."""
    has_film = np.zeros(seg.n_labels + 2, dtype=bool)
    fp = net.film_pair[(net.film_pair >= 0) & (net.film_pair <= seg.n_labels)]
    has_film[fp] = True
    bad = np.array(sorted(net.bad_labels), dtype=np.int64)
    bad = bad[(bad > 0) & (bad <= seg.n_labels)]
    return np.intersect1d(bad[~has_film[bad]], seg.bubbles)


def reconstruct_frame(
    image: np.ndarray | str | Path,
    *,
    roi: Any = "auto",
    films: str = "auto",
    background: float | str | None = "auto",
    smooth: float = 1.0,
    film_size: float | str | None = "auto",
    min_area: float | str = "auto",
    max_area_factor: float = 100.0,
    boundary: str = "pinned",
    bubble_diameter: float | None = None,
    film_width: float | None = None,
    film_fwhm: float | None = None,
) -> FrameResult:
    """Reconstruct one frame: segmentation, network and mesh (see :func:`reconstruct`)."""
    img = read_frame(image, dtype=np.float32) if isinstance(image, (str, Path)) else image
    seg = segment(
        img,
        roi=roi,
        films=films,
        background=background,
        smooth=smooth,
        film_size=film_size,
        min_area=min_area,
        max_area_factor=max_area_factor,
        bubble_diameter=bubble_diameter,
        film_width=film_width,
        film_fwhm=film_fwhm,
    )
    check_film_network(seg, source=str(image) if isinstance(image, (str, Path)) else None)
    t0 = time.process_time()
    net = extract_network(
        seg.labels,
        seg.centroid,
        excluded=seg.border | seg.oversize | seg.no_gas | seg.pool,
        background=seg.border,
        dark=seg.levels,
        film_width=float(seg.stats["film_width"]),
    )
    t1 = time.process_time()
    mesh, labels, vidx, fidx, counts = build_mesh(seg, net, boundary=boundary)
    seg.stats["cpu_s"].update(network=t1 - t0, mesh=time.process_time() - t1)
    stats: dict[str, Any] = {
        **seg.stats,
        **counts,
        "n_bubbles": int(mesh.n_bubbles),
        "n_films": int(mesh.n_films),
        "n_vertices": int(mesh.n_vertices),
        "n_four_fold": net.n_four_fold,
        "n_uncertain": len(net.uncertain),
        "n_bad_regions": len(net.bad_labels),
        "n_lone": lone_bubbles(seg, net).size,
        **foam_extent(seg.labels, labels),
    }
    stats["quality"] = quality_report(stats, seg.labels.shape)
    return FrameResult(seg, net, mesh, labels, vidx, fidx, stats)


def reconstruct(image: np.ndarray | str | Path, **options: Any) -> fm.FoamMesh:
    """The `FoamMesh` of one foam photograph, in pixel units (x = column, y = row, y down).

    Parameters
    ----------
    image : array or path
        A grey or colour image, or the path of an image file.
    **options
        ``roi`` (rectangle ``(x0, y0, x1, y1)``, polygon, mask, ``None`` for the whole frame, or
        ``"auto"``, the default, to find the rectangle between cell walls and above dark bands),
        ``films`` ("auto",
        "dark", "bright"), ``bubble_diameter`` and ``film_width`` (px; estimated from the
        image when not given, see :mod:`analysis.reconstruction.scale`), ``film_fwhm`` (px, the
        film width reported; measured when not given), ``background``
        (px scale, "auto" or None), ``smooth`` (px), ``film_size`` (px or "auto"),
        ``min_area`` (px^2 or "auto"), ``max_area_factor``, ``boundary`` ("pinned" or "free").
        The "auto" values follow from the bubble diameter (see
        :func:`analysis.reconstruction.segment.segment`).

    Returns
    -------
    FoamMesh
        The whole bubbles of the frame, films with their fitted arc heights (px, positive
        bulging away from the bubble that lists the film counter-clockwise), passing ``check()``.
        Its gap is 1 (areas are px^2, "volumes" px^3).

    Raises
    ------
    analysis.reconstruction.frames.FrameError
        An unreadable or missing file (named).
    analysis.reconstruction.segmentation.SegmentationError
        A uniform or empty image, no bubble found; :class:`NoFilmNetworkError` (naming the
        file) when the bubbles are not packed by a connected film network: fewer than three
        whole bubbles, or more liquid off the films than a foam of thin films holds (a wet foam,
        a bubbly liquid; :func:`analysis.reconstruction.film_network.check_film_network`).
    """
    return reconstruct_frame(image, **options).mesh
