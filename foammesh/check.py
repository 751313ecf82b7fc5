"""`check()`: every invariant of the half-edge foam, stated once.

Combinatorial invariants (always checked, in this order; the first broken one
is raised as a :class:`TopologyError` naming the element):

1. array shapes agree (``2 nf`` half-edges, ``nv`` vertices, faces);
2. every coordinate and height of a live element is finite;
3. ``twin(h) = h ^ 1`` is an involution without fixed points, alive with ``h``;
4. ``next`` and ``prev`` are inverse on live half-edges;
5. ``origin[next[h]] == origin[twin(h)]`` (origin consistent with prev/twin);
6. a film joins two distinct vertices; every face cycle closes, carries one
   face id, and its face points to one of its half-edges;
7. the fan around every vertex closes; interior vertices have degree 3,
   vertices on the outside degree 2 or 3;
8. Euler: ``V - E + F = 2 C`` for ``C`` connected components, every face (bubbles and exterior
   faces) counted: each face is one cycle (6.), so no face holds two components and each
   component with its own faces is a sphere's cell complex (``V - E + F = 2``), its outside
   one exterior face per boundary loop (a foam of several separate foams, e.g. a frame
   holding several, has one exterior face each, as :meth:`FoamMesh.from_cycles` builds it);
9. bubbles have at least two sides.

Geometric invariants (``geometry=True``): every bubble area is positive and
no two films cross: two films of one vertex if their arcs meet again (exact, outside a margin
``near`` around the vertex, see :func:`check_geometry`), any other two by their sampled arcs
(shapely's STR tree); of several components none lies inside a bubble of another (that
bubble's one cycle would not bound its gas: its area would hold the other foam's).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from . import _kernels
from .errors import TopologyError

if TYPE_CHECKING:
    from .mesh import FoamMesh

_MESSAGES = {
    1: "half-edge {i}: next is out of range or dead",
    2: "half-edge {i}: prev[next[h]] != h (next and prev are not inverse)",
    3: "half-edge {i}: next[h] lies on another face",
    4: "half-edge {i}: origin[next[h]] != origin[twin(h)]",
    5: "vertex {i}: its half-edge does not start at it",
    6: "bubble {i}: its half-edge is not on it",
    7: "half-edge {i}: alive while its twin is dead (twin is not an involution)",
    8: "film {i}: both ends at one vertex",
    9: "bubble {i}: its cycle does not close",
    10: "half-edge {i}: starts at a dead or unknown vertex",
    11: "half-edge {i}: lies on a dead or unknown face",
}


def check(mesh: FoamMesh, geometry: bool = False, near: float | None = None) -> None:
    """Raise :class:`TopologyError` naming the first broken invariant of ``mesh``.

    See the module docstring for the list. ``geometry=True`` adds positive
    areas and no crossing films (:func:`check_geometry`, with its margin ``near``
    around a vertex two films share, in mesh units; default round-off).
    """
    nv = mesh.xy.shape[0]
    nh = mesh.he_origin.shape[0]
    nfaces = mesh.b_halfedge.shape[0]
    shapes = {
        "xy": (nv, 2),
        "pinned": (nv,),
        "v_halfedge": (nv,),
        "he_next": (nh,),
        "he_prev": (nh,),
        "he_bubble": (nh,),
        "height": (nh // 2,),
        "gas": (nfaces,),
        "exterior": (nfaces,),
    }
    if nh % 2:
        raise TopologyError(f"odd number of half-edges ({nh})")
    for name, shape in shapes.items():
        if getattr(mesh, name).shape != shape:
            raise TopologyError(f"array {name} has shape {getattr(mesh, name).shape}, expected {shape}")

    live_v = mesh.v_halfedge >= 0
    bad = np.flatnonzero(live_v & ~np.isfinite(mesh.xy).all(axis=1))
    if bad.size:
        raise TopologyError(f"vertex {bad[0]}: non-finite position {mesh.xy[bad[0]].tolist()}")
    live_f = mesh.he_origin[0::2] >= 0
    bad = np.flatnonzero(live_f & ~np.isfinite(mesh.height))
    if bad.size:
        raise TopologyError(f"film {bad[0]}: non-finite arc height {mesh.height[bad[0]]}")

    code, i = _kernels.check_arrays(
        mesh.he_origin, mesh.he_next, mesh.he_prev, mesh.he_bubble, mesh.v_halfedge, mesh.b_halfedge
    )
    if code:
        raise TopologyError(_MESSAGES[code].format(i=i))
    cycles = _kernels.count_face_cycles(mesh.he_origin, mesh.he_next, mesh.he_bubble, nfaces)
    live_b = mesh.b_halfedge >= 0
    bad = np.flatnonzero(live_b & (cycles != 1))
    if bad.size:
        raise TopologyError(f"face {bad[0]}: its id is carried by {cycles[bad[0]]} cycles, not one")

    deg = _kernels.vertex_degrees(mesh.he_origin, nv)
    v = _kernels.vertex_rings_ok(mesh.he_origin, mesh.he_next, mesh.v_halfedge, deg)
    if v >= 0:
        raise TopologyError(f"vertex {v}: the fan of films around it does not close")
    live_h = mesh.he_origin >= 0
    on_out = np.zeros(nv, dtype=bool)
    on_out[mesh.he_origin[live_h & mesh.exterior[np.maximum(mesh.he_bubble, 0)]]] = True
    bad = np.flatnonzero(live_v & ~on_out & (deg != 3))
    if bad.size:
        raise TopologyError(f"vertex {bad[0]}: interior vertex of degree {deg[bad[0]]}, not 3")
    bad = np.flatnonzero(live_v & on_out & ((deg < 2) | (deg > 3)))
    if bad.size:
        raise TopologyError(f"vertex {bad[0]}: boundary vertex of degree {deg[bad[0]]}, not 2 or 3")

    n_v, n_e, n_f = int(live_v.sum()), int(live_f.sum()), int(live_b.sum())
    n_comp = np.unique(_components(mesh, np.flatnonzero(live_f))[live_v]).size
    if n_v - n_e + n_f != 2 * n_comp:
        raise TopologyError(
            f"Euler characteristic V - E + F = {n_v} - {n_e} + {n_f} = {n_v - n_e + n_f}, "
            f"expected {2 * n_comp} for {n_comp} component(s) (2 each, its exterior faces counted)"
        )
    sides = _kernels.cycle_lengths(mesh.he_next, mesh.he_bubble, mesh.b_halfedge)
    bad = np.flatnonzero(live_b & ~mesh.exterior & (sides < 2))
    if bad.size:
        raise TopologyError(f"bubble {bad[0]}: only {sides[bad[0]]} side")

    if geometry:
        check_geometry(mesh, near=near)


def check_geometry(mesh: FoamMesh, points_per_film: int = 24, near: float | None = None) -> None:
    """Raise :class:`TopologyError` for a non-positive bubble area or crossing films.

    Two films that share a vertex cross when their arcs meet again on both films, farther than
    ``near`` from that vertex (in both coordinates): decided exactly, circle against circle
    (:func:`foammesh.crossings.crossings_at_vertices`, the solvers' test), since two polylines
    from one vertex miss a second meeting nearer to it than their first samples and may meet where
    two nearly tangent arcs do not. Every other pair of films is compared on arcs sampled at
    ``points_per_film`` points (shapely's STR tree).

    Parameters
    ----------
    mesh : FoamMesh
        The foam.
    points_per_film : int
        Samples per film of the pairs that share no vertex.
    near : float, optional
        Margin (mesh units) around a shared vertex inside which a second meeting of its films is
        not a crossing. Default: round-off, 1e-9 of the foam's extent (the arcs as drawn). A state
        of the dynamics is checked with the solver's T1 length (``Params.t1_length``), the size of
        the Plateau border the vertex stands for: the model's films are arcs meeting at a point,
        but a real film ends at the border's liquid, a T1 length from the vertex, and the
        dynamics resolve nothing smaller (a film shorter than that flips). Two films of a vertex
        that meet again within that distance enclose a wedge of gas thinner than the border,
        which the border's liquid fills: the films touch inside the border, they do not cross.
        The evolver's contacts (:mod:`solvers.dynamics.contact`) act on meetings beyond it.

    Raises
    ------
    TopologyError
        Naming the bubble of non-positive area, the two crossing films, or a vertex of a
        component lying inside a bubble of another component.
    """
    import shapely

    from .crossings import crossings_at_vertices, round_off

    areas = mesh.bubble_areas()
    bad = np.flatnonzero(np.isfinite(areas) & (areas <= 0))
    if bad.size:
        raise TopologyError(f"bubble {bad[0]}: area {areas[bad[0]]:.6g} is not positive")
    margin = round_off(mesh) if near is None else float(near)
    at_v = crossings_at_vertices(mesh.xy, mesh.he_origin, mesh.he_next, mesh.v_halfedge, mesh.height, margin)
    if at_v.shape[0]:
        raise TopologyError(f"films {at_v[0, 0]} and {at_v[0, 1]} cross")
    fids = mesh.film_ids()
    pts = mesh.sample_films(points_per_film)[fids]
    lines = shapely.linestrings(pts)
    tree = shapely.STRtree(lines)
    left, right = tree.query(lines, predicate="intersects")
    keep = left < right
    left, right = left[keep], right[keep]
    ends = mesh.he_origin.reshape(-1, 2)[fids]
    for i, j in zip(left, right, strict=True):
        if set(ends[i].tolist()) & set(ends[j].tolist()):
            continue  # decided exactly above
        raise TopologyError(f"films {fids[i]} and {fids[j]} cross")
    _check_not_nested(mesh, pts, fids)


def _components(mesh: FoamMesh, fids: np.ndarray) -> np.ndarray:
    """The connected component of each vertex slot in the graph of the films ``fids``."""
    nv = mesh.xy.shape[0]
    ends = mesh.he_origin.reshape(-1, 2)[fids]
    graph = sp.coo_matrix((np.ones(len(ends)), (ends[:, 0], ends[:, 1])), shape=(nv, nv))
    return connected_components(graph, directed=False)[1]


def _check_not_nested(mesh: FoamMesh, pts: np.ndarray, fids: np.ndarray) -> None:
    """Raise :class:`TopologyError` if a component of ``mesh`` lies inside a bubble of another.

    ``pts`` are the sampled arcs of the live films ``fids`` (from half-edge ``2f``'s origin). One
    vertex stands for its component: components do not cross (checked before), so one inside a
    bubble has every vertex there.
    """
    import shapely

    from .vtk import _cycle_order

    comp = _components(mesh, fids)
    live_v = np.flatnonzero(mesh.v_halfedge >= 0)
    first = np.unique(comp[live_v], return_index=True)[1]
    if first.size < 2:
        return
    rep = live_v[first]
    bubbles = np.flatnonzero((mesh.b_halfedge >= 0) & ~mesh.exterior)
    hes, counts = _cycle_order(mesh.he_next, mesh.b_halfedge, bubbles)
    row = np.full(mesh.height.shape[0], -1, dtype=np.int64)
    row[fids] = np.arange(fids.size)
    # each half-edge's arc from its origin, its end left to the next half-edge
    arc = pts[row[hes >> 1]]
    arc = np.where((hes & 1)[:, None, None].astype(bool), arc[:, ::-1], arc)[:, :-1]
    ring_of = np.repeat(np.arange(bubbles.size), counts * arc.shape[1])
    polys = shapely.polygons(shapely.linearrings(arc.reshape(-1, 2), indices=ring_of))
    inside, bub = shapely.STRtree(polys).query(shapely.points(mesh.xy[rep]), predicate="within")
    owner = comp[mesh.he_origin[mesh.b_halfedge[bubbles[bub]]]]
    bad = np.flatnonzero(owner != comp[rep[inside]])
    if bad.size:
        k = bad[0]
        raise TopologyError(
            f"vertex {rep[inside[k]]}'s component lies inside bubble {bubbles[bub[k]]} of another component "
            "(a bubble's cycle must bound its gas alone)"
        )
