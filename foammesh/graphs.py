"""The foam as networkx graphs: bubbles and their contacts, vertices and their films.

Both graphs use the mesh's stable ids as node labels, so a node keeps its
label through T1s (and dead elements are simply absent).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import networkx as nx
import numpy as np

if TYPE_CHECKING:
    from .mesh import FoamMesh


def _on_outside(mesh: FoamMesh) -> np.ndarray:
    """Bool per bubble slot: has a film facing an exterior face."""
    nb = mesh.n_bubble_slots
    live = mesh.he_origin >= 0
    face = mesh.he_bubble
    twin_face = face.reshape(-1, 2)[:, ::-1].ravel()
    out = np.zeros(nb, dtype=bool)
    sel = live & (face >= 0) & (face < nb) & (twin_face >= nb)
    out[face[sel]] = True
    return out


def bubble_graph(mesh: FoamMesh) -> nx.Graph:
    """Bubbles as nodes, one edge per pair of bubbles that share at least one film.

    Nodes are the live bubble ids, with attributes ``area`` (exact, mesh
    units squared), ``centroid`` (a length-2 array), ``n_sides`` (films around
    the bubble, those facing the outside included) and ``on_boundary``
    (whether it has a film facing the outside). The outside is not a node.
    Each edge has ``films`` (sorted list of the shared film ids; usually one)
    and ``length`` (their total arc length).
    """
    g = nx.Graph()
    ids = mesh.bubble_ids()
    area = mesh.bubble_areas()
    cen = mesh.bubble_centroids()
    sides = mesh.bubble_sides()
    outside = _on_outside(mesh)
    g.add_nodes_from(
        (
            int(b),
            {
                "area": float(area[b]),
                "centroid": cen[b].copy(),
                "n_sides": int(sides[b]),
                "on_boundary": bool(outside[b]),
            },
        )
        for b in ids
    )
    nb = mesh.n_bubble_slots
    fids = mesh.film_ids()
    pair = mesh.he_bubble.reshape(-1, 2)[fids]
    inner = (pair[:, 0] < nb) & (pair[:, 1] < nb)
    fids, pair = fids[inner], np.sort(pair[inner], axis=1)
    length = mesh.film_lengths()
    for f, (a, b) in zip(fids.tolist(), pair.tolist(), strict=True):
        if g.has_edge(a, b):
            d = g.edges[a, b]
            d["films"].append(f)
            d["length"] += float(length[f])
        else:
            g.add_edge(a, b, films=[f], length=float(length[f]))
    return g


def vertex_graph(mesh: FoamMesh) -> nx.MultiGraph:
    """Vertices as nodes, films as edges (a multigraph: two films may join the same vertices).

    Nodes are the live vertex ids with attributes ``xy`` (a length-2 array)
    and ``pinned``. Each film ``f`` is the edge ``(origin[2f], origin[2f+1], key=f)``
    with attributes ``film`` (its id), ``length`` (arc length), ``height``
    (signed arc height over the chord from the first to the second vertex of
    ``film_ends()[f]``, the sign convention of :mod:`foammesh.arcs`) and
    ``bubbles`` (the faces left of ``2f`` and ``2f+1``; ids ``>= n_bubble_slots``
    are the outside).
    """
    g = nx.MultiGraph()
    vids = mesh.vertex_ids()
    g.add_nodes_from((int(v), {"xy": mesh.xy[v].copy(), "pinned": bool(mesh.pinned[v])}) for v in vids)
    fids = mesh.film_ids()
    ends = mesh.film_ends()[fids]
    faces = mesh.he_bubble.reshape(-1, 2)[fids]
    length = mesh.film_lengths()[fids]
    height = mesh.height[fids]
    g.add_edges_from(
        (
            int(a),
            int(b),
            int(f),
            {"film": int(f), "length": float(ln), "height": float(h), "bubbles": (int(lf), int(rt))},
        )
        for f, (a, b), (lf, rt), ln, h in zip(fids, ends, faces, length, height, strict=True)
    )
    return g
