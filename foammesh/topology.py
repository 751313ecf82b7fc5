"""Topology operations on a `FoamMesh`: T1 neighbour swaps, T2 removals, compaction.

Every operation states its preconditions first and validates all of them
before touching an array, so a refused operation leaves the mesh bit-for-bit
as it was. The rewiring is a numba kernel over the flat arrays, shared by the
single-film Python call and the batched one the solver uses.

T1 on film ``f`` (``h = 2f`` from ``a`` to ``b``, ``t = 2f+1`` back)::

        \\  L  /                 \\ L  /
       D  a--b  C     ->      D   b   C        L, R lose contact;
        /  R  \\                   |            C, D gain it.
                                   a
                                 / R \\

The film turns 90 degrees about its midpoint, counter-clockwise when
``origin[2f]`` has the smaller vertex id and clockwise otherwise, and half-edge
``2f`` then starts at the other vertex. A second T1 on the same film therefore
turns it back: the connectivity and, at the same length, the vertex positions
are restored exactly, so vertex trajectories stay continuous.

**Boundary T1s.** The outside of a free cluster (an exterior face) is one of
the four faces ``L, R, C, D`` like any other, as in Surface Evolver's pop; at
most one of the four may be the outside. Two configurations, each the other's
inverse:

- *leaving the boundary*: ``R`` (or ``L``) is the outside, so the film lies on
  the cluster's edge. The bubble on its other side leaves the boundary (it must
  keep at least three sides), its two neighbours along the boundary ``C`` and
  ``D`` gain a film, and the outside loses one side. The vertex turned to the
  outside's side stays on the boundary (faces ``C, D`` and the outside); the
  other becomes interior.
- *joining the boundary*: ``C`` (or ``D``) is the outside, so the film joins two
  bubbles ``L, R`` and one of its ends is on the cluster's edge. ``L`` and ``R``
  lose contact (each must keep at least three sides), and the bubble at the
  interior end (which must not touch the outside yet) gains a film with the
  outside.

Refused: a film with two of its four faces outside, i.e. one joining two
bubbles with both ends on the edge (a bridge: the T1 would cut the cluster in
two) or one touching two boundary loops; and everything an interior T1 refuses.

**Walls.** In a container (``boundary="pinned"``) the wall vertices are pinned,
and a T1 never moves a pinned vertex: a film on the wall (both ends pinned) and
a film from an interior vertex to a wall vertex are refused, with reason "an
end vertex is pinned". The wall is not a sliding boundary: a wall film keeps
its ends, and a film ending on the wall may shrink but does not T1 (nor does
a T2 remove a bubble with a pinned vertex). The rules read
``pinned`` and the exterior flags only, not ``mesh.boundary``: unpinned
vertices on a container's outside T1 as a free cluster's do.

Geometry: the other films keep their heights, so a T1 on a long, strongly
curved film (for instance at a cluster's corner) can make films cross; a T1
on a short film (the solver's, below its threshold length) does not.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numba import njit

from . import arcs
from .errors import T1Error

if TYPE_CHECKING:
    from .mesh import FoamMesh

_T1_REASONS = {
    1: "film {f} does not exist or has been removed",
    2: "two of the four faces around film {f} are the outside (the T1 would cut the cluster in two)",
    3: "an end vertex of film {f} is not trivalent",
    4: "an end vertex of film {f} is pinned (films on a container wall, or ending on it, do not T1)",
    5: "the four faces around film {f} are not distinct",
    6: "a bubble sharing film {f} has three or fewer sides and would lose one",
    7: "the faces at the ends of film {f} already share a film",
}


class T1Event(NamedTuple):
    """Record of one T1.

    Attributes
    ----------
    film : int
        The flipped film (its id is kept).
    vertices : tuple of int
        Its two vertices (ids kept).
    lost : tuple of int
        The two faces that shared the film before and lose contact.
    gained : tuple of int
        The two faces at the film's ends that now share it.

    A face id ``>= mesh.n_bubble_slots`` is the outside (a boundary T1); at
    most one of the four is.
    position : numpy.ndarray
        Midpoint of the film (mesh units), unchanged by the T1.
    """

    film: int
    vertices: tuple[int, int]
    lost: tuple[int, int]
    gained: tuple[int, int]
    position: np.ndarray

    @property
    def bubbles(self) -> tuple[int, int, int, int]:
        """The four faces around the film: ``lost + gained``."""
        return self.lost + self.gained


@dataclass(frozen=True)
class T2Event:
    """Record of one T2: ``bubble`` vanished into ``vertex`` at ``position``."""

    bubble: int
    vertex: int
    removed_vertices: tuple[int, int]
    removed_films: tuple[int, int, int]
    neighbors: tuple[int, int, int]
    position: np.ndarray


@njit(cache=True)
def _face_len_at_most(he_next, h0, limit):
    n = 1
    h = he_next[h0]
    while h != h0 and n <= limit:
        n += 1
        h = he_next[h]
    return n


@njit(cache=True)
def t1_code(he_origin, he_next, he_prev, he_bubble, exterior, pinned, f):
    """0 if a T1 on film ``f`` is allowed, else the refusal code (see ``_T1_REASONS``)."""
    nf = he_origin.shape[0] // 2
    if f < 0 or f >= nf or he_origin[2 * f] < 0:
        return 1
    h = 2 * f
    t = h + 1
    L = he_bubble[h]
    R = he_bubble[t]
    a = he_origin[h]
    b = he_origin[t]
    h_n = he_next[h]
    h_p = he_prev[h]
    t_n = he_next[t]
    t_p = he_prev[t]
    # Trivalent: clockwise, the fan around b is t -> h_n -> twin(t_p) -> t, and
    # around a it is h -> t_n -> twin(h_p) -> h; a third distinct film closes each.
    if t_p == h or h_p == t or he_next[h_n ^ 1] != (t_p ^ 1) or he_next[t_n ^ 1] != (h_p ^ 1):
        return 3
    if h_n == t or t_n == h:
        return 3
    if pinned[a] or pinned[b]:
        return 4
    C = he_bubble[h_n ^ 1]
    D = he_bubble[t_n ^ 1]
    # The outside is one of the four faces like any other, but only one of them.
    if exterior[L] + exterior[R] + exterior[C] + exterior[D] > 1:
        return 2
    if L in (R, C, D) or C == D or R in (C, D):
        return 5
    if (not exterior[L] and _face_len_at_most(he_next, h, 4) <= 3) or (
        not exterior[R] and _face_len_at_most(he_next, t, 4) <= 3
    ):
        return 6
    # C and D must not already share a film: walk the cycle of one that is a
    # bubble (short, unlike the outside's) looking for the other across.
    h0 = (t_n ^ 1) if exterior[C] else (h_n ^ 1)
    other = C if exterior[C] else D
    g = h0
    while True:
        if he_bubble[g ^ 1] == other:
            return 7
        g = he_next[g]
        if g == h0:
            break
    return 0


@njit(cache=True, inline="always")
def _splice(he_next, he_prev, p, x, n):
    # Put half-edge x between p and n in their face cycle.
    he_next[p] = x
    he_prev[x] = p
    he_next[x] = n
    he_prev[n] = x


@njit(cache=True)
def t1_apply(xy, he_origin, he_next, he_prev, he_bubble, height, v_halfedge, b_halfedge, f, length):
    """Rewire an allowed T1 on film ``f`` (call ``t1_code`` first).

    ``length <= 0`` keeps the chord length. Returns ``(L, R, C, D)``: the
    faces that lose and gain contact.
    """
    h = 2 * f
    t = h + 1
    a = he_origin[h]
    b = he_origin[t]
    h_n = he_next[h]
    h_p = he_prev[h]
    t_n = he_next[t]
    t_p = he_prev[t]
    L = he_bubble[h]
    R = he_bubble[t]
    C = he_bubble[h_n ^ 1]
    D = he_bubble[t_n ^ 1]
    ax, ay = xy[a, 0], xy[a, 1]
    bx, by = xy[b, 0], xy[b, 1]
    mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
    dx, dy = bx - ax, by - ay
    c = np.hypot(dx, dy)
    if c > 0.0:
        # Left normal of h points into L.
        nx, ny = -dy / c, dx / c
    else:
        # Coincident ends: point towards L's two neighbouring vertices, away from R's.
        p = he_origin[h_n ^ 1]
        q = he_origin[h_p]
        r = he_origin[t_n ^ 1]
        s = he_origin[t_p]
        nx = xy[p, 0] + xy[q, 0] - xy[r, 0] - xy[s, 0]
        ny = xy[p, 1] + xy[q, 1] - xy[r, 1] - xy[s, 1]
        nn = np.hypot(nx, ny)
        nx, ny = (nx / nn, ny / nn) if nn > 0 else (0.0, 1.0)
    ell = length if length > 0.0 else c
    c_in = h_n ^ 1  # x1 -> b, in C
    c_out = t_p ^ 1  # b -> y1, in C
    d_in = t_n ^ 1  # y2 -> a, in D
    d_out = h_p ^ 1  # a -> x2, in D
    # L and R close up around the film; C and D take it in.
    he_next[h_p] = h_n
    he_prev[h_n] = h_p
    he_next[t_p] = t_n
    he_prev[t_n] = t_p
    if a < b:
        # Counter-clockwise turn: a goes to R's side, b to L's; b keeps the
        # L|C film and takes D|L, a keeps R|D and takes C|R; h joins C.
        up, down = b, a
        h_in, h_out, t_in, t_out = c_in, c_out, d_in, d_out
        he_origin[d_out] = b
        he_origin[c_out] = a
    else:
        # Clockwise turn, the mirror image: a goes to L's side, b to R's; h joins D.
        up, down = a, b
        h_in, h_out, t_in, t_out = d_in, d_out, c_in, c_out
        he_origin[h_n] = a
        he_origin[t_n] = b
    xy[up, 0], xy[up, 1] = mx + 0.5 * ell * nx, my + 0.5 * ell * ny
    xy[down, 0], xy[down, 1] = mx - 0.5 * ell * nx, my - 0.5 * ell * ny
    _splice(he_next, he_prev, h_in, h, h_out)
    _splice(he_next, he_prev, t_in, t, t_out)
    he_bubble[h] = he_bubble[h_in]
    he_bubble[t] = he_bubble[t_in]
    he_origin[h] = b
    he_origin[t] = a
    height[f] = 0.0
    v_halfedge[a] = t
    v_halfedge[b] = h
    if b_halfedge[L] == h:
        b_halfedge[L] = h_n
    if b_halfedge[R] == t:
        b_halfedge[R] = t_n
    return L, R, C, D


@njit(cache=True)
def t1_batch(
    xy, he_origin, he_next, he_prev, he_bubble, height, v_halfedge, b_halfedge, exterior, pinned, films, length
):
    """Apply T1s on ``films`` in order, skipping refused ones.

    Returns ``(codes, quads)``: the refusal code per film (0 = done) and the
    ``(L, R, C, D)`` faces of each done T1 (-1 where refused).
    """
    n = films.shape[0]
    codes = np.zeros(n, dtype=np.int64)
    quads = np.full((n, 4), -1, dtype=np.int64)
    for i in range(n):
        f = films[i]
        code = t1_code(he_origin, he_next, he_prev, he_bubble, exterior, pinned, f)
        codes[i] = code
        if code == 0:
            L, R, C, D = t1_apply(xy, he_origin, he_next, he_prev, he_bubble, height, v_halfedge, b_halfedge, f, length)
            quads[i, 0], quads[i, 1], quads[i, 2], quads[i, 3] = L, R, C, D
    return codes, quads


@njit(cache=True)
def t1_one(xy, he_origin, he_next, he_prev, he_bubble, height, v_halfedge, b_halfedge, exterior, pinned, f, length):
    """Check and apply one T1 in a single compiled call.

    Returns ``(code, a, b, L, R, C, D, mx, my)``: the refusal code (0 = done),
    the film's vertices, the faces that lose and gain contact and the midpoint.
    """
    code = t1_code(he_origin, he_next, he_prev, he_bubble, exterior, pinned, f)
    if code != 0:
        return code, -1, -1, -1, -1, -1, -1, 0.0, 0.0
    a = he_origin[2 * f]
    b = he_origin[2 * f + 1]
    mx = 0.5 * (xy[a, 0] + xy[b, 0])
    my = 0.5 * (xy[a, 1] + xy[b, 1])
    L, R, C, D = t1_apply(xy, he_origin, he_next, he_prev, he_bubble, height, v_halfedge, b_halfedge, f, length)
    return 0, a, b, L, R, C, D, mx, my


def _t1_arrays(mesh: FoamMesh) -> tuple[np.ndarray, ...]:
    # The arrays a T1 reads and writes, in the kernels' argument order.
    return (
        mesh.xy,
        mesh.he_origin,
        mesh.he_next,
        mesh.he_prev,
        mesh.he_bubble,
        mesh.height,
        mesh.v_halfedge,
        mesh.b_halfedge,
        mesh.exterior,
        mesh.pinned,
    )


def t1_refusal(mesh: FoamMesh, film: int) -> str | None:
    """Why a T1 on ``film`` is not allowed, or ``None`` if it is."""
    code = t1_code(mesh.he_origin, mesh.he_next, mesh.he_prev, mesh.he_bubble, mesh.exterior, mesh.pinned, int(film))
    return None if code == 0 else _T1_REASONS[code].format(f=film)


def t1(mesh: FoamMesh, film: int, length: float | None = None) -> T1Event:
    """Neighbour swap (T1) on ``film``, in place.

    Preconditions: the film is alive; both ends are trivalent and not pinned;
    the four faces around it are distinct and at most one of them is the
    outside; the bubbles sharing it (not the outside) have at least four sides
    each; the two faces at its ends do not already share a film. A film on
    the outside of a free cluster, or with an end on it, T1s as described in
    the module docstring (boundary T1s); films on or at a pinned wall do not.

    The film keeps its id and its two vertices; it is turned by 90 degrees
    about its midpoint, straightened (height 0) and given ``length`` (mesh
    units; default: its chord length). The other films keep their heights.

    Raises
    ------
    T1Error
        If a precondition fails; the mesh is then unchanged.
    """
    if length is not None and not (np.isfinite(length) and length > 0):
        raise T1Error(f"T1 refused: new length {length!r} of film {film} must be positive and finite")
    f = int(film)
    code, a, b, L, R, C, D, mx, my = t1_one(*_t1_arrays(mesh), f, -1.0 if length is None else float(length))
    if code:
        raise T1Error(f"T1 refused: {_T1_REASONS[code].format(f=film)}")
    return T1Event(f, (a, b), (L, R), (C, D), np.array([mx, my]))


def t1_many(mesh: FoamMesh, films: np.ndarray, length: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """T1s on many films in one compiled loop; refused ones are skipped.

    Returns ``(done, quads)``: a bool per film and ``(n, 4)`` faces
    ``(L, R, C, D)`` (lost, lost, gained, gained), -1 where refused. Boundary
    T1s are included; the outside appears as its exterior face id.
    """
    films = np.ascontiguousarray(films, dtype=np.int64)
    codes, quads = t1_batch(*_t1_arrays(mesh), films, -1.0 if length is None else float(length))
    return codes == 0, quads


def t2(mesh: FoamMesh, bubble: int) -> T2Event:
    """Remove a three-sided bubble, merging its three vertices into one (T2).

    Preconditions: ``bubble`` is a live bubble with exactly three films, its
    three vertices are trivalent and not pinned, and its three neighbouring
    faces are distinct and each keeps at least two sides after losing one.
    The surviving vertex is the bubble's first vertex, placed at the bubble's
    centroid; the other two vertices, the three films and the bubble are
    marked dead (ids are not reused; see :func:`compact`).

    Raises
    ------
    T1Error
        If a precondition fails; the mesh is then unchanged.
    """
    nb = mesh.n_bubble_slots
    b = int(bubble)
    if not 0 <= b < nb or mesh.b_halfedge[b] < 0:
        raise T1Error(f"T2 refused: bubble {b} does not exist or has been removed")
    e = [int(mesh.b_halfedge[b])]
    for _ in range(3):
        e.append(int(mesh.he_next[e[-1]]))
    if e[3] != e[0] or len(set(e[:3])) != 3:
        raise T1Error(f"T2 refused: bubble {b} has {mesh.bubble(b).n_sides} sides, not 3")
    e = e[:3]
    verts = [int(mesh.he_origin[h]) for h in e]
    out = [_outgoing(mesh, v) for v in verts]  # each vertex's half-edges (no whole-mesh pass)
    if any(len(o) != 3 for o in out):
        raise T1Error(f"T2 refused: a vertex of bubble {b} is not trivalent")
    if any(mesh.pinned[v] for v in verts):
        raise T1Error(f"T2 refused: a vertex of bubble {b} is pinned")
    nbrs = [int(mesh.he_bubble[h ^ 1]) for h in e]
    if len(set(nbrs)) != 3:
        raise T1Error(f"T2 refused: the neighbours of bubble {b} are not three distinct faces")
    for n in nbrs:  # the neighbours' side counts and the centroid from their own half-edges (no whole-mesh pass)
        if n < nb and (sides_n := _cycle_length(mesh, int(mesh.b_halfedge[n]))) <= 2:
            raise T1Error(f"T2 refused: neighbour {n} of bubble {b} has only {sides_n} sides")
    pos = _face_centroid(mesh, e)

    keep = verts[0]
    # Each neighbour's cycle skips the removed film: prev(twin) -> next(twin).
    for h in e:
        tw = h ^ 1
        p, n = int(mesh.he_prev[tw]), int(mesh.he_next[tw])
        mesh.he_next[p] = n
        mesh.he_prev[n] = p
        fc = int(mesh.he_bubble[tw])
        if mesh.b_halfedge[fc] == tw:
            mesh.b_halfedge[fc] = n
    for o in out:
        mesh.he_origin[o] = keep
    for h in e:
        mesh.he_origin[h] = -1
        mesh.he_origin[h ^ 1] = -1
        mesh.he_next[h] = mesh.he_next[h ^ 1] = -1
        mesh.he_prev[h] = mesh.he_prev[h ^ 1] = -1
        mesh.he_bubble[h] = mesh.he_bubble[h ^ 1] = -1
        mesh.height[h >> 1] = 0.0
    mesh.xy[keep] = pos
    mesh.v_halfedge[keep] = min(h for o in out for h in o if mesh.he_origin[h] == keep)  # the first, as before
    for v in verts[1:]:
        mesh.v_halfedge[v] = -1
        mesh.xy[v] = np.nan
    mesh.b_halfedge[b] = -1
    mesh.gas[b] = 0.0
    return T2Event(b, keep, (verts[1], verts[2]), tuple(h >> 1 for h in e), tuple(nbrs), pos)  # type: ignore[arg-type]


def _outgoing(mesh: FoamMesh, v: int, limit: int = 64) -> list[int]:
    """The half-edges out of vertex ``v`` (around it by ``he_prev`` and the twin), at most ``limit``."""
    h0 = h = int(mesh.v_halfedge[v])
    out: list[int] = []
    while h >= 0 and len(out) < limit:
        out.append(h)
        h = int(mesh.he_prev[h]) ^ 1
        if h == h0:
            break
    return out


def _cycle_length(mesh: FoamMesh, start: int) -> int:
    """Half-edges in the face cycle through half-edge ``start``."""
    n, h = 1, int(mesh.he_next[start])
    while h != start:
        n, h = n + 1, int(mesh.he_next[h])
    return n


def _face_centroid(mesh: FoamMesh, halfedges: list[int]) -> np.ndarray:
    """Exact centroid of the face bounded by ``halfedges``: :meth:`FoamMesh.bubble_centroids`'s value for it,
    bit for bit (the same half-edges, reference point and order), without the pass over every face."""
    # Over its films only, in id order (the whole mesh's half-edge order, so the same sums and reference point).
    films = np.array(sorted({h >> 1 for h in halfedges}), dtype=np.int64)
    he = np.column_stack([2 * films, 2 * films + 1]).ravel()
    face = np.full(he.size, -1, dtype=mesh.he_bubble.dtype)
    face[np.isin(he, halfedges)] = 0
    a, sx, sy = arcs.face_moments(mesh.xy, mesh.he_origin[he], face, mesh.height[films], 1)
    return np.array([sx[0] / a[0], sy[0] / a[0]])


def compact(mesh: FoamMesh) -> dict[str, np.ndarray]:
    """Renumber the live vertices, films and faces densely, in place.

    Order is kept (a live element with a smaller id keeps a smaller id).
    Returns the maps ``{"vertex": old -> new, "film": ..., "bubble": ...}``
    (the last over all face slots, exterior included), -1 for dead elements.
    """
    v_alive = mesh.v_halfedge >= 0
    f_alive = mesh.he_origin[0::2] >= 0
    b_alive = mesh.b_halfedge >= 0
    vmap = np.full(v_alive.size, -1, dtype=np.int64)
    vmap[v_alive] = np.arange(v_alive.sum())
    fmap = np.full(f_alive.size, -1, dtype=np.int64)
    fmap[f_alive] = np.arange(f_alive.sum())
    bmap = np.full(b_alive.size, -1, dtype=np.int64)
    bmap[b_alive] = np.arange(b_alive.sum())
    h_alive = np.repeat(f_alive, 2)
    hmap = np.full(h_alive.size, -1, dtype=np.int64)
    hmap[h_alive] = np.arange(h_alive.sum())

    def remap(m: np.ndarray, x: np.ndarray) -> np.ndarray:
        return np.where(x >= 0, m[np.maximum(x, 0)], -1)

    mesh.xy = mesh.xy[v_alive].copy()
    mesh.pinned = mesh.pinned[v_alive].copy()
    mesh.v_halfedge = remap(hmap, mesh.v_halfedge[v_alive])
    mesh.he_origin = remap(vmap, mesh.he_origin[h_alive])
    mesh.he_next = remap(hmap, mesh.he_next[h_alive])
    mesh.he_prev = remap(hmap, mesh.he_prev[h_alive])
    mesh.he_bubble = remap(bmap, mesh.he_bubble[h_alive])
    mesh.height = mesh.height[f_alive].copy()
    mesh.b_halfedge = remap(hmap, mesh.b_halfedge[b_alive])
    mesh.gas = mesh.gas[b_alive].copy()
    mesh.exterior = mesh.exterior[b_alive].copy()
    mesh.n_bubble_slots = int((~mesh.exterior).sum())
    return {"vertex": vmap, "film": fmap, "bubble": bmap}
