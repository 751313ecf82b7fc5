"""Builders: Voronoi foams, the hexagonal honeycomb, and foams from polygons.

All builders work in SI units by default: ``bubble_diameter`` is the diameter
(m) of the circle with the mean bubble area, 5 mm as in the paper's
experiments. Gas content is set from the areas at ``pressure`` (Pa).

Boundaries: ``"pinned"`` makes the outer vertices a fixed container and keeps
every corner; ``"free"`` makes a cluster in air, and outer corners where only
two films would meet are merged so the outer films become single arcs whose
heights keep the bubbles' areas.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import QhullError, Voronoi, cKDTree

from . import arcs, order
from .errors import TopologyError
from .mesh import GAP, P_ATM, FoamMesh

_RNG = np.random.Generator


def _mean_area(bubble_diameter: float) -> float:
    return float(np.pi * bubble_diameter**2 / 4.0)


def voronoi_foam(
    n_bubbles: int,
    *,
    seed: int | None = None,
    shape: str = "box",
    seeds: str = "poisson",
    lloyd: int = 0,
    boundary: str = "pinned",
    disorder: float = 0.1,
    bubble_diameter: float = 5e-3,
    pressure: float = P_ATM,
    gap: float = GAP,
    p_ext: float = P_ATM,
    numbering: str = "hilbert",
) -> FoamMesh:
    """A Voronoi foam of about ``n_bubbles`` bubbles in a box or a disk.

    Parameters
    ----------
    n_bubbles : int
        Number of bubbles. Exact for Poisson seeds; for ``"einstein"`` seeds the
        nearest number the triangular lattice fills the shape with.
    seed : int, optional
        Random seed; the same seed gives the same foam.
    shape : {"box", "disk"}
        A square of area ``n_bubbles * mean area`` with its corner at the
        origin, or a disk of that area centred on the origin. The disk's cells
        are bounded by the tangents to its circle in the outer seeds'
        directions, so a disk foam covers a polygon circumscribing the circle
        (a few per cent more area; a single bubble is a regular hexagon of the
        disk's area, its corners merged into curved films when free).
    seeds : {"poisson", "einstein"}
        Uniform random seeds (the Poisson-Voronoi foam) or a triangular lattice
        whose points are displaced by Gaussian noise of ``disorder`` lattice
        spacings (the perturbed-lattice "Einstein" foam).
    lloyd : int
        Lloyd relaxation steps (seeds moved to their cells' centroids), which
        lower the polydispersity.
    boundary : {"pinned", "free"}
        A container of pinned outer vertices, or a free cluster in air.
    disorder : float
        Standard deviation of the lattice displacement, in lattice spacings.
    bubble_diameter : float
        Diameter (m) of the circle with the mean bubble area.
    pressure, gap, p_ext : float
        Initial bubble pressure (Pa), plate gap (m), outside pressure (Pa).
    numbering : {"hilbert", "seeds"}
        ``"hilbert"``: bubbles numbered along a Hilbert curve of their seeds,
        vertices and films as the bubbles are first met
        (the order :func:`foammesh.order.renumber` gives a foam), so neighbours
        have near ids and the kernels that walk films -> vertices -> bubbles read
        memory in order.
        ``"seeds"``: bubble ``i`` is the cell of seed ``i``, vertices and films in
        the tessellation's order, as foammesh numbered them before the Hilbert
        order (the ids that earlier results refer to). The foam is the same.

    Raises
    ------
    ValueError
        For a bad argument, or a disk of so few seeds that a cell is unbounded.
    """
    if n_bubbles < 1:
        raise ValueError(f"n_bubbles must be at least 1, got {n_bubbles}")
    if shape not in ("box", "disk"):
        raise ValueError(f"shape must be 'box' or 'disk', not {shape!r}")
    if seeds not in ("poisson", "einstein"):
        raise ValueError(f"seeds must be 'poisson' or 'einstein', not {seeds!r}")
    if numbering not in ("hilbert", "seeds"):
        raise ValueError(f"numbering must be 'hilbert' or 'seeds', not {numbering!r}")
    rng = np.random.default_rng(seed)
    total = n_bubbles * _mean_area(bubble_diameter)
    size = np.sqrt(total) if shape == "box" else np.sqrt(total / np.pi)
    if seeds == "poisson":
        pts = _poisson(rng, n_bubbles, shape, size)
    else:
        pts = _einstein(rng, n_bubbles, shape, size, disorder)
    if shape == "disk" and n_bubbles == 1:
        # One seed has no neighbour to bound its cell: the bubble is the disk itself, as a regular
        # hexagon of the disk's area (a free boundary merges its corners into curved films).
        ang = np.arange(6) * np.pi / 3
        r6 = np.sqrt(2.0 * total / (3.0 * np.sqrt(3.0)))
        return _assemble(np.column_stack([r6 * np.cos(ang), r6 * np.sin(ang)]), [np.arange(6)],
                         boundary=boundary, pressure=pressure, gap=gap, p_ext=p_ext)  # fmt: skip
    for _ in range(int(lloyd)):
        xy, regions = _clipped_voronoi(pts, shape, size)
        pts = _polygon_centroids(xy, regions)
    xy, regions = _clipped_voronoi(pts, shape, size)
    if numbering == "hilbert":
        xy, regions = _along_the_curve(pts, xy, regions)
    return _assemble(xy, regions, boundary=boundary, pressure=pressure, gap=gap, p_ext=p_ext)


def _along_the_curve(pts: np.ndarray, xy: np.ndarray, regions: list[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray]]:
    """The cells in their seeds' order along a Hilbert curve, the vertices numbered as the cells meet them.

    Random seeds number the cells in random places; in the curve's order neighbours have near ids, so the
    kernels that walk films -> vertices -> bubbles read memory in order. The films, numbered by
    :meth:`FoamMesh.from_cycles` as the cycles meet them, follow.
    """
    regions = [regions[i] for i in np.argsort(order.hilbert_index(pts), kind="stable")]
    vals, first = np.unique(np.concatenate(regions), return_index=True)
    old = vals[np.argsort(first, kind="stable")]
    new = np.full(len(xy), -1, dtype=np.int64)
    new[old] = np.arange(old.size)
    return xy[old], [new[r] for r in regions]


def _poisson(rng: _RNG, n: int, shape: str, size: float) -> np.ndarray:
    if shape == "box":
        return rng.uniform(0.0, size, (n, 2))
    r = size * np.sqrt(rng.uniform(0.0, 1.0, n))
    phi = rng.uniform(0.0, 2 * np.pi, n)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi)])


def _einstein(rng: _RNG, n: int, shape: str, size: float, disorder: float) -> np.ndarray:
    area = size**2 if shape == "box" else np.pi * size**2
    a = np.sqrt(2.0 * area / (np.sqrt(3.0) * n))  # triangular lattice spacing for density n/area
    dy = a * np.sqrt(3.0) / 2.0
    if shape == "box":
        nx = max(1, int(round(size / a)))
        ny = max(1, int(round(size / dy)))
        i, j = np.meshgrid(np.arange(nx), np.arange(ny))
        x = (i + 0.5 + 0.5 * (j % 2) - 0.25) * (size / nx)
        y = (j + 0.5) * (size / ny)
        pts = np.column_stack([x.ravel(), y.ravel()])
    else:
        m = int(np.ceil(size / a)) + 2
        i, j = np.meshgrid(np.arange(-m, m + 1), np.arange(-m, m + 1))
        pts = np.column_stack([(i + 0.5 * (j % 2)).ravel() * a, j.ravel() * dy])
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) < size - 0.5 * a]
    pts = pts + rng.normal(0.0, disorder * a, pts.shape)
    return _inside(pts, shape, size)


def _inside(pts: np.ndarray, shape: str, size: float) -> np.ndarray:
    eps = 1e-9 * size
    if shape == "box":
        return np.clip(pts, eps, size - eps)
    r = np.hypot(pts[:, 0], pts[:, 1])
    scale = np.minimum(1.0, (size - eps) / np.maximum(r, eps))
    return pts * scale[:, None]


def _clipped_voronoi(pts: np.ndarray, shape: str, size: float) -> tuple[np.ndarray, list[np.ndarray]]:
    """Voronoi cells of ``pts`` clipped to the shape, by mirroring the seeds.

    A seed mirrored across a box side (or the circle, radially) puts its
    bisector exactly on that side; mirrors never cut deeper into the shape
    than the seeds they mirror, so the cells are the clipped Voronoi cells.
    Returns the used Voronoi vertices and each seed's cell as vertex indices.
    """
    n = len(pts)
    band = 4.0 * size / np.sqrt(max(n, 1))
    for band_k in (band, np.inf):
        mirrors = [pts]
        if shape == "box":
            x, y = pts[:, 0], pts[:, 1]
            for sel, m in (
                (x < band_k, np.column_stack([-x, y])),
                (x > size - band_k, np.column_stack([2 * size - x, y])),
                (y < band_k, np.column_stack([x, -y])),
                (y > size - band_k, np.column_stack([x, 2 * size - y])),
            ):
                mirrors.append(m[sel])
        else:
            r = np.hypot(pts[:, 0], pts[:, 1])
            sel = r > size - band_k
            rr = np.maximum(r[sel], 1e-12 * size)
            mirrors.append(pts[sel] * ((2 * size - rr) / rr)[:, None])
            if band_k == np.inf:
                mirrors.append(_guard_mirrors(pts, size, np.concatenate(mirrors)))
        try:
            vor = Voronoi(np.concatenate(mirrors))
        except QhullError:
            continue
        regions = [np.asarray(vor.regions[vor.point_region[i]], dtype=np.int64) for i in range(n)]
        used = np.unique(np.concatenate(regions))
        if used.size and used[0] < 0:
            continue
        v = vor.vertices[used]
        if shape == "box":
            inside = ((v > -1e-9 * size) & (v < size * (1 + 1e-9))).all()
        else:
            # The second pass also clips by the circumscribed 12-gon, so its cells are bounded and exact.
            inside = band_k == np.inf or bool((np.hypot(v[:, 0], v[:, 1]) < size * 1.2).all())
        if inside:
            remap = np.full(len(vor.vertices), -1, dtype=np.int64)
            remap[used] = np.arange(used.size)
            return v.copy(), [remap[r] for r in regions]
    if shape == "disk":
        raise ValueError(
            f"n_bubbles={n} seeds of a disk leave a cell unbounded (the outer seeds' directions have a gap of "
            "180 degrees or more); use more bubbles, another seed, or shape='box'"
        )
    raise TopologyError("Voronoi construction failed to enclose every cell")


def _guard_mirrors(pts: np.ndarray, size: float, taken: np.ndarray, k: int = 12) -> np.ndarray:
    """Every seed reflected across the ``k`` tangents of the circle of radius ``size`` at angles 2 pi j / k.

    Reflected across a line that misses the disk, a seed's bisector with its image is that line, and
    no point of the disk is nearer the image than the seed: the images clip the cells by the
    circumscribed ``k``-gon and change nothing inside it. Images within 1e-9 ``size`` of a point of
    ``taken`` (a radial mirror along the same direction) are dropped, as qhull needs distinct points.
    """
    ang = 2 * np.pi * np.arange(k) / k
    u = np.column_stack([np.cos(ang), np.sin(ang)])  # (k, 2) outward normals of the tangents
    depth = size - pts @ u.T  # (n, k) distance of each seed inside each tangent
    img = (pts[:, None, :] + 2 * depth[:, :, None] * u[None, :, :]).reshape(-1, 2)
    d, _ = cKDTree(taken).query(img)
    return img[d > 1e-9 * size]


def _polygon_centroids(xy: np.ndarray, regions: list[np.ndarray]) -> np.ndarray:
    u, v, face = _cycle_edges(regions)
    cross = xy[u, 0] * xy[v, 1] - xy[v, 0] * xy[u, 1]
    a = np.bincount(face, cross) / 2
    cx = np.bincount(face, cross * (xy[u, 0] + xy[v, 0])) / (6 * a)
    cy = np.bincount(face, cross * (xy[u, 1] + xy[v, 1])) / (6 * a)
    return np.column_stack([cx, cy])


def honeycomb(
    nx: int,
    ny: int,
    *,
    bubble_diameter: float = 5e-3,
    boundary: str = "pinned",
    pressure: float = P_ATM,
    gap: float = GAP,
    p_ext: float = P_ATM,
) -> FoamMesh:
    """A patch of ``nx`` by ``ny`` regular hexagons (flat films, 120 degree vertices).

    Hexagons are pointy-topped, rows offset by half a cell; the side ``s``
    gives the hexagon the area of a circle of ``bubble_diameter``:
    ``(3 sqrt 3 / 2) s^2 = pi d^2 / 4``. Hales' honeycomb theorem makes this
    the least perimeter per cell, ``2 sqrt(2) 3**0.25 sqrt(A)`` shared in halves.
    """
    if nx < 1 or ny < 1:
        raise ValueError(f"honeycomb needs nx, ny >= 1, got {nx}, {ny}")
    s = np.sqrt(2.0 * _mean_area(bubble_diameter) / (3.0 * np.sqrt(3.0)))
    w = np.sqrt(3.0) * s
    ang = np.pi / 6 + np.arange(6) * np.pi / 3
    corner = np.column_stack([np.cos(ang), np.sin(ang)]) * s
    polys = []
    for j in range(ny):
        for i in range(nx):
            c = np.array([(i + 0.5 * (j % 2)) * w, j * 1.5 * s])
            polys.append(c + corner)
    return from_polygons(polys, boundary=boundary, pressure=pressure, gap=gap, p_ext=p_ext)


def from_polygons(
    polygons: Sequence[Any],
    *,
    boundary: str = "free",
    pressure: float = P_ATM,
    gap: float = GAP,
    p_ext: float = P_ATM,
    tol: float = 1e-9,
) -> FoamMesh:
    """A foam whose bubbles are the given polygons; adjacent polygons share films.

    Parameters
    ----------
    polygons : sequence of shapely Polygons or (k, 2) coordinate lists
        One per bubble, either orientation, without holes. Corners closer
        than ``tol`` times the overall size are one vertex; a corner lying on
        another polygon's side splits that side.
    boundary : {"free", "pinned"}
        ``"free"``: corners where only two films would meet are merged, so two
        adjacent squares give a double bubble (two vertices, three films) with
        arc heights that keep each bubble's area. ``"pinned"``: outer corners
        are kept and pinned (a container); interior two-film corners are
        merged all the same.
    pressure, gap, p_ext : float
        Initial bubble pressure (Pa), plate gap (m), outside pressure (Pa).

    Raises
    ------
    TopologyError
        For a polygon with fewer than three corners, a non-finite coordinate,
        zero area, a self-intersection, or polygons that overlap.
    """
    rings = [_ring(p, k) for k, p in enumerate(polygons)]
    if not rings:
        raise TopologyError("from_polygons needs at least one polygon")
    pts = np.concatenate(rings)
    scale = float(np.ptp(pts, axis=0).max()) or 1.0
    # Snap coincident corners together.
    tree = cKDTree(pts)
    pairs = tree.query_pairs(tol * scale, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(pts), len(pts)))
    _, label = connected_components(graph, directed=False)
    uniq, inv = np.unique(label, return_inverse=True)
    xy = np.zeros((uniq.size, 2))
    np.add.at(xy, inv, pts)
    xy /= np.bincount(inv)[:, None]
    offs = np.r_[0, np.cumsum([len(r) for r in rings])]
    cycles = [_dedupe(inv[offs[k] : offs[k + 1]]) for k in range(len(rings))]
    cycles = _split_t_junctions(xy, cycles, tol * scale)
    for k, c in enumerate(cycles):
        if len(c) < 3:
            raise TopologyError(f"polygon {k} collapses to fewer than three corners after snapping")
    mesh = _assemble(xy, cycles, boundary=boundary, pressure=pressure, gap=gap, p_ext=p_ext)
    mesh.check()
    return mesh


def _ring(p: Any, k: int) -> np.ndarray:
    import shapely

    if isinstance(p, shapely.Polygon):
        if len(p.interiors):
            raise TopologyError(f"polygon {k} has a hole; a bubble cannot")
        c = np.asarray(p.exterior.coords, dtype=float)
    else:
        try:
            c = np.asarray(p, dtype=float)
        except (TypeError, ValueError) as e:
            raise TopologyError(f"polygon {k} is not a list of (x, y) corners: {e}") from None
    if c.ndim != 2 or c.shape[1] != 2:
        raise TopologyError(f"polygon {k} must be a (k, 2) array of corners, got shape {c.shape}")
    if len(c) > 1 and np.array_equal(c[0], c[-1]):
        c = c[:-1]
    if not np.isfinite(c).all():
        raise TopologyError(f"polygon {k} has a non-finite coordinate")
    if len(c) < 3:
        raise TopologyError(f"polygon {k} has {len(c)} corners; a bubble needs at least three")
    poly = shapely.Polygon(c)
    if np.linalg.matrix_rank(c - c.mean(axis=0), tol=1e-12 * float(np.ptp(c))) < 2 or poly.area <= 0 and poly.is_valid:
        raise TopologyError(f"polygon {k} has zero area")
    if not poly.is_valid:
        raise TopologyError(f"polygon {k} is not simple ({shapely.is_valid_reason(poly)})")
    return c


def _dedupe(c: np.ndarray) -> list[int]:
    keep = c != np.roll(c, 1)
    if not keep.any():
        return [int(c[0])]
    return [int(x) for x in c[keep]]


def _split_t_junctions(xy: np.ndarray, cycles: list[list[int]], tol: float) -> list[list[int]]:
    """Insert every vertex that lies on another polygon's side into that side."""
    import shapely

    segs = [(k, i) for k, c in enumerate(cycles) for i in range(len(c))]
    a = np.array([cycles[k][i] for k, i in segs])
    b = np.array([cycles[k][(i + 1) % len(cycles[k])] for k, i in segs])
    lines = shapely.linestrings(np.stack([xy[a], xy[b]], axis=1))
    points = shapely.points(xy)
    tree = shapely.STRtree(lines)
    pi, si = tree.query(points, predicate="dwithin", distance=tol)
    hit = (pi != a[si]) & (pi != b[si])
    if not hit.any():
        return cycles
    inserts: dict[tuple[int, int], list[tuple[float, int]]] = {}
    for p, s in zip(pi[hit], si[hit], strict=True):
        d = xy[b[s]] - xy[a[s]]
        t = float(np.dot(xy[p] - xy[a[s]], d) / np.dot(d, d))
        inserts.setdefault(segs[s], []).append((t, int(p)))
    out = []
    for k, c in enumerate(cycles):
        new: list[int] = []
        for i, v in enumerate(c):
            new.append(v)
            new += [p for _, p in sorted(inserts.get((k, i), []))]
        out.append(new)
    return out


def _assemble(
    xy: np.ndarray, cycles_in: Sequence[Any], *, boundary: str, pressure: float, gap: float, p_ext: float
) -> FoamMesh:
    """Merge two-film corners into arcs where allowed, then build the mesh."""
    if boundary not in ("pinned", "free"):
        raise ValueError(f"boundary must be 'pinned' or 'free', not {boundary!r}")
    # Counter-clockwise first, so a merged chain's area sign means "outward".
    cycles = [np.asarray(c, dtype=np.int64) for c in cycles_in]
    u, v, face = _cycle_edges(cycles)
    signed = np.bincount(face, weights=xy[u, 0] * xy[v, 1] - xy[v, 0] * xy[u, 1], minlength=len(cycles))
    if (signed < 0).any():
        cycles = [c[::-1].copy() if s < 0 else c for c, s in zip(cycles, signed, strict=True)]
        u, v, face = _cycle_edges(cycles)
    nv = len(xy)
    key = np.minimum(u, v) * nv + np.maximum(u, v)
    und, counts = np.unique(key, return_counts=True)
    ends = np.column_stack(divmod(und, nv))
    degree = np.bincount(ends.ravel(), minlength=nv)
    on_outside = np.zeros(nv, dtype=bool)
    on_outside[ends[counts == 1].ravel()] = True
    pinned = on_outside if boundary == "pinned" else np.zeros(nv, dtype=bool)
    keep = (degree != 2) | pinned
    # A bubble needs corners to hang its films on: keep three if it has none.
    n_kept = np.bincount(face, weights=keep[u], minlength=len(cycles))
    for c in (cycles[i] for i in np.flatnonzero(n_kept < 2)):
        k = keep[c]
        if k.sum() == 0:
            keep[c[[0, len(c) // 3, (2 * len(c)) // 3]]] = True
        elif k.sum() == 1:
            i = int(np.flatnonzero(k)[0])
            keep[c[(i + len(c) // 2) % len(c)]] = True
    if keep.all():
        used = np.unique(u)
        remap = np.full(nv, -1, dtype=np.int64)
        remap[used] = np.arange(used.size)
        return FoamMesh.from_cycles(
            xy[used],
            [remap[c] for c in cycles],
            pinned=pinned[used],
            pressure=pressure,
            gap=gap,
            p_ext=p_ext,
            boundary=boundary,
        )
    new_cycles, heights, labels, starts = _merge_chains(xy, cycles, keep)
    used = np.unique(starts)
    remap = np.full(nv, -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    return FoamMesh.from_cycles(
        xy[used],
        [remap[c] for c in new_cycles],
        heights=heights,
        edge_ids=labels,
        pinned=pinned[used],
        pressure=pressure,
        gap=gap,
        p_ext=p_ext,
        boundary=boundary,
    )


def _merge_chains(
    xy: np.ndarray, cycles: Sequence[np.ndarray], keep: np.ndarray
) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray], np.ndarray]:
    """Every cycle's runs between kept corners merged into one film each.

    Each (counter-clockwise) cycle is cut at its kept corners (every cycle has at
    least two); the run from one kept corner to the next becomes a film from the
    first to the last, with the arc height of the circle whose segment has the
    run's area (positive when the run bulges outward of this bubble; 0 for a run
    of one side). Films are labelled in the order they are first met, cycle by
    cycle from each cycle's first kept corner; a run seen from both sides gets
    one label. Returns per cycle the film start corners, heights and labels, and
    all start corners.
    """
    lens = np.array([len(c) for c in cycles], dtype=np.int64)
    flat = np.concatenate(cycles)
    starts = np.r_[0, np.cumsum(lens)[:-1]]
    face = np.repeat(np.arange(lens.size), lens)
    local = np.arange(flat.size) - starts[face]
    first = np.minimum.reduceat(np.where(keep[flat], local, flat.size), starts)
    rolled = np.empty_like(flat)  # every cycle rolled to start at its first kept corner
    rolled[starts[face] + (local - first[face]) % lens[face]] = flat
    s = np.flatnonzero(keep[rolled])  # run starts, in order
    cyc = face[s]
    e = np.r_[s[1:], flat.size]  # one past each run's last corner before the next kept one
    last = np.r_[cyc[1:] != cyc[:-1], True]  # the last run of its cycle ends at the cycle's start
    e[last] = starts[cyc[last]] + lens[cyc[last]]
    end = np.where(last, rolled[starts[cyc]], rolled[np.minimum(e, flat.size - 1)])
    a, b = rolled[s], end
    nv = xy.shape[0]
    key = np.minimum(a, b) * nv + np.maximum(a, b)
    height = np.zeros(s.size)
    canon: dict[tuple[int, ...], int] = {}
    for i in np.flatnonzero(e - s > 1):  # runs of two sides or more: an arc through them
        chain = np.r_[rolled[s[i] : e[i]], end[i]]
        p = xy[chain]
        # Area between the polyline and its chord, positive when it bulges outward of this bubble.
        area = 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
        chord = float(np.hypot(*(p[-1] - p[0])))
        height[i] = float(arcs.segment_area_to_height(np.array([chord]), np.array([area]))[0])
        t = tuple(int(x) for x in chain)
        key[i] = nv * nv + canon.setdefault(min(t, t[::-1]), len(canon))
    uniq, at, inv = np.unique(key, return_index=True, return_inverse=True)
    rank = np.empty(uniq.size, dtype=np.int64)
    rank[np.argsort(at, kind="stable")] = np.arange(uniq.size)  # labels by first appearance
    cuts = np.flatnonzero(np.r_[True, cyc[1:] != cyc[:-1]])[1:]
    return np.split(a, cuts), np.split(height, cuts), np.split(rank[inv.ravel()], cuts), a


def _cycle_edges(cycles: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flat ``(u, v, face)`` of every edge ``u -> v`` of every cycle."""
    lens = np.array([len(c) for c in cycles])
    u = np.concatenate(cycles)
    starts = np.r_[0, np.cumsum(lens)[:-1]]
    nxt = np.arange(u.size) + 1
    nxt[starts + lens - 1] = starts
    return u, u[nxt], np.repeat(np.arange(len(cycles)), lens)
