"""A doomed bubble shrunk to a point in one go: squeezed below the T1 length, T1s to three sides, a T2.

The coarsening (:mod:`solvers.dynamics.coarsen`) removes a bubble that would fall below its vanishing
area within a gas step at once. A removal that is refused (a film that cannot flip, a T2 refused)
leaves the mesh as it was. Every write of the squeeze, of the T1s of the bubble's films and of its
T2 lands on the bubble's vertices, the films that meet them and the faces of those films (a T1 of a
film joining two of them rewires only the films at its two ends, and they stay among those films),
so only those entries are kept for the undo, not a copy of the whole mesh.
"""

from __future__ import annotations

import numpy as np

from foammesh import FoamMesh, T1Error, T1Event, T2Event


def vanish(mesh: FoamMesh, b: int, t1_length: float, t1_new_length: float) -> tuple[list[T1Event], float, T2Event]:
    """Shrink bubble ``b`` to a point: squeeze it below ``t1_length``, T1s to three sides, T2.

    Parameters
    ----------
    mesh : FoamMesh
        The foam, changed in place.
    b : int
        The live bubble to remove.
    t1_length, t1_new_length : float
        T1 length (m): the bubble's vertices are drawn towards their mean until they are within a
        quarter of it of the mean; and the length (m) the T1s give their films.

    Returns
    -------
    t1s : list of T1Event
        The T1s, in order (shortest chord first at each; the films are straight after the squeeze).
    gas : float
        The bubble's gas (J) just before the T2 (which discards it).
    t2 : T2Event
        The T2 (its ``position`` is where the bubble ended).

    Raises
    ------
    T1Error
        If no film of the bubble can flip while it has more than three sides, or the T2 is refused;
        the mesh is then unchanged.
    """
    m = mesh
    he = np.fromiter(m.bubble(b).halfedges(), dtype=np.int64)
    verts = m.he_origin[he]
    saved = _near(m, verts)
    centre = m.xy[verts].mean(axis=0)  # the squeeze's centre (the T2 logs where the bubble ends)
    r = float(np.max(np.hypot(*(m.xy[verts] - centre).T)))
    m.xy[verts] = centre + min(1.0, 0.25 * t1_length / r) * (m.xy[verts] - centre)
    m.height[he >> 1] = 0.0
    t1s = []
    try:
        while (films := np.fromiter(m.bubble(b).halfedges(), dtype=np.int64) >> 1).size > 3:
            ends = m.xy[m.he_origin[2 * films]] - m.xy[m.he_origin[2 * films + 1]]
            films = films[np.argsort(np.hypot(*ends.T))]  # shortest chord first (straight films)
            f = next((int(f) for f in films if m.can_t1(int(f))), None)
            if f is None:
                raise T1Error(f"no film of bubble {b} can T1")
            t1s.append(m.t1(f, length=t1_new_length))
        gas = float(m.gas[b])
        return t1s, gas, m.t2(b)
    except T1Error:
        for name, (idx, values) in saved.items():
            getattr(m, name)[idx] = values
        raise


def _near(m: FoamMesh, verts: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The entries of ``m`` that the removal of the bubble with vertices ``verts`` can write, by array name:
    (indices, copy of the values)."""
    out_he = [h for v in verts for h in m.vertex(int(v)).halfedges()]
    films = np.unique(np.asarray(out_he, dtype=np.int64) >> 1)
    he = np.r_[2 * films, 2 * films + 1]
    faces = np.unique(m.he_bubble[he])
    idx = {"xy": verts, "v_halfedge": verts, "height": films, "b_halfedge": faces, "gas": faces[faces < m.gas.size]}
    idx |= {name: he for name in ("he_origin", "he_next", "he_prev", "he_bubble")}
    return {name: (i, getattr(m, name)[i].copy()) for name, i in idx.items()}
