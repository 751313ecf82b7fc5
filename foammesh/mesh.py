"""`FoamMesh`: the half-edge foam stored as flat index arrays.

Storage (struct of arrays, as pmp-library and geometry-central keep it):

========================  ==========  ==============================================
array                     shape       meaning
========================  ==========  ==============================================
``xy``                    (nv, 2)     vertex positions (m, or px for images)
``pinned``                (nv,)       vertex held fixed by a container
``v_halfedge``            (nv,)       one outgoing half-edge; -1 marks a dead vertex
``he_origin``             (2 nf,)     origin vertex; -1 marks a dead film's half-edges
``he_next``/``he_prev``   (2 nf,)     the face cycle, counter-clockwise for bubbles
``he_bubble``             (2 nf,)     the face on the half-edge's left
``height``                (nf,)       signed arc height over the chord of ``2f``
``b_halfedge``            (nfaces,)   one half-edge of the face; -1 marks dead
``gas``                   (nfaces,)   gas content n R T (J); 0 on exterior faces
``exterior``              (nfaces,)   face is the outside of the foam
========================  ==========  ==============================================

Film ``f`` owns half-edges ``2f`` and ``2f + 1``: ``twin(h) = h ^ 1`` and
``film(h) = h >> 1``. Faces ``0 .. n_bubble_slots - 1`` are bubbles and the
exterior faces come after them, so a bubble id is its face index and stays so.
Arc heights follow the sign convention of :mod:`foammesh.arcs`.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _kernels, arcs, topology
from .check import check as _check
from .errors import TopologyError
from .handles import Bubble, Film, Vertex

if TYPE_CHECKING:
    import meshio
    import networkx
    import pyvista

    from .topology import T1Event, T2Event

#: Atmospheric pressure (Pa), the default outside pressure and initial bubble pressure.
P_ATM = 101325.0
#: Default plate gap of the Hele-Shaw cell (m).
GAP = 1e-3


class FoamMesh:
    """A 2D foam: bubbles bounded by circular-arc films meeting at vertices.

    Build one with :func:`foammesh.voronoi_foam`, :func:`foammesh.honeycomb`,
    :func:`foammesh.from_polygons` or :meth:`FoamMesh.from_cycles`. The arrays
    (see the module docstring) are public and may be read and written by
    kernels; topology changes go through :meth:`t1`, :meth:`t2` and
    :meth:`compact`, which keep :meth:`check` true.

    Attributes
    ----------
    gap : float
        Plate gap g (m); bubble volume is ``gap * area``.
    p_ext : float
        Pressure outside a free cluster (Pa).
    boundary : {"pinned", "free"}
        Whether the outer vertices form a container or a cluster floats in air.
    """

    def __init__(
        self,
        xy: np.ndarray,
        pinned: np.ndarray,
        v_halfedge: np.ndarray,
        he_origin: np.ndarray,
        he_next: np.ndarray,
        he_prev: np.ndarray,
        he_bubble: np.ndarray,
        height: np.ndarray,
        b_halfedge: np.ndarray,
        gas: np.ndarray,
        exterior: np.ndarray,
        *,
        gap: float = GAP,
        p_ext: float = P_ATM,
        boundary: str = "free",
    ) -> None:
        self.xy = np.ascontiguousarray(xy, dtype=np.float64)
        self.pinned = np.ascontiguousarray(pinned, dtype=np.bool_)
        self.v_halfedge = np.ascontiguousarray(v_halfedge, dtype=np.int64)
        self.he_origin = np.ascontiguousarray(he_origin, dtype=np.int64)
        self.he_next = np.ascontiguousarray(he_next, dtype=np.int64)
        self.he_prev = np.ascontiguousarray(he_prev, dtype=np.int64)
        self.he_bubble = np.ascontiguousarray(he_bubble, dtype=np.int64)
        self.height = np.ascontiguousarray(height, dtype=np.float64)
        self.b_halfedge = np.ascontiguousarray(b_halfedge, dtype=np.int64)
        self.gas = np.ascontiguousarray(gas, dtype=np.float64)
        self.exterior = np.ascontiguousarray(exterior, dtype=np.bool_)
        if boundary not in ("pinned", "free"):
            raise ValueError(f"boundary must be 'pinned' or 'free', not {boundary!r}")
        self.gap = float(gap)
        self.p_ext = float(p_ext)
        self.boundary = boundary
        n_ext = int(self.exterior.sum())
        self.n_bubble_slots = self.b_halfedge.shape[0] - n_ext
        if n_ext and not self.exterior[self.n_bubble_slots :].all():
            raise TopologyError("exterior faces must come after all bubbles")

    #: Names of the arrays that make up a mesh, in storage order.
    ARRAYS = (
        "xy",
        "pinned",
        "v_halfedge",
        "he_origin",
        "he_next",
        "he_prev",
        "he_bubble",
        "height",
        "b_halfedge",
        "gas",
        "exterior",
    )

    # ------------------------------------------------------------------ build
    @classmethod
    def from_cycles(
        cls,
        xy: np.ndarray,
        cycles: Sequence[Sequence[int] | np.ndarray],
        *,
        heights: Sequence[Sequence[float] | np.ndarray] | None = None,
        edge_ids: Sequence[Sequence[int] | np.ndarray] | None = None,
        pinned: np.ndarray | None = None,
        gas: np.ndarray | None = None,
        pressure: float = P_ATM,
        gap: float = GAP,
        p_ext: float = P_ATM,
        boundary: str = "free",
        oriented: bool = False,
    ) -> FoamMesh:
        """Build a foam from bubbles given as cycles of vertex indices.

        Parameters
        ----------
        xy : (nv, 2) array_like
            Vertex positions; every vertex must be used by some cycle.
        cycles : sequence of sequences of int
            One cycle of vertex indices per bubble (at least two vertices),
            either orientation; each is made counter-clockwise by its polygon
            area. Consecutive vertices are joined by a film; two bubbles sharing
            a film list its two vertices, in opposite directions.
        heights : sequence of sequences of float, optional
            Arc height of each edge ``cycle[i] -> cycle[i+1]``, positive when it
            bulges away from that bubble (in the given orientation). Default
            straight films.
        edge_ids : sequence of sequences of int, optional
            A film label for each edge ``cycle[i] -> cycle[i+1]``; the two
            bubbles sharing a film give it the same label. Needed only where
            two films join the same two vertices (a double bubble); default:
            films are told apart by their end vertices.
        oriented : bool
            The cycles already run counter-clockwise (the caller knows each bubble's
            true boundary, e.g. a reconstruction's pixel chains): they are used as given.
            Default False: every cycle of three or more vertices is oriented by its vertex
            polygon, which can wind the wrong way round a small concave bubble with
            bulging films.
        pinned : (nv,) bool, optional
            Pinned vertices; default: with ``boundary="pinned"`` every vertex
            on the outside, otherwise none.
        gas : (nb,) array_like, optional
            Gas content n R T (J) per bubble; default ``pressure * gap * area``.
        pressure, gap, p_ext : float
            Initial bubble pressure (Pa), plate gap (m), outside pressure (Pa).
        boundary : {"free", "pinned"}
            Cluster in air or foam in a container.

        Raises
        ------
        TopologyError
            If a directed edge is claimed by two bubbles, a vertex touches the
            outside more than once, a vertex is unused, or a coordinate is not finite.
        """
        xy = np.asarray(xy, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2:
            raise TopologyError(f"xy must have shape (nv, 2), got {xy.shape}")
        bad = np.flatnonzero(~np.isfinite(xy).all(axis=1))
        if bad.size:
            raise TopologyError(f"vertex {bad[0]} has a non-finite coordinate {xy[bad[0]].tolist()}")
        nv = xy.shape[0]
        nb = len(cycles)
        if nb == 0:
            raise TopologyError("a foam needs at least one bubble")
        lens = np.array([len(c) for c in cycles], dtype=np.int64)
        if (lens < 2).any():
            b = int(np.flatnonzero(lens < 2)[0])
            raise TopologyError(f"bubble {b} has fewer than two vertices")
        u = np.concatenate([np.asarray(c, dtype=np.int64) for c in cycles])
        if u.min() < 0 or u.max() >= nv:
            raise TopologyError(
                f"cycles refer to vertex {int(u.max() if u.max() >= nv else u.min())} outside 0..{nv - 1}"
            )
        starts = np.concatenate([[0], np.cumsum(lens)[:-1]])
        face = np.repeat(np.arange(nb), lens)
        pos = np.arange(u.size) - np.repeat(starts, lens)
        nxt_local = np.where(pos + 1 < np.repeat(lens, lens), np.arange(u.size) + 1, np.repeat(starts, lens))
        hh = np.zeros(u.size) if heights is None else np.concatenate([np.asarray(h, dtype=np.float64) for h in heights])
        if hh.size != u.size:
            raise TopologyError("heights must give one value per edge of every cycle")

        # Orient every cycle counter-clockwise by its polygon. A two-vertex cycle
        # has no polygon: its heights ("away from the bubble") fix its side.
        v = u[nxt_local]
        cross = xy[u, 0] * xy[v, 1] - xy[v, 0] * xy[u, 1]
        signed = np.bincount(face, weights=cross, minlength=nb)
        flip = (signed[face] < 0) & (np.repeat(lens, lens) > 2) & (not oriented)
        if flip.any():
            # Reversing a cycle swaps u and v and makes "away from the bubble" the other side.
            u, v = np.where(flip, v, u), np.where(flip, u, v)
            inv_next = np.empty_like(nxt_local)
            inv_next[nxt_local] = np.arange(u.size)
            nxt_local = np.where(flip, inv_next, nxt_local)
        if (u == v).any():
            i = int(np.flatnonzero(u == v)[0])
            raise TopologyError(f"bubble {face[i]} repeats vertex {u[i]} consecutively")

        # Films: one per label (default: per unordered vertex pair). The first
        # bubble edge seen of a film is half-edge 2f, the second (reversed) 2f+1.
        if edge_ids is None:
            labels_in = np.minimum(u, v) * nv + np.maximum(u, v)
            # One bubble running both ways between two vertices (a lens) has two films.
            order = np.lexsort((face, labels_in))
            same = (labels_in[order][1:] == labels_in[order][:-1]) & (face[order][1:] == face[order][:-1])
            labels_in[order[1:][same]] = nv * nv + np.arange(int(same.sum()))
        else:
            labels_in = np.concatenate([np.asarray(e, dtype=np.int64) for e in edge_ids])
            if labels_in.size != u.size:
                raise TopologyError("edge_ids must give one label per edge of every cycle")
        keys, film = np.unique(labels_in, return_inverse=True)
        film = film.ravel()
        nf = keys.size
        order = np.argsort(film, kind="stable")
        first = np.r_[True, film[order][1:] != film[order][:-1]]
        rank_sorted = np.arange(u.size) - np.maximum.accumulate(np.where(first, np.arange(u.size), 0))
        rank = np.empty(u.size, dtype=np.int64)
        rank[order] = rank_sorted
        if (rank > 1).any():
            i = int(np.flatnonzero(rank > 1)[0])
            raise TopologyError(
                f"the film between vertices {u[i]} and {v[i]} is claimed by more than two bubbles (overlapping bubbles)"
            )
        he = 2 * film + rank
        partner = np.full(2 * nf, -1, dtype=np.int64)
        partner[he] = np.arange(u.size)
        both = (partner[0::2] >= 0) & (partner[1::2] >= 0)
        i0, i1 = partner[0::2][both], partner[1::2][both]
        bad = (u[i0] != v[i1]) | (v[i0] != u[i1])
        if bad.any():
            i = int(i0[np.flatnonzero(bad)[0]])
            raise TopologyError(
                f"the film between vertices {u[i]} and {v[i]} is run the same way by two bubbles "
                "(overlapping bubbles, or inconsistent orientation)"
            )
        nh = 2 * nf
        he_origin = np.full(nh, -1, dtype=np.int64)
        he_origin[he] = u
        he_origin[he ^ 1] = v
        he_next = np.full(nh, -1, dtype=np.int64)
        he_next[he] = he[nxt_local]
        he_bubble = np.full(nh, -1, dtype=np.int64)
        he_bubble[he] = face
        height = np.zeros(nf)
        # Height to the right of half-edge he; for odd he the film's 2f-height is its negative.
        height[he >> 1] = np.where(he & 1, -hh, hh)

        # Outside half-edges: each follows the one leaving its end vertex.
        ext = np.flatnonzero(he_bubble < 0)
        if ext.size:
            out_of = np.full(nv, -1, dtype=np.int64)
            counts = np.bincount(he_origin[ext], minlength=nv)
            if (counts > 1).any():
                vv = int(np.flatnonzero(counts > 1)[0])
                raise TopologyError(f"vertex {vv} touches the outside more than once (bubbles meet only at a corner)")
            out_of[he_origin[ext]] = ext
            he_next[ext] = out_of[he_origin[ext ^ 1]]
            labels = np.full(nh, -2, dtype=np.int64)
            labels[ext] = -1
            n_ext = _kernels.label_cycles(he_next, nb, labels)
            if n_ext < 0:
                raise TopologyError("the outside boundary does not close into loops")
            he_bubble[ext] = labels[ext]
        else:
            n_ext = 0
        he_prev = np.empty(nh, dtype=np.int64)
        he_prev[he_next] = np.arange(nh)

        used = np.zeros(nv, dtype=bool)
        used[u] = True
        if not used.all():
            raise TopologyError(f"vertex {int(np.flatnonzero(~used)[0])} belongs to no bubble")
        v_halfedge = np.full(nv, -1, dtype=np.int64)
        v_halfedge[he_origin[::-1]] = np.arange(nh)[::-1]
        nfaces = nb + n_ext
        b_halfedge = np.full(nfaces, -1, dtype=np.int64)
        b_halfedge[he_bubble[::-1]] = np.arange(nh)[::-1]
        exterior = np.zeros(nfaces, dtype=bool)
        exterior[nb:] = True
        if pinned is None:
            pinned = np.zeros(nv, dtype=bool)
            if boundary == "pinned" and ext.size:
                pinned[he_origin[ext]] = True
        mesh = cls(
            xy,
            pinned,
            v_halfedge,
            he_origin,
            he_next,
            he_prev,
            he_bubble,
            height,
            b_halfedge,
            np.zeros(nfaces),
            exterior,
            gap=gap,
            p_ext=p_ext,
            boundary=boundary,
        )
        if gas is None:
            mesh.set_gas_from_pressure(pressure)
        else:
            g = np.asarray(gas, dtype=np.float64)
            if g.shape != (nb,):
                raise TopologyError(f"gas must have one value per bubble ({nb}), got shape {g.shape}")
            mesh.gas[:nb] = g
        return mesh

    def copy(self) -> FoamMesh:
        """A deep copy (all arrays copied)."""
        return FoamMesh(
            *(getattr(self, n).copy() for n in self.ARRAYS),
            gap=self.gap,
            p_ext=self.p_ext,
            boundary=self.boundary,
        )

    def set_gas_from_pressure(self, pressure: float = P_ATM, gamma: float = 1.0) -> None:
        """Set every bubble's gas content so its pressure is ``pressure`` (Pa) now."""
        a = self.bubble_areas()
        self.gas[: self.n_bubble_slots] = np.where(
            np.isfinite(a), pressure * (self.gap * np.nan_to_num(a)) ** gamma, 0.0
        )

    # ------------------------------------------------------------- counts, ids
    @property
    def n_vertices(self) -> int:
        """Number of live vertices."""
        return int((self.v_halfedge >= 0).sum())

    @property
    def n_films(self) -> int:
        """Number of live films."""
        return int((self.he_origin[0::2] >= 0).sum())

    @property
    def n_bubbles(self) -> int:
        """Number of live bubbles (the outside not counted)."""
        return int((self.b_halfedge[: self.n_bubble_slots] >= 0).sum())

    def vertex_ids(self) -> np.ndarray:
        """Ids of the live vertices."""
        return np.flatnonzero(self.v_halfedge >= 0)

    def film_ids(self) -> np.ndarray:
        """Ids of the live films."""
        return np.flatnonzero(self.he_origin[0::2] >= 0)

    def bubble_ids(self) -> np.ndarray:
        """Ids of the live bubbles (the outside not included)."""
        return np.flatnonzero(self.b_halfedge[: self.n_bubble_slots] >= 0)

    def exterior_ids(self) -> np.ndarray:
        """Face ids of the outside (one per boundary loop)."""
        return np.flatnonzero(self.exterior & (self.b_halfedge >= 0))

    # --------------------------------------------------------------- geometry
    def film_ends(self) -> np.ndarray:
        """``(nf, 2)`` vertex ids ``(origin[2f], origin[2f+1])``; -1 for dead films."""
        return self.he_origin.reshape(-1, 2)

    def film_arcs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Chord, signed half-angle, arc length, signed curvature of every film slot."""
        return arcs.film_arcs(self.xy, self.he_origin, self.height)

    def film_lengths(self) -> np.ndarray:
        """Arc length of every film slot (0 for dead films)."""
        return self.film_arcs()[2]

    def film_curvatures(self) -> np.ndarray:
        """Signed curvature (1/length) of every film, positive bulging away from ``bubble[2f]``."""
        return self.film_arcs()[3]

    def total_film_length(self) -> float:
        """Total arc length of all live films."""
        return float(self.film_lengths().sum())

    def face_areas(self) -> np.ndarray:
        """Exact area of every face slot, exterior faces included (negative)."""
        return arcs.face_areas(self.xy, self.he_origin, self.he_bubble, self.height, self.b_halfedge.shape[0])

    def bubble_areas(self) -> np.ndarray:
        """Exact area of every bubble slot (polygon + circular segments); NaN if dead."""
        a = self.face_areas()[: self.n_bubble_slots]
        a[self.b_halfedge[: self.n_bubble_slots] < 0] = np.nan
        return a

    def bubble_centroids(self) -> np.ndarray:
        """``(nb, 2)`` exact centroids of the arc-bounded bubbles; NaN if dead."""
        a, sx, sy = arcs.face_moments(self.xy, self.he_origin, self.he_bubble, self.height, self.b_halfedge.shape[0])
        nb = self.n_bubble_slots
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.column_stack([sx[:nb] / a[:nb], sy[:nb] / a[:nb]])
        c[self.b_halfedge[:nb] < 0] = np.nan
        return c

    def bubble_perimeters(self) -> np.ndarray:
        """Sum of the arc lengths around every bubble slot; NaN if dead."""
        p = arcs.face_perimeters(self.xy, self.he_origin, self.he_bubble, self.height, self.b_halfedge.shape[0])
        p = p[: self.n_bubble_slots]
        p[self.b_halfedge[: self.n_bubble_slots] < 0] = np.nan
        return p

    def bubble_pressures(self, gamma: float = 1.0) -> np.ndarray:
        """Ideal-gas pressure ``gas / (gap * area)**gamma`` (Pa) of every bubble slot."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.gas[: self.n_bubble_slots] / (self.gap * self.bubble_areas()) ** gamma

    def bubble_sides(self) -> np.ndarray:
        """Number of films around every bubble slot (0 if dead)."""
        return _kernels.cycle_lengths(self.he_next, self.he_bubble, self.b_halfedge)[: self.n_bubble_slots]

    def vertex_degrees(self) -> np.ndarray:
        """Number of films at every vertex slot (0 if dead)."""
        return _kernels.vertex_degrees(self.he_origin, self.xy.shape[0])

    def halfedge_tangents(self) -> np.ndarray:
        """``(2 nf, 2)`` unit tangent of each half-edge's arc at its origin."""
        return arcs.halfedge_tangents(self.xy, self.he_origin, self.height)

    def vertex_angles(self) -> np.ndarray:
        """Angles (rad) between consecutive arc tangents around every vertex.

        Returns ``(nv, 3)``: for a trivalent vertex the three angles, in
        counter-clockwise order starting from ``v_halfedge[v]``, summing to
        ``2 pi``; NaN where a vertex has fewer than three films or is dead.
        """
        t = self.halfedge_tangents()
        nv = self.xy.shape[0]
        out = np.full((nv, 3), np.nan)
        deg = self.vertex_degrees()
        vs = np.flatnonzero(deg == 3)
        h0 = self.v_halfedge[vs]
        # Around a vertex, next[twin(h)] is the clockwise neighbour of h; go the other way.
        h1 = self.he_prev[h0] ^ 1
        h2 = self.he_prev[h1] ^ 1
        ang = [np.arctan2(t[h, 1], t[h, 0]) for h in (h0, h1, h2, h0)]
        for k in range(3):
            out[vs, k] = np.mod(ang[k + 1] - ang[k], 2 * np.pi)
        return out

    def sample_films(self, points_per_film: int = 16) -> np.ndarray:
        """``(nf, n, 2)`` points along every film slot (NaN for dead films), for output."""
        nf = self.height.shape[0]
        out = np.full((nf, points_per_film, 2), np.nan)
        ends = self.film_ends()
        for f in self.film_ids():
            a, b = ends[f]
            out[f] = arcs.sample_arc(self.xy[a], self.xy[b], self.height[f], points_per_film)
        return out

    # ---------------------------------------------------------------- handles
    def vertex(self, i: int) -> Vertex:
        """Handle of vertex ``i``."""
        return Vertex(self, self._alive("vertex", i, self.v_halfedge))

    def film(self, i: int) -> Film:
        """Handle of film ``i``."""
        return Film(self, self._alive("film", i, self.he_origin[0::2]))

    def bubble(self, i: int) -> Bubble:
        """Handle of bubble ``i`` (the outside faces are not bubbles)."""
        return Bubble(self, self._alive("bubble", i, self.b_halfedge[: self.n_bubble_slots]))

    def vertices(self) -> Iterator[Vertex]:
        """Handles of all live vertices, by id."""
        return (Vertex(self, int(i)) for i in self.vertex_ids())

    def films(self) -> Iterator[Film]:
        """Handles of all live films, by id."""
        return (Film(self, int(i)) for i in self.film_ids())

    def bubbles(self) -> Iterator[Bubble]:
        """Handles of all live bubbles, by id."""
        return (Bubble(self, int(i)) for i in self.bubble_ids())

    @staticmethod
    def _alive(kind: str, i: Any, marker: np.ndarray) -> int:
        i = int(i)
        if not 0 <= i < marker.shape[0]:
            raise IndexError(f"{kind} {i} does not exist (ids 0..{marker.shape[0] - 1})")
        if marker[i] < 0:
            raise IndexError(f"{kind} {i} has been removed")
        return i

    # -------------------------------------------------------------- topology
    def check(self, geometry: bool = False, near: float | None = None) -> None:
        """Raise :class:`TopologyError` naming the first broken invariant.

        With ``geometry=True`` also check positive bubble areas and that no
        two films cross, a second meeting of two films within ``near`` (mesh
        units; default round-off) of a vertex they share excepted. See
        :func:`foammesh.check.check` and :func:`foammesh.check.check_geometry`.
        """
        _check(self, geometry=geometry, near=near)

    def can_t1(self, film: int) -> bool:
        """Whether :meth:`t1` would accept ``film`` (boundary films of a free cluster included)."""
        return topology.t1_refusal(self, film) is None

    def t1(self, film: int, length: float | None = None) -> T1Event:
        """Neighbour swap on ``film``; see :func:`foammesh.topology.t1`."""
        return topology.t1(self, film, length=length)

    def t2(self, bubble: int) -> T2Event:
        """Remove a three-sided bubble into a vertex; see :func:`foammesh.topology.t2`."""
        return topology.t2(self, bubble)

    def compact(self) -> dict[str, np.ndarray]:
        """Renumber live elements densely; see :func:`foammesh.topology.compact`."""
        return topology.compact(self)

    # -------------------------------------------------------------------- I/O
    def to_meshio(self, points_per_film: int = 16) -> meshio.Mesh:
        """The foam as a :class:`meshio.Mesh`; see :func:`foammesh.vtk.to_meshio`."""
        from .vtk import to_meshio

        return to_meshio(self, points_per_film=points_per_film)

    def to_pyvista(self, points_per_film: int = 16) -> pyvista.UnstructuredGrid:
        """The foam as a :class:`pyvista.UnstructuredGrid`."""
        from .vtk import to_pyvista

        return to_pyvista(self, points_per_film=points_per_film)

    def bubble_graph(self) -> networkx.Graph:
        """Bubbles as nodes, an edge per shared film; see :func:`foammesh.graphs.bubble_graph`."""
        from .graphs import bubble_graph

        return bubble_graph(self)

    def vertex_graph(self) -> networkx.Graph:
        """Vertices as nodes, films as edges; see :func:`foammesh.graphs.vertex_graph`."""
        from .graphs import vertex_graph

        return vertex_graph(self)

    def __repr__(self) -> str:
        return (
            f"FoamMesh({self.n_bubbles} bubbles, {self.n_films} films, {self.n_vertices} vertices, "
            f"boundary={self.boundary!r})"
        )
