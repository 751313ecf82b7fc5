"""Films pressed into each other in the dynamics: which T1 the contact is.

The overdamped model has no force between two films that are not joined at a vertex, so nothing
stops two films of one bubble from moving through each other: measured, on deflation at an
amplitude of 2.5-3 mean diameters the neighbours of the active bubble bulge into it and two of its
films cross next to a short film between them (100 bubbles at 3 D, seed 1: films of 3.9 and 5.2 mm
crossing next to a 0.63 mm film, for 182 steps of deflation, untangled by the end of the cycle).
In a real foam the two films meet and the two bubbles behind them come into contact: the thin
wedge of the bubble between them closes, which is a T1 of the film that separated them. So a
crossing found after a step is a T1:

two films with one film between them along their face
    the bubbles on their far sides meet across it: that middle film flips (it is the film whose
    T1 makes them neighbours); :func:`pressed_film`.
two films with two or three films between them along their face (on its shorter side)
    the face is pinched: its films meet across it and cut off the pocket beyond their crossing
    (600 hand-made bubbles at 4 D, seed 0, the end of the second deflation: films of 5.8 and 8.6 mm
    of the active bubble crossing across it, a pocket of films of 0.27 and 0.92 mm between them).
    The pocket closes by the T1s of its films, the shortest first, each one making two bubbles
    around the pocket neighbours and taking one side off it, until one film is left between the
    two and flips as above; :func:`pressed_film` returns the shortest film of the pocket. A longer
    pocket is no contact of two films but a torn face.
two films sharing a vertex ``v``
    the corner of their face at ``v`` has closed and the two bubbles behind them (which already
    share the third film of ``v``) touch beyond it. If the shorter of the two is shorter than
    ``short`` it flips (relax's rule, :mod:`solvers.dynamics.newton`; a few Plateau borders'
    sizes). Otherwise the two films zip together from ``v`` to the point ``q`` where they cross:
    ``v`` moves to ``q``, the two films become the parts of their arcs beyond ``q`` (same circles)
    and the third film of ``v`` reaches ``q`` (:func:`zip_films`). The corner at ``q`` then has the
    angle at which the two arcs cross, and the films' tensions open it. A crossing is found at the
    end of the step in which it appeared, when ``q`` is a Plateau border's size from ``v``, so the
    vertex moves about that much.

Any other crossing (films further apart along their face) has no T1 that resolves it;
:func:`pressed_film` says so, and :class:`solvers.dynamics.evolve.Evolver` counts it.
"""

from __future__ import annotations

import numpy as np

from foammesh import FoamMesh


def _ends(mesh: FoamMesh, f: int) -> tuple[int, int]:
    return int(mesh.he_origin[2 * f]), int(mesh.he_origin[2 * f + 1])


def pressed_film(mesh: FoamMesh, pair: tuple[int, int], short: float) -> int | None:
    """The film whose T1 is the contact of the two crossing films ``pair`` (module docstring), or None.

    Parameters
    ----------
    mesh : FoamMesh
        The foam, at the state where the two films cross.
    pair : tuple of int
        Two films of one face that cross.
    short : float
        Chord (m) below which the shorter of two crossing films that share a vertex flips.

    Returns
    -------
    int or None
        A film that :meth:`foammesh.FoamMesh.can_t1` accepts, or None when no T1 resolves the
        crossing. For a pocket of films between the two (module docstring) it is the first of the
        T1s that close it; the caller tests again after it.
    """
    f, g = pair
    ef, eg = _ends(mesh, f), _ends(mesh, g)
    if set(ef) & set(eg):
        chord = {e: film_chord(mesh, e) for e in pair}
        e = min(pair, key=lambda x: chord[x])
        return e if chord[e] < short and mesh.can_t1(e) else None
    faces = {int(mesh.he_bubble[h]) for h in (2 * f, 2 * f + 1)} & {int(mesh.he_bubble[h]) for h in (2 * g, 2 * g + 1)}
    cycles = [_cycle(mesh, face) for face in sorted(faces)]
    for cycle in cycles:
        for e in cycle:
            ends = set(_ends(mesh, e))
            if e not in pair and ends & set(ef) and ends & set(eg):
                return e if mesh.can_t1(e) else None
    for cycle in cycles:
        i, j = sorted((cycle.index(f), cycle.index(g)))
        sides = (cycle[i + 1 : j], cycle[j + 1 :] + cycle[:i])
        pocket = min(sides, key=len)
        if len(set(pocket) & set(pair)) or not 2 <= len(pocket) <= MAX_POCKET:
            continue
        for e in sorted(pocket, key=lambda x: film_chord(mesh, x)):
            if mesh.can_t1(e):
                return e
    return None


#: Films between two crossing films of a face (on its shorter side) that :func:`pressed_film` closes by T1s.
MAX_POCKET = 3


def _cycle(mesh: FoamMesh, face: int) -> list[int]:
    """The films around ``face`` (a bubble or the outside) in cycle order."""
    out = []
    h0 = h = int(mesh.b_halfedge[face])
    while True:
        out.append(h >> 1)
        h = int(mesh.he_next[h])
        if h == h0:
            return out


def film_chord(mesh: FoamMesh, f: int) -> float:
    """Distance (m) between the end vertices of film ``f``."""
    a, b = _ends(mesh, f)
    return float(np.hypot(*(mesh.xy[b] - mesh.xy[a])))


def _circle(mesh: FoamMesh, f: int) -> tuple[np.ndarray, float] | None:
    """Centre (m) and radius (m) of film ``f``'s arc; None if it is straight."""
    a, b = (mesh.xy[v] for v in _ends(mesh, f))
    c, h = float(np.hypot(*(b - a))), float(mesh.height[f])
    if c == 0.0 or abs(h) <= 1e-9 * c:
        return None
    r = (0.25 * c * c + h * h) / (2.0 * abs(h))
    right = np.array([b[1] - a[1], a[0] - b[0]]) / c  # right of a -> b: the bulge of a positive height
    return 0.5 * (a + b) + right * np.sign(h) * (abs(h) - r), r


def _sub_height(mesh: FoamMesh, f: int, q: np.ndarray, keep: int) -> float:
    """Signed height of the part of film ``f``'s arc from ``q`` (a point of it) to its end ``keep``, oriented
    as the film (tail to head)."""
    circ = _circle(mesh, f)
    if circ is None:
        return 0.0
    centre, r = circ
    a, b = (mesh.xy[v] for v in _ends(mesh, f))
    c, h = float(np.hypot(*(b - a))), float(mesh.height[f])
    right = np.array([b[1] - a[1], a[0] - b[0]]) / c
    mid = 0.5 * (a + b) + right * h  # the arc's midpoint

    def ang(p: np.ndarray) -> float:
        return float(np.arctan2(p[1] - centre[1], p[0] - centre[0]))

    two_pi = 2.0 * np.pi
    ta, tb, tm = ang(a), ang(b), ang(mid)
    s = 1.0 if (tm - ta) % two_pi < (tb - ta) % two_pi else -1.0  # the arc's sense from a to b
    start, end = (ang(q), tb) if keep == _ends(mesh, f)[1] else (ta, ang(q))
    t = start + s * 0.5 * ((s * (end - start)) % two_pi)
    p0 = q if keep == _ends(mesh, f)[1] else a
    p1 = b if keep == _ends(mesh, f)[1] else q
    cc = float(np.hypot(*(p1 - p0)))
    if cc == 0.0:
        return 0.0
    apex = centre + r * np.array([np.cos(t), np.sin(t)])
    return float((apex - 0.5 * (p0 + p1)) @ (np.array([p1[1] - p0[1], p0[0] - p1[0]]) / cc))


def _second_meeting(mesh: FoamMesh, f: int, g: int, v: int) -> np.ndarray | None:
    """The point other than their shared vertex ``v`` where the circles (or lines) of films ``f``, ``g`` meet."""
    cf, cg, p = _circle(mesh, f), _circle(mesh, g), mesh.xy[v]
    if cf is None and cg is None:
        return None
    if cf is None or cg is None:
        line, circ = (f, cg) if cf is None else (g, cf)
        assert circ is not None
        centre = circ[0]
        a, b = _ends(mesh, line)
        d = mesh.xy[b if a == v else a] - p
        return p + 2.0 * float((centre - p) @ d) / float(d @ d) * d
    u = cg[0] - cf[0]
    if float(u @ u) == 0.0:
        return None
    w = p - cf[0]
    return p - 2.0 * (w - float(w @ u) / float(u @ u) * u)  # v reflected across the line of centres


def zip_films(mesh: FoamMesh, pair: tuple[int, int]) -> int | None:
    """Zip two crossing films that share a vertex ``v`` from ``v`` to their crossing (module docstring).

    ``v`` moves to the point ``q`` where the two arcs meet, each of the two films keeps the part of its
    arc beyond ``q`` and the third film of ``v`` keeps its height over chord. The areas are not restored
    here (the caller does it, as after a T1). Returns ``v``, or None (mesh unchanged) if the two films
    share no vertex, ``v`` is pinned or not three-fold, or ``q`` is not on both arcs.
    """
    f, g = pair
    shared = set(_ends(mesh, f)) & set(_ends(mesh, g))
    if len(shared) != 1:
        return None
    v = shared.pop()
    out = [int(h) >> 1 for h in mesh.vertex(v).halfedges()]
    if mesh.pinned[v] or len(out) != 3:
        return None
    q = _second_meeting(mesh, f, g, v)
    if q is None or not np.all(np.isfinite(q)):
        return None
    (e,) = [x for x in out if x not in pair]
    ce = film_chord(mesh, e)
    if not all(_on_arc(mesh, x, q) for x in pair):
        return None
    heights = {x: _sub_height(mesh, x, q, _other(mesh, x, v)) for x in pair}
    ratio = float(mesh.height[e]) / ce if ce > 0 else 0.0
    mesh.xy[v] = q
    for x, h in heights.items():
        mesh.height[x] = h
    mesh.height[e] = ratio * film_chord(mesh, e)
    return v


def _on_arc(mesh: FoamMesh, f: int, q: np.ndarray) -> bool:
    """Whether ``q``, a point of film ``f``'s circle (or line), lies on the film, strictly between its ends."""
    a, b = (mesh.xy[v] for v in _ends(mesh, f))
    c = float(np.hypot(*(b - a)))
    if min(float(np.hypot(*(q - a))), float(np.hypot(*(q - b)))) <= 1e-9 * c:
        return False
    if _circle(mesh, f) is None:
        t = float((q - a) @ (b - a)) / (c * c)
        return 0.0 < t < 1.0
    right = np.array([b[1] - a[1], a[0] - b[0]]) / c
    return float((q - 0.5 * (a + b)) @ right) * float(np.sign(mesh.height[f])) > 0.0


def _other(mesh: FoamMesh, f: int, v: int) -> int:
    a, b = _ends(mesh, f)
    return b if a == v else a
