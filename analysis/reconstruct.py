"""One photograph to one `FoamMesh` (pixel units): segmentation, skeleton, arc fits, assembly.

The mesh holds the whole bubbles (not cut by the image border or the region of
interest, not oversize, with a boundary that reads as one closed chain of films);
the films they share with excluded regions form its outside, pinned by default
(the rest of the foam holds them) or free. Bubble ``k`` of the mesh is region
``FrameResult.bubble_label[k]`` of the segmentation; mesh vertex ``i`` is network
vertex ``FrameResult.vertex_index[i]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import foammesh as fm

from .frames import read_frame
from .segment import Segmentation, SegmentationError, check_film_network, segment
from .skeleton import Network, extract_network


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
        Counts for reports.
    """

    segmentation: Segmentation
    network: Network
    mesh: fm.FoamMesh
    bubble_label: np.ndarray
    vertex_index: np.ndarray
    film_index: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


def _cycles(net: Network, candidates: np.ndarray) -> tuple[dict[int, list[tuple[int, int, int]]], set[int]]:
    """For each candidate region, its boundary as a list of (film, from, to) in order; failures."""
    fp = net.film_pair
    ends = net.film_ends
    nf = fp.shape[0]
    lab = np.concatenate([fp[:, 0], fp[:, 1]])
    film = np.concatenate([np.arange(nf), np.arange(nf)])
    order = np.argsort(lab, kind="stable")
    lab, film = lab[order], film[order]
    starts = np.searchsorted(lab, candidates)
    stops = np.searchsorted(lab, candidates, side="right")
    out: dict[int, list[tuple[int, int, int]]] = {}
    bad: set[int] = set()
    for b, s, e in zip(candidates.tolist(), starts.tolist(), stops.tolist()):
        fs = film[s:e]
        if fs.size < 2:
            bad.add(b)
            continue
        at: dict[int, list[int]] = {}
        for f in fs.tolist():
            u, v = ends[f]
            at.setdefault(int(u), []).append(f)
            at.setdefault(int(v), []).append(f)
        if any(len(x) != 2 for x in at.values()):
            bad.add(b)
            continue
        f0 = int(fs[0])
        cur = int(ends[f0, 1])
        cyc = [(f0, int(ends[f0, 0]), cur)]
        used = {f0}
        while len(cyc) < fs.size:
            a, c = at[cur]
            f = c if a in used else a
            if f in used:
                break
            nxt = int(ends[f, 1] if ends[f, 0] == cur else ends[f, 0])
            cyc.append((f, cur, nxt))
            used.add(f)
            cur = nxt
        if len(cyc) != fs.size or cur != cyc[0][1]:
            bad.add(b)  # more than one loop (a region with a hole, or touching itself)
            continue
        out[b] = cyc
    return out, bad


def build_mesh(
    seg: Segmentation, net: Network, *, boundary: str = "pinned"
) -> tuple[fm.FoamMesh, np.ndarray, np.ndarray, np.ndarray, dict[str, int]]:
    """Assemble the mesh of the whole bubbles; returns ``(mesh, bubble_label, vertex_index, film_index, counts)``.

    Heights are the fitted arc heights; each cycle is oriented counter-clockwise in (x, y)
    so "positive = bulging away from the bubble" is "to the right of the directed edge".
    """
    cand = np.array(sorted(set(seg.bubbles.tolist()) - net.bad_labels), dtype=np.int64)
    # regions at a vertex that could not be made three-fold are dropped too
    deg = np.bincount(net.film_ends.ravel(), minlength=net.vertex_xy.shape[0])
    over = np.flatnonzero(deg > 3)
    if over.size:
        hit = np.isin(net.film_ends, over).any(axis=1)
        cand = np.setdiff1d(cand, net.film_pair[hit].ravel())
    cyc, bad = _cycles(net, cand)
    labels = np.array(sorted(cyc), dtype=np.int64)
    if labels.size == 0:
        raise SegmentationError(
            f"no whole bubble with a closed film boundary ({seg.n_labels} regions, "
            f"{seg.stats['n_border']} cut by the border, {seg.stats['n_oversize']} oversize)"
        )
    xy = net.vertex_xy
    h = net.height
    used_v = sorted({u for b in labels.tolist() for _, u, _ in cyc[b]})
    vmap = {v: i for i, v in enumerate(used_v)}
    cycles, heights, eids = [], [], []
    for b in labels.tolist():
        c = cyc[b]
        us = [u for _, u, _ in c]
        # orientation: vertex polygon (as from_cycles uses), arc midpoints for two-sided bubbles
        poly = []
        for f, u, v in c:
            poly.append(xy[u])
            if len(c) == 2:
                sgn = 1.0 if net.film_ends[f, 0] == u else -1.0
                d = xy[v] - xy[u]
                poly.append(0.5 * (xy[u] + xy[v]) + sgn * h[f] * np.array([d[1], -d[0]]) / max(np.hypot(*d), 1e-9))
        poly = np.array(poly)
        area2 = float(np.sum(poly[:, 0] * np.roll(poly[:, 1], -1) - np.roll(poly[:, 0], -1) * poly[:, 1]))
        if area2 < 0:
            c = [(f, v, u) for f, u, v in reversed(c)]
            us = [u for _, u, _ in c]
        cycles.append([vmap[u] for u in us])
        heights.append([float(h[f]) if net.film_ends[f, 0] == u else -float(h[f]) for f, u, _ in c])
        eids.append([f for f, _, _ in c])
    mesh = fm.FoamMesh.from_cycles(xy[used_v], cycles, heights=heights, edge_ids=eids, boundary=boundary, gap=1.0)
    mesh.check()
    # mesh film f was created in first-seen order of the edge labels: recover the network film
    film_index = np.unique(np.concatenate([np.asarray(e) for e in eids]))
    counts = {"n_cycle_failures": len(bad), "n_dropped_at_vertex": int(over.size)}
    return mesh, labels, np.asarray(used_v, dtype=np.int64), film_index, counts


def reconstruct_frame(
    image: np.ndarray | str | Path,
    *,
    roi: Any = None,
    films: str = "auto",
    background: float | None = 64.0,
    smooth: float = 1.0,
    min_area: float = 12.0,
    max_area_factor: float = 25.0,
    boundary: str = "pinned",
) -> FrameResult:
    """Reconstruct one frame: segmentation, network and mesh (see :func:`reconstruct`)."""
    img = read_frame(image) if isinstance(image, (str, Path)) else image
    seg = segment(
        img,
        roi=roi,
        films=films,
        background=background,
        smooth=smooth,
        min_area=min_area,
        max_area_factor=max_area_factor,
    )
    check_film_network(seg)
    net = extract_network(seg.labels, seg.centroid)
    mesh, labels, vidx, fidx, counts = build_mesh(seg, net, boundary=boundary)
    stats = {
        **seg.stats,
        **counts,
        "n_bubbles": int(mesh.n_bubbles),
        "n_films": int(mesh.n_films),
        "n_vertices": int(mesh.n_vertices),
        "n_four_fold": net.n_four_fold,
        "n_bad_regions": len(net.bad_labels),
    }
    return FrameResult(seg, net, mesh, labels, vidx, fidx, stats)


def reconstruct(image: np.ndarray | str | Path, **options: Any) -> fm.FoamMesh:
    """The `FoamMesh` of one foam photograph, in pixel units (x = column, y = row, y down).

    Parameters
    ----------
    image : array or path
        A grey or colour image, or the path of an image file.
    **options
        ``roi`` (rectangle ``(x0, y0, x1, y1)``, polygon or mask), ``films`` ("auto",
        "dark", "bright"), ``background`` (px scale or None), ``smooth`` (px),
        ``min_area`` (px^2), ``max_area_factor``, ``boundary`` ("pinned" or "free").

    Returns
    -------
    FoamMesh
        The whole bubbles of the frame, films with their fitted arc heights (px, positive
        bulging away from the bubble that lists the film counter-clockwise), passing ``check()``.
        Its gap is 1 (areas are px^2, "volumes" px^3).

    Raises
    ------
    analysis.frames.FrameError
        An unreadable or missing file (named).
    analysis.segment.SegmentationError
        A uniform or empty image, no bubble found; :class:`NoFilmNetworkError` when the
        bubbles are not packed by a connected film network.
    """
    return reconstruct_frame(image, **options).mesh
