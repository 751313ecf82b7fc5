"""The foam as a Surface Evolver datafile (2D string model), to cross-check equilibria.

Surface Evolver (K. Brakke) minimises ``sum(tension * edge length)`` at fixed
body areas, the reference tool for 2D foams. :func:`write_evolver` writes:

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

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .vtk import _cycle_order, _sample

if TYPE_CHECKING:
    from .mesh import FoamMesh


def write_evolver(
    mesh: FoamMesh,
    path: str | os.PathLike[str],
    tension: float = 1.0,
    segments_per_film: int = 4,
    unit: float | None = None,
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
        lines.append(f"{i + 1} {i + 1}  volume {float(areas[i]) / unit**2:.17g}")
    lines.append("")
    path = Path(path)
    path.write_text("\n".join(lines))
    return path
