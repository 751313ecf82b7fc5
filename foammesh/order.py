"""Numbering a foam along a space-filling curve, so that neighbours have near ids.

A Voronoi foam built from random seeds numbers its bubbles in the seeds' random
order, and its vertices and films in whatever order the tessellation gave them.
Every kernel that walks films -> vertices -> bubbles (forces, the Jacobian, the
crossing check, the Schur reduction of the heights) then reads memory at random
once the arrays outgrow the cache. :func:`renumber` gives the same foam with its
bubbles in the order of their centroids along a Hilbert curve, each bubble's
vertices and films numbered as the bubbles are first met, so that elements near
in the plane are near in memory. :func:`foammesh.voronoi_foam` builds its foams
in this order (``numbering="hilbert"``, from its seeds); :func:`renumber` gives
it to a foam from elsewhere (a file, an Evolver dump, a foam built in the seeds'
order). Do it before the dynamics, not during them: the ids are the ones the
trajectory, the T1 log and the VTK output name.

Renumbering changes ids and nothing else: areas, film lengths, heights (with
their sign: half-edge ``2f`` stays the first half-edge of its film), gas,
pinning and the cycles are the same up to the permutation.
"""

from __future__ import annotations

import numpy as np

from .mesh import FoamMesh

#: Bits per coordinate of the Hilbert curve: a 65536 x 65536 grid over the foam's bounding box.
HILBERT_BITS = 16


def hilbert_index(points: np.ndarray, bits: int = HILBERT_BITS) -> np.ndarray:
    """Position of every point along a Hilbert curve over the points' bounding box.

    Parameters
    ----------
    points : (n, 2) float array
        Points (any unit); NaN is not allowed.
    bits : int
        Bits per coordinate: the box is cut into ``2**bits`` cells a side.

    Returns
    -------
    (n,) int64 array
        The curve index of each point's cell; sorting by it walks the cells so
        that consecutive cells share a side.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (n, 2), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("points must be finite")
    if not 1 <= bits <= 31:
        raise ValueError(f"bits must be in 1 .. 31, got {bits}")
    side = 1 << bits
    if p.shape[0] == 0:
        return np.zeros(0, dtype=np.int64)
    lo = p.min(axis=0)
    span = max(float((p.max(axis=0) - lo).max()), np.finfo(float).tiny)
    cell = np.minimum(((p - lo) / span * side).astype(np.int64), side - 1)
    x, y = cell[:, 0].copy(), cell[:, 1].copy()
    d = np.zeros(p.shape[0], dtype=np.int64)
    s = side >> 1
    while s > 0:  # the classic rotate-and-flip walk, one level of the curve a pass
        rx = (x & s) > 0
        ry = (y & s) > 0
        d += s * s * ((3 * rx) ^ ry)
        flip = ~ry & rx
        x = np.where(flip, side - 1 - x, x)
        y = np.where(flip, side - 1 - y, y)
        swap = ~ry
        x, y = np.where(swap, y, x), np.where(swap, x, y)
        s >>= 1
    return d


def spatial_order(mesh: FoamMesh) -> dict[str, np.ndarray]:
    """New ids for a foam's live elements along a Hilbert curve of its bubbles' centroids.

    Bubbles are ordered by their centroids' :func:`hilbert_index`; exterior
    faces keep their order after them. Vertices and films take their ids in the
    order they are first met walking the bubbles' half-edges in that order.

    Returns
    -------
    dict
        ``{"vertex": old -> new, "film": ..., "bubble": ...}`` as
        :func:`foammesh.topology.compact` returns them (the last over all face
        slots, exterior included), -1 for dead elements.
    """
    nb = mesh.n_bubble_slots
    b_alive = mesh.b_halfedge >= 0
    live_bubbles = np.flatnonzero(b_alive[:nb])
    cen = mesh.bubble_centroids()[live_bubbles]
    bubbles = live_bubbles[np.argsort(hilbert_index(cen), kind="stable")]
    faces = np.r_[bubbles, nb + np.flatnonzero(b_alive[nb:])]
    bmap = np.full(b_alive.size, -1, dtype=np.int64)
    bmap[faces] = np.arange(faces.size)
    live_h = np.flatnonzero(mesh.he_origin >= 0)
    walk = live_h[np.argsort(bmap[mesh.he_bubble[live_h]], kind="stable")]
    return {
        "vertex": _first_met(mesh.he_origin[walk], mesh.v_halfedge.size),
        "film": _first_met(walk >> 1, mesh.he_origin.size // 2),
        "bubble": bmap,
    }


def _first_met(seq: np.ndarray, n: int) -> np.ndarray:
    """``old -> new`` numbering the values of ``seq`` in the order they first occur; -1 for absent ones."""
    vals, first = np.unique(seq, return_index=True)
    new = np.full(n, -1, dtype=np.int64)
    new[vals[np.argsort(first, kind="stable")]] = np.arange(vals.size)
    return new


def renumber(mesh: FoamMesh, maps: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """Renumber a foam's live elements in place (dead slots dropped); by default along :func:`spatial_order`.

    Parameters
    ----------
    mesh : FoamMesh
        The foam; changed in place.
    maps : dict, optional
        ``{"vertex", "film", "bubble"}``: old -> new ids, each a permutation of
        the live elements onto ``0 .. n_live - 1`` with -1 for the dead ones;
        bubbles must stay before exterior faces. Default :func:`spatial_order`.

    Returns
    -------
    dict
        The maps used, as :func:`foammesh.topology.compact` returns them.

    Raises
    ------
    ValueError
        If a map has the wrong length, misses a live element, numbers a dead
        one, is not a permutation, or puts an exterior face before a bubble.
        The mesh is then unchanged.
    """
    if maps is None:
        maps = spatial_order(mesh)
    v_alive = mesh.v_halfedge >= 0
    f_alive = mesh.he_origin[0::2] >= 0
    b_alive = mesh.b_halfedge >= 0
    vmap = _checked(maps, "vertex", v_alive)
    fmap = _checked(maps, "film", f_alive)
    bmap = _checked(maps, "bubble", b_alive)
    if (bmap[: mesh.n_bubble_slots][b_alive[: mesh.n_bubble_slots]] >= int(b_alive[: mesh.n_bubble_slots].sum())).any():
        raise ValueError("the bubble map puts an exterior face before a bubble")
    hmap = np.full(mesh.he_origin.size, -1, dtype=np.int64)
    h = np.flatnonzero(np.repeat(f_alive, 2))
    hmap[h] = 2 * fmap[h >> 1] + (h & 1)

    def place(new_of: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
        out = np.empty((n, *values.shape[1:]), dtype=values.dtype)
        alive = new_of >= 0
        out[new_of[alive]] = values[alive]
        return out

    def ids(m: np.ndarray, x: np.ndarray) -> np.ndarray:
        return np.where(x >= 0, m[np.maximum(x, 0)], -1)

    nv, nh, nf = int(v_alive.sum()), int(h.size), int(b_alive.sum())
    mesh.xy = place(vmap, mesh.xy, nv)
    mesh.pinned = place(vmap, mesh.pinned, nv)
    mesh.v_halfedge = place(vmap, ids(hmap, mesh.v_halfedge), nv)
    mesh.he_origin = place(hmap, ids(vmap, mesh.he_origin), nh)
    mesh.he_next = place(hmap, ids(hmap, mesh.he_next), nh)
    mesh.he_prev = place(hmap, ids(hmap, mesh.he_prev), nh)
    mesh.he_bubble = place(hmap, ids(bmap, mesh.he_bubble), nh)
    mesh.height = place(fmap, mesh.height, nh // 2)
    mesh.b_halfedge = place(bmap, ids(hmap, mesh.b_halfedge), nf)
    mesh.gas = place(bmap, mesh.gas, nf)
    mesh.exterior = place(bmap, mesh.exterior, nf)
    mesh.n_bubble_slots = int((~mesh.exterior).sum())
    return {"vertex": vmap, "film": fmap, "bubble": bmap}


def _checked(maps: dict[str, np.ndarray], kind: str, alive: np.ndarray) -> np.ndarray:
    if kind not in maps:
        raise ValueError(f"maps needs a {kind!r} map")
    m = np.asarray(maps[kind])
    if m.shape != alive.shape or not np.issubdtype(m.dtype, np.integer):
        raise ValueError(f"the {kind} map must be {alive.size} integers (one per {kind} slot), got {m.dtype} {m.shape}")
    m = m.astype(np.int64)
    if (m[~alive] != -1).any():
        raise ValueError(f"the {kind} map numbers a dead {kind}: dead slots must map to -1")
    live = m[alive]
    if live.size and (live.min() < 0 or not np.array_equal(np.sort(live), np.arange(live.size))):
        raise ValueError(
            f"the {kind} map is not a permutation of the {live.size} live {kind}s onto 0 .. {live.size - 1}"
        )
    return m
