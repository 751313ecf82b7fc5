"""Surface Evolver datafiles (2D string model): the foam written out, and Evolver's foams read in.

Surface Evolver (K. Brakke) minimises ``sum(tension * edge length)`` at fixed
body areas, the reference tool for 2D foams. :func:`read_evolver` reads such a
datafile (hand-written, an Evolver ``dump``, or one :func:`write_evolver` wrote)
into a :class:`~foammesh.mesh.FoamMesh`, edge chains joined into circular-arc
films, with the gas set from the bodies' target volumes; see it for the units.
:func:`write_evolver` writes:

- ``STRING`` / ``SPACE_DIMENSION 2``;
- ``vertices``: the live foam vertices first (``fixed`` where pinned), then
  ``segments_per_film - 1`` points along every film's circular arc;
- ``edges``: every film as ``segments_per_film`` straight edges following its
  arc, each with the film ``tension`` (so Evolver's ``refine`` can refine them);
- ``faces``: every live bubble as its counter-clockwise loop of oriented edges;
- ``bodies``: one per bubble (face), with ``volume`` = the bubble's exact
  current area (arcs included), fixed during the evolution.

Circular arcs are represented by subdividing each film into straight edges
with their vertices on the arc: the initial polygon is slightly smaller than
the fixed area, and Evolver's constrained steps restore the areas at once.
Coordinates are written in units of ``unit`` mesh units (default: the mean
bubble diameter, so numbers are of order one and Evolver's default step
scale and tolerances apply); Evolver's lengths and energies are then in
``unit`` and ``tension * unit``. Element numbers: Evolver vertex ``i + 1`` is
the ``i``-th live foam vertex, face and body ``i + 1`` the ``i``-th live bubble,
edges ``j k + 1 .. j k + k`` the ``j``-th live film, oriented like its
half-edge ``2f``; comments in the file name the foam ids.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ._evolver_parse import Datafile, parse_datafile
from .errors import FoamFormatError, TopologyError
from .mesh import P_ATM, FoamMesh
from .vtk import _cycle_order, _sample


def write_evolver(
    mesh: FoamMesh,
    path: str | os.PathLike[str],
    tension: float = 1.0,
    segments_per_film: int = 4,
    unit: float | None = None,
    volumes: np.ndarray | None = None,
) -> Path:
    """Write ``mesh`` as a Surface Evolver 2D string-model datafile; returns the path.

    Parameters
    ----------
    tension : float
        Tension of every film edge (Evolver's edge ``tension``; energy per
        length, e.g. N/m for lambda; use 1 for energy = length).
    segments_per_film : int
        Straight edges per film (at least 1; at least 2 if a bubble has two
        sides, so no bubble is a degenerate polygon). Refine further in
        Evolver with ``r``.
    unit : float, optional
        Length unit of the written coordinates, in mesh units; default the
        mean bubble diameter ``sqrt(4 mean(A) / pi)``. Areas are written in
        ``unit**2``.
    volumes : ndarray, optional
        Body volumes (target areas, mesh units squared), one per bubble slot
        (indexed by bubble id); default the bubbles' exact current areas.

    Raises
    ------
    ValueError
        For a non-positive or non-finite ``tension`` or ``unit``, too few
        segments, or a bubble of non-positive area.
    """
    k = int(segments_per_film)
    if k < 1:
        raise ValueError(f"segments_per_film must be at least 1, got {segments_per_film}")
    if not (np.isfinite(tension) and tension > 0):
        raise ValueError(f"tension must be positive and finite, got {tension!r}")
    bids = mesh.bubble_ids()
    areas = mesh.bubble_areas()[bids]
    sides = mesh.bubble_sides()[bids]
    if k < 2 and (sides < 3).any():
        raise ValueError(
            f"bubble {bids[np.flatnonzero(sides < 3)[0]]} has two sides: use segments_per_film >= 2 "
            "so its polygon has an area"
        )
    bad = np.flatnonzero(~(areas > 0))
    if bad.size:
        raise ValueError(f"bubble {bids[bad[0]]} has area {areas[bad[0]]!r}; Evolver needs positive areas")
    if volumes is not None:
        volumes = np.asarray(volumes, dtype=float)
        if volumes.shape != (mesh.n_bubble_slots,):
            raise ValueError(
                f"volumes must have one value per bubble slot ({mesh.n_bubble_slots}), got {volumes.shape}"
            )
        bad = np.flatnonzero(~(np.isfinite(volumes[bids]) & (volumes[bids] > 0)))
        if bad.size:
            raise ValueError(
                f"volume of bubble {bids[bad[0]]} must be positive and finite, got {volumes[bids[bad[0]]]!r}"
            )
    if unit is None:
        unit = float(np.sqrt(4.0 * areas.mean() / np.pi))
    unit = float(unit)
    if not (np.isfinite(unit) and unit > 0):
        raise ValueError(f"unit must be positive and finite, got {unit!r}")

    vids = mesh.vertex_ids()
    fids = mesh.film_ids()
    nv = vids.size
    vnum = np.full(mesh.xy.shape[0], -1, dtype=np.int64)
    vnum[vids] = np.arange(1, nv + 1)
    ends = mesh.film_ends()[fids]
    pts = _sample(mesh.xy[ends[:, 0]], mesh.xy[ends[:, 1]], mesh.height[fids], k + 1)[:, 1:-1]
    # Vertex numbers along every film: its ends and its k - 1 interior points.
    chain = np.empty((fids.size, k + 1), dtype=np.int64)
    chain[:, 0] = vnum[ends[:, 0]]
    chain[:, -1] = vnum[ends[:, 1]]
    chain[:, 1:-1] = nv + 1 + np.arange(fids.size * (k - 1)).reshape(fids.size, k - 1)
    # Edge numbers: film j's segments are j*k + 1 .. j*k + k, oriented like half-edge 2f.
    fpos = np.full(mesh.height.shape[0], -1, dtype=np.int64)
    fpos[fids] = np.arange(fids.size)

    hes, counts = _cycle_order(mesh.he_next, mesh.b_halfedge, bids)
    seg = fpos[hes >> 1][:, None] * k + 1 + np.arange(k)[None, :]
    signed = np.where((hes % 2 == 0)[:, None], seg, -seg[:, ::-1])
    loops = np.split(signed.ravel(), np.cumsum(counts * k)[:-1])

    lines = [
        f"// foammesh export: {bids.size} bubbles, {fids.size} films, {nv} vertices, boundary {mesh.boundary}",
        f"// length unit: {unit!r} mesh units (coordinates are mesh coordinates / unit)",
        f"// films split into {k} straight edges along their arcs; body volumes = exact bubble areas",
        "",
        "STRING",
        "SPACE_DIMENSION 2",
        "",
        "vertices",
    ]
    xy = mesh.xy[vids] / unit
    for i in range(nv):
        fixed = "  fixed" if mesh.pinned[vids[i]] else ""
        lines.append(f"{i + 1} {xy[i, 0]:.17g} {xy[i, 1]:.17g}{fixed}  // foam vertex {vids[i]}")
    inner = pts.reshape(-1, 2) / unit
    for i in range(inner.shape[0]):
        lines.append(f"{nv + 1 + i} {inner[i, 0]:.17g} {inner[i, 1]:.17g}")
    lines += ["", "edges"]
    t = f"{float(tension):.17g}"
    for j in range(fids.size):
        for s in range(k):
            note = f"  // foam film {fids[j]}" if s == 0 else ""
            lines.append(f"{j * k + s + 1} {chain[j, s]} {chain[j, s + 1]}  tension {t}{note}")
    lines += ["", "faces"]
    for i, loop in enumerate(loops):
        lines.append(f"{i + 1} " + " ".join(str(int(e)) for e in loop) + f"  // foam bubble {bids[i]}")
    lines += ["", "bodies"]
    for i in range(bids.size):
        vol = float(areas[i] if volumes is None else volumes[bids[i]])
        lines.append(f"{i + 1} {i + 1}  volume {vol / unit**2:.17g}")
    lines.append("")
    path = Path(path)
    path.write_text("\n".join(lines))
    return path


class EvolverData(NamedTuple):
    """A datafile read by :func:`read_evolver_data`: the foam and what it says beyond the mesh.

    Attributes
    ----------
    mesh : FoamMesh
        The foam (see :func:`read_evolver` for the gas and the units).
    volumes : numpy.ndarray
        Target area of every bubble slot (mesh units squared): the bodies'
        volumes times ``scale**2``. Pass them to a fixed-area relaxation.
    pressures : numpy.ndarray
        Laplace excess pressure of every bubble slot over the outside
        (tension / length units, Pa in SI) fitted to the films' curvatures.
    tension : float
        Film tension lambda of the foam: ``tension`` times the edges' tension.
    vertex_ids, film_ids, bubble_ids : dict
        Foam id of every Evolver vertex kept as a foam vertex, of every Evolver
        edge (the film it is part of), and of every Evolver body.
    """

    mesh: FoamMesh
    volumes: np.ndarray
    pressures: np.ndarray
    tension: float
    vertex_ids: dict[int, int]
    film_ids: dict[int, int]
    bubble_ids: dict[int, int]


def read_evolver(
    path: str | os.PathLike[str],
    *,
    scale: float = 1.0,
    tension: float = 1.0,
    gap: float = 1.0,
    p_ext: float = P_ATM,
) -> FoamMesh:
    """Read a Surface Evolver 2D string-model datafile into a :class:`FoamMesh`.

    Reads vertices (``fixed`` ones become pinned, and the foam a container),
    edges (with ``tension``/``density``), faces as loops of signed edge
    numbers, bodies with target ``volume`` (one face each), comments,
    ``PARAMETER``/``#define`` values in expressions, and Evolver's own
    ``dump`` files; files written by :func:`write_evolver` read back to the
    same foam. Edges refined into chains (joined at vertices where only two
    edges meet and that are not fixed) become one film each, its circular arc
    fitted to the chain's points (least squares; exact for points on a
    circle). Every bubble must be a body's face.

    Units: Evolver files are dimensionless. A length of 1 in the file is
    ``scale`` mesh units (e.g. metres), an edge of Evolver tension 1 has film
    tension ``tension`` (N/m in SI), and the plate gap is ``gap`` (mesh
    units), so bubble volumes are ``gap * area``. The defaults read the foam
    as it is written (unit lengths, tension 1, unit gap); for SI give all
    three, e.g. ``scale=5e-3, tension=0.05, gap=1e-3``.

    Gas (isothermal ideal gas, ``P = gas / (gap A)``): every bubble gets
    ``gas = (p_ext + dp) * gap * V``, with ``V`` its target volume (body
    volume times ``scale**2``) and ``dp`` its Laplace pressure fitted to the
    film curvatures (``dp_i - dp_j = lambda kappa`` on every film not on a
    wall, least squares, 0 outside; in a container the mean of each group of
    bubbles not touching the outside is 0). So the target volumes are the
    equilibrium when the file's films are (an Evolver result, a relaxed
    foam's export); otherwise they differ from it by about ``dp / p_ext``,
    and a fixed-area relaxation with :func:`read_evolver_data`'s ``volumes``
    reaches them exactly. The atmosphere ``p_ext`` (same pressure units as
    ``tension / scale``) sets only the gas's compressibility: with
    ``p_ext = 0`` the gas is as soft as the films and only fixed areas hold
    the target volumes.

    Parameters
    ----------
    path : str or os.PathLike
        The datafile (``.fe``, or an Evolver ``dump``).
    scale, tension, gap : float
        Mesh length per Evolver length, film tension per Evolver tension,
        plate gap (mesh units); all positive and finite.
    p_ext : float
        Pressure outside (and the atmosphere the gas is referred to).

    Raises
    ------
    FoamFormatError
        Naming the file, the line and the element, for a file that is not a
        2D string model, a number that cannot be read, an element referring
        to one that is not defined, a face that does not close, an edge run
        the same way by two faces or by three, a vertex joining more than
        three films, a body without a positive volume, different tensions,
        or anything else a foam cannot represent (constraints, ...).
    ValueError
        For a non-positive ``scale``, ``tension`` or ``gap``.
    """
    return read_evolver_data(path, scale=scale, tension=tension, gap=gap, p_ext=p_ext).mesh


def read_evolver_data(
    path: str | os.PathLike[str],
    *,
    scale: float = 1.0,
    tension: float = 1.0,
    gap: float = 1.0,
    p_ext: float = P_ATM,
) -> EvolverData:
    """:func:`read_evolver`, also returning the target volumes, pressures and id maps (:class:`EvolverData`)."""
    for name, v in (("scale", scale), ("tension", tension), ("gap", gap)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"read_evolver: {name} must be positive and finite, got {v!r}")
    path = Path(path)
    data = parse_datafile(path)
    topo = _films(data)
    return _build(data, topo, scale=float(scale), tension=float(tension), gap=float(gap), p_ext=float(p_ext))


class _Topology(NamedTuple):
    junctions: list[int]  # Evolver vertex numbers kept as foam vertices, in foam id order
    chains: list[tuple[list[int], list[int]]]  # per film: its Evolver vertices and its edges
    cycles: list[list[tuple[int, bool]]]  # per bubble: (film, forwards) counter-clockwise from a junction
    bodies: list[int]  # Evolver body of every bubble
    pinned: set[int]
    tension: float


def _ends(data: Datafile, e: int) -> tuple[int, int]:
    a, b = data.edges[abs(e)].values
    return (int(a), int(b)) if e > 0 else (int(b), int(a))


def _check_references(data: Datafile) -> None:
    for vx in data.vertices.values():
        if len(vx.values) != 2:
            raise data.fail(vx.line, f"vertex {vx.id} has {len(vx.values)} coordinates, not 2 (a 2D foam)")
    for ed in data.edges.values():
        if len(ed.values) != 2:
            raise data.fail(ed.line, f"edge {ed.id} lists {len(ed.values)} vertices, not 2")
        for v in ed.values:
            if int(v) not in data.vertices:
                raise data.fail(ed.line, f"edge {ed.id} refers to vertex {int(v)}, which is not defined")
        if ed.values[0] == ed.values[1]:
            raise data.fail(ed.line, f"edge {ed.id} starts and ends at vertex {int(ed.values[0])}")
        if not (math.isfinite(ed.tension) and ed.tension > 0):
            raise data.fail(ed.line, f"edge {ed.id} has tension {ed.tension!r}; films need a positive tension")
    for fc in data.faces.values():
        if not fc.values:
            raise data.fail(fc.line, f"face {fc.id} lists no edges")
        for e in fc.values:
            if int(abs(e)) not in data.edges or e == 0:
                raise data.fail(fc.line, f"face {fc.id} refers to edge {int(e)}, which is not defined")
        loop = [_ends(data, int(e)) for e in fc.values]
        for (_, head), (tail, _), e in zip(loop, loop[1:] + loop[:1], fc.values[1:] + fc.values[:1], strict=True):
            if head != tail:
                raise data.fail(fc.line, f"face {fc.id} does not close: edge {int(e)} does not start at vertex {head}")
    for bd in data.bodies.values():
        if len(bd.values) != 1:
            raise data.fail(bd.line, f"body {bd.id} lists {len(bd.values)} faces; a 2D bubble is one face")
        if int(abs(bd.values[0])) not in data.faces:
            raise data.fail(bd.line, f"body {bd.id} refers to face {int(bd.values[0])}, which is not defined")
        if bd.volume is None or not (math.isfinite(bd.volume) and bd.volume > 0):
            raise data.fail(bd.line, f"body {bd.id} has volume {bd.volume!r}; a bubble needs a positive target volume")


def _films(data: Datafile) -> _Topology:
    """Check the elements and join edge chains into films, faces into cycles of films."""
    _check_references(data)
    # Evolver's faces run either way (a body takes its face signed): turn each counter-clockwise.
    loops: dict[int, list[int]] = {}
    for f in data.faces.values():
        signed = [int(e) for e in f.values]
        pts = np.array([data.vertices[_ends(data, e)[0]].values for e in signed])
        loops[f.id] = signed if _shoelace(pts) >= 0 else [-e for e in signed[::-1]]
    uses: dict[int, list[tuple[int, int]]] = {}  # edge -> [(face, sign)]
    for fid, loop in loops.items():
        for e in loop:
            uses.setdefault(abs(e), []).append((fid, 1 if e > 0 else -1))
    for e, u in uses.items():
        if len(u) > 2 or len(u) == 2 and u[0][1] == u[1][1]:
            how = "by three or more faces" if len(u) > 2 else f"the same way by faces {u[0][0]} and {u[1][0]}"
            raise data.fail(data.edges[e].line, f"edge {e} is run {how} (overlapping bubbles)")
    unused = sorted(set(data.edges) - set(uses))
    if unused:
        raise data.fail(data.edges[unused[0]].line, f"edge {unused[0]} belongs to no face")
    t0 = data.edges[min(uses)].tension
    for e in sorted(uses):
        if data.edges[e].tension != t0:
            raise data.fail(data.edges[e].line, f"edge {e} has tension {data.edges[e].tension!r}, edge {min(uses)} "
                            f"{t0!r}: a foam has one film tension")  # fmt: skip
    at: dict[int, list[int]] = {}  # vertex -> edges
    for e in sorted(uses):
        for v in data.edges[e].values:
            at.setdefault(int(v), []).append(e)
    pinned = {v for v, el in data.vertices.items() if el.fixed}
    pinned |= {int(v) for e in uses for v in data.edges[e].values if data.edges[e].fixed}
    for v, el in data.vertices.items():
        deg = len(at.get(v, []))
        if deg == 0:
            raise data.fail(el.line, f"vertex {v} belongs to no edge of a face")
        if deg == 1:
            raise data.fail(el.line, f"vertex {v} ends edge {at[v][0]}, which continues nowhere (a dangling edge)")
        if deg > 3:
            raise data.fail(el.line, f"vertex {v} joins {deg} edges; foam vertices join three (or two on a wall)")
    junction = {v for v, es in at.items() if len(es) != 2 or v in pinned}
    seen: set[int] = set()
    chains: list[tuple[list[int], list[int]]] = []

    def walk(v0: int, e0: int) -> tuple[list[int], list[int]]:
        verts, edges, v, e = [v0], [], v0, e0
        while True:
            seen.add(e)
            edges.append(e)
            a, b = (int(x) for x in data.edges[e].values)
            v = b if a == v else a
            verts.append(v)
            if v in junction:
                return verts, edges
            e = next(x for x in at[v] if x != e)

    for v in sorted(junction):
        for e in at[v]:
            if e not in seen:
                chains.append(walk(v, e))
    # Closed loops with no junction (a lone bubble): two vertices half way round become junctions.
    for e in sorted(uses):
        if e not in seen:
            v0 = int(data.edges[e].values[0])
            junction.add(v0)
            verts, edges = walk(v0, e)
            i = len(verts) // 2
            junction.add(verts[i])
            chains += [(verts[: i + 1], edges[:i]), (verts[i:], edges[i:])]
    chains.sort(key=lambda c: min(c[1]))
    film_of = {e: k for k, (_, es) in enumerate(chains) for e in es}
    forward = {e: _ends(data, e)[0] == verts[i] for verts, es in chains for i, e in enumerate(es)}
    for k, (verts, _) in enumerate(chains):
        if verts[0] == verts[-1]:
            raise data.fail(data.vertices[verts[0]].line, f"the film through edge {min(chains[k][1])} starts and "
                            f"ends at vertex {verts[0]}: a bubble needs two films or more")  # fmt: skip

    face_of: dict[int, int] = {}
    for b in sorted(data.bodies):
        fid = int(abs(data.bodies[b].values[0]))
        if fid in face_of:
            raise data.fail(data.bodies[b].line, f"face {fid} belongs to bodies {face_of[fid]} and {b}")
        face_of[fid] = b
    lone = sorted(set(data.faces) - set(face_of))
    if lone:
        raise data.fail(data.faces[lone[0]].line, f"face {lone[0]} belongs to no body: every bubble needs a volume")
    cycles, bodies = [], []
    for b in sorted(data.bodies):
        signed = loops[int(abs(data.bodies[b].values[0]))]
        start = next(i for i, e in enumerate(signed) if _ends(data, e)[0] in junction)
        signed = signed[start:] + signed[:start]
        cycles.append([(film_of[abs(e)], (e > 0) == forward[abs(e)]) for e in signed if _ends(data, e)[0] in junction])
        bodies.append(b)
    return _Topology(sorted(junction), chains, cycles, bodies, pinned, t0)


def _shoelace(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return float(0.5 * (x @ np.r_[y[1:], y[:1]] - y @ np.r_[x[1:], x[:1]]))


def _arc_heights(chains: np.ndarray) -> np.ndarray:
    """Signed heights (positive right of first -> last point) of circular arcs fitted to chains of points.

    ``chains`` is ``(n, k, 2)``: ``n`` chains of ``k >= 2`` points. In the frame of
    a chord (length ``c``; ``x`` along it from its midpoint, ``y`` to its left, both
    over ``c``), every circle through both ends obeys
    ``alpha (x^2 + y^2 - 1/4) = beta y`` (a straight film is ``alpha = 0``, a half
    circle ``beta = 0``): ``(alpha, beta)`` is the least-squares null vector over the
    chain's middle points (exact for points on a circle). The sagitta ``s`` is the
    root of ``alpha s^2 - beta s - alpha / 4 = 0`` on the points' side of the chord
    (an arc lies on one side), or, for points within 1e-9 of the chord, the smaller.
    """
    n = chains.shape[0]
    if chains.shape[1] < 3:
        return np.zeros(n)
    a, b = chains[:, 0], chains[:, -1]
    d = b - a
    c = np.hypot(d[:, 0], d[:, 1])
    u = d / c[:, None]
    rel = (chains[:, 1:-1] - 0.5 * (a + b)[:, None]) / c[:, None, None]
    x = rel[..., 0] * u[:, None, 0] + rel[..., 1] * u[:, None, 1]
    y = rel[..., 1] * u[:, None, 0] - rel[..., 0] * u[:, None, 1]
    q = x**2 + y**2 - 0.25
    # Smallest eigenvector of the 2x2 normal matrix [[qq, -qy], [-qy, yy]].
    A, B, C = (q * q).sum(1), -(q * y).sum(1), (y * y).sum(1)
    lam = 0.5 * (A + C) - np.hypot(0.5 * (A - C), B)
    v1 = np.stack([B, lam - A], axis=1)
    v2 = np.stack([lam - C, B], axis=1)
    v = np.where((np.hypot(*v1.T) >= np.hypot(*v2.T))[:, None], v1, v2)
    v /= np.maximum(np.hypot(v[:, 0], v[:, 1]), 1e-300)[:, None]
    v *= np.where(v[:, 0] < 0, -1.0, 1.0)[:, None]
    alpha, beta = v[:, 0], v[:, 1]
    root = np.hypot(alpha, beta)
    far = np.take_along_axis(y, np.argmax(np.abs(y), axis=1)[:, None], axis=1)[:, 0]
    side = np.where(np.abs(far) > 1e-9, np.sign(far), np.where(beta >= 0, -1.0, 1.0))
    # The root of sign ``side``, in the form without cancellation: side alpha / (2 (root - side beta)).
    den = 2.0 * (root - side * beta)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.where(den > 0, -side * alpha / den * c, 0.0)
    return np.where(np.all(np.abs(y) == 0, axis=1), 0.0, h)


def _build(data: Datafile, topo: _Topology, *, scale: float, tension: float, gap: float, p_ext: float) -> EvolverData:
    jid = {v: i for i, v in enumerate(topo.junctions)}
    coords = {v: np.array(el.values, dtype=float) * scale for v, el in data.vertices.items()}
    xy = np.array([coords[v] for v in topo.junctions])
    film_h = np.zeros(len(topo.chains))
    sizes = np.array([len(verts) for verts, _ in topo.chains])
    for k in np.unique(sizes):
        sel = np.flatnonzero(sizes == k)
        film_h[sel] = _arc_heights(np.array([[coords[v] for v in topo.chains[i][0]] for i in sel]))
    cycles, heights, labels = [], [], []
    for cyc in topo.cycles:
        cycles.append([jid[topo.chains[k][0][0 if fw else -1]] for k, fw in cyc])
        heights.append([film_h[k] if fw else -film_h[k] for k, fw in cyc])
        labels.append([k for k, _ in cyc])
    for i, corners in enumerate(cycles):
        if len(corners) > 2 and _shoelace(xy[corners]) < 0:
            b = topo.bodies[i]
            raise data.fail(data.bodies[b].line, f"body {b}: the corners of its face turn clockwise while its "
                            "films run counter-clockwise; a foam cannot represent it")  # fmt: skip
    pinned = np.array([v in topo.pinned for v in topo.junctions], dtype=bool)
    try:
        boundary = "pinned" if pinned.any() else "free"
        mesh = FoamMesh.from_cycles(xy, cycles, heights=heights, edge_ids=labels, pinned=pinned,
                                    gas=np.ones(len(cycles)), gap=gap, p_ext=p_ext, boundary=boundary)  # fmt: skip
        mesh.check()
    except TopologyError as e:
        raise FoamFormatError(f"{data.path}: not a valid foam ({e}; foam ids: vertices are the Evolver vertices "
                              f"{topo.junctions[:8]}... in order, bubbles the bodies in order)") from None  # fmt: skip
    lam = tension * topo.tension
    nb = mesh.n_bubble_slots
    volumes = np.array([data.bodies[b].volume for b in topo.bodies], dtype=float) * scale**2
    dp = _laplace_pressures(mesh, lam)
    mesh.gas[:nb] = (p_ext + dp) * gap * volumes
    return EvolverData(
        mesh,
        volumes,
        dp,
        lam,
        jid,
        {e: k for k, (_, es) in enumerate(topo.chains) for e in es},
        {b: i for i, b in enumerate(topo.bodies)},
    )


def _laplace_pressures(mesh: FoamMesh, lam: float) -> np.ndarray:
    """Bubble pressures over the outside (tension / length) fitted to ``dp_i - dp_j = lam kappa`` on every film.

    Films on a wall (facing the outside, both ends pinned) are left out; each group
    of bubbles the outside does not reach has mean 0.
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components
    from scipy.sparse.linalg import spsolve

    nb = mesh.n_bubble_slots
    fids = mesh.film_ids()
    faces = mesh.he_bubble.reshape(-1, 2)[fids]
    ends = mesh.film_ends()[fids]
    wall = (faces >= nb).any(axis=1) & mesh.pinned[ends].all(axis=1)
    fids, faces = fids[~wall], faces[~wall]
    rhs = lam * mesh.film_curvatures()[fids]
    rows = np.repeat(np.arange(fids.size), 2)
    cols = faces.ravel()
    vals = np.tile([1.0, -1.0], fids.size)
    inside = cols < nb
    a = sp.csr_matrix((vals[inside], (rows[inside], cols[inside])), shape=(fids.size, nb))
    # A group of bubbles with no film to the outside is fixed up to a constant: ground one, then centre it.
    ground = nb
    g = np.minimum(faces, ground)  # every exterior face is the one outside
    graph = sp.coo_matrix((np.ones(fids.size), (g[:, 0], g[:, 1])), shape=(nb + 1, nb + 1))
    _, label = connected_components(graph, directed=False)
    free_groups = [g for g in np.unique(label[:nb]) if g != label[ground]]
    first = [int(np.flatnonzero(label[:nb] == g)[0]) for g in free_groups]
    n = (a.T @ a).tolil()
    b = a.T @ rhs
    for k in first:
        n[k, k] += 1.0
    dp = np.atleast_1d(spsolve(n.tocsc(), b))
    for g in free_groups:
        sel = label[:nb] == g
        dp[sel] -= dp[sel].mean()
    return dp
