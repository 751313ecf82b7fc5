"""Thin handles over a `FoamMesh`: (mesh, index) pairs with circulators.

Handles hold no data of their own; they read the mesh's arrays when asked, so
a handle stays valid (and current) across moves of the vertices. A T1 keeps
every id, so handles survive it too; a T2 kills one bubble and two vertices.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from . import arcs

if TYPE_CHECKING:
    from .mesh import FoamMesh


class _Handle:
    __slots__ = ("mesh", "id")

    def __init__(self, mesh: FoamMesh, id: int) -> None:
        self.mesh = mesh
        self.id = int(id)

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other.mesh is self.mesh and other.id == self.id

    def __hash__(self) -> int:
        return hash((type(self).__name__, id(self.mesh), self.id))

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.id})"


class Vertex(_Handle):
    """A vertex (Plateau border) where films meet."""

    __slots__ = ()

    @property
    def xy(self) -> np.ndarray:
        """Position (a view into ``mesh.xy``)."""
        return self.mesh.xy[self.id]

    @property
    def pinned(self) -> bool:
        """Whether the vertex is held fixed."""
        return bool(self.mesh.pinned[self.id])

    def halfedges(self) -> Iterator[int]:
        """Outgoing half-edges, counter-clockwise."""
        m = self.mesh
        h0 = int(m.v_halfedge[self.id])
        h = h0
        while True:
            yield h
            h = int(m.he_prev[h]) ^ 1
            if h == h0:
                return

    def films(self) -> list[Film]:
        """The films at this vertex, counter-clockwise."""
        return [Film(self.mesh, h >> 1) for h in self.halfedges()]

    def bubbles(self) -> list[Bubble]:
        """The bubbles around this vertex (the outside left out), counter-clockwise."""
        m = self.mesh
        return [Bubble(m, b) for b in (int(m.he_bubble[h]) for h in self.halfedges()) if not m.exterior[b]]

    def neighbors(self) -> list[Vertex]:
        """The vertices joined to this one by a film."""
        m = self.mesh
        return [Vertex(m, int(m.he_origin[h ^ 1])) for h in self.halfedges()]

    def vertices(self) -> list[Vertex]:
        """Same as :meth:`neighbors`: the vertices one film away."""
        return self.neighbors()

    @property
    def degree(self) -> int:
        """Number of films at the vertex."""
        return sum(1 for _ in self.halfedges())

    @property
    def on_boundary(self) -> bool:
        """Whether the outside is one of the faces around the vertex."""
        m = self.mesh
        return any(m.exterior[m.he_bubble[h]] for h in self.halfedges())


class Film(_Handle):
    """A soap film: a circular arc between two vertices, separating two faces."""

    __slots__ = ()

    @property
    def halfedge(self) -> int:
        """Half-edge ``2f``; the height's sign is relative to it."""
        return 2 * self.id

    def vertices(self) -> tuple[Vertex, Vertex]:
        """End vertices ``(origin[2f], origin[2f+1])``."""
        m = self.mesh
        return Vertex(m, int(m.he_origin[2 * self.id])), Vertex(m, int(m.he_origin[2 * self.id + 1]))

    def faces(self) -> tuple[int, int]:
        """Face ids on the left of ``2f`` and of ``2f+1`` (exterior faces included)."""
        m = self.mesh
        return int(m.he_bubble[2 * self.id]), int(m.he_bubble[2 * self.id + 1])

    def bubbles(self) -> list[Bubble]:
        """The (one or two) bubbles the film separates; the outside is left out."""
        m = self.mesh
        return [Bubble(m, b) for b in self.faces() if not m.exterior[b]]

    @property
    def on_boundary(self) -> bool:
        """Whether the film faces the outside."""
        return any(self.mesh.exterior[b] for b in self.faces())

    @property
    def height(self) -> float:
        """Signed arc height (see :mod:`foammesh.arcs`)."""
        return float(self.mesh.height[self.id])

    def _arc(self) -> tuple[float, float]:
        m = self.mesh
        a, b = m.he_origin[2 * self.id], m.he_origin[2 * self.id + 1]
        c = float(np.hypot(*(m.xy[b] - m.xy[a])))
        return c, float(arcs.half_angle(c, m.height[self.id]))

    @property
    def chord(self) -> float:
        """Distance between the two end vertices."""
        return self._arc()[0]

    @property
    def length(self) -> float:
        """Arc length."""
        c, t = self._arc()
        return c * float(arcs.length_factor(t))

    @property
    def curvature(self) -> float:
        """Signed curvature ``2 sin(theta) / chord``."""
        c, t = self._arc()
        return 2.0 * np.sin(t) / c if c > 0 else 0.0

    def films(self) -> list[Film]:
        """Films sharing a vertex with this one."""
        out = []
        for v in self.vertices():
            out += [f for f in v.films() if f.id != self.id]
        return out

    def neighbors(self) -> list[Film]:
        """Same as :meth:`films`: the films sharing a vertex with this one."""
        return self.films()

    @property
    def midpoint(self) -> np.ndarray:
        """The point of the arc halfway along it (not the chord's midpoint)."""
        return self.points(3)[1]

    def points(self, n: int = 16) -> np.ndarray:
        """``(n, 2)`` points along the arc, from ``origin[2f]`` to ``origin[2f+1]``."""
        a, b = self.vertices()
        return arcs.sample_arc(a.xy, b.xy, self.height, n)


class Bubble(_Handle):
    """A bubble: a face of the half-edge foam bounded by films."""

    __slots__ = ()

    def halfedges(self) -> Iterator[int]:
        """Half-edges of the bubble's counter-clockwise cycle."""
        m = self.mesh
        h0 = int(m.b_halfedge[self.id])
        h = h0
        while True:
            yield h
            h = int(m.he_next[h])
            if h == h0:
                return

    def films(self) -> list[Film]:
        """Films around the bubble, counter-clockwise."""
        return [Film(self.mesh, h >> 1) for h in self.halfedges()]

    def vertices(self) -> list[Vertex]:
        """Vertices around the bubble, counter-clockwise."""
        m = self.mesh
        return [Vertex(m, int(m.he_origin[h])) for h in self.halfedges()]

    def neighbors(self) -> list[Bubble]:
        """Bubbles sharing a film with this one (the outside left out), in order."""
        m = self.mesh
        out: list[Bubble] = []
        for h in self.halfedges():
            b = int(m.he_bubble[h ^ 1])
            if not m.exterior[b] and all(o.id != b for o in out):
                out.append(Bubble(m, b))
        return out

    @property
    def n_sides(self) -> int:
        """Number of films around the bubble."""
        return sum(1 for _ in self.halfedges())

    @property
    def on_boundary(self) -> bool:
        """Whether a film of the bubble faces the outside."""
        m = self.mesh
        return any(m.exterior[m.he_bubble[h ^ 1]] for h in self.halfedges())

    @property
    def area(self) -> float:
        """Exact area (polygon plus circular segments)."""
        return float(self.mesh.bubble_areas()[self.id])

    @property
    def centroid(self) -> np.ndarray:
        """Exact centroid of the arc-bounded region."""
        return self.mesh.bubble_centroids()[self.id]

    @property
    def perimeter(self) -> float:
        """Total arc length around the bubble."""
        return float(sum(f.length for f in self.films()))

    @property
    def gas(self) -> float:
        """Gas content n R T (J)."""
        return float(self.mesh.gas[self.id])

    @property
    def pressure(self) -> float:
        """Ideal-gas pressure (Pa) with gamma = 1."""
        return self.gas / (self.mesh.gap * self.area)
