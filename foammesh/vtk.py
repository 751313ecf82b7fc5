"""The foam as VTK for ParaView: bubbles as polygons, films as polylines, time series.

Geometry: every live film is sampled at ``points_per_film`` points equally
spaced in arc length (its two vertices included), and the points are shared,
so a bubble polygon walks its films' samples counter-clockwise and a film
polyline runs from ``origin[2f]`` to ``origin[2f+1]``. Coordinates are the
mesh's (m, or px for images), with ``z = 0``.

Cells, in this order: one polygon per live bubble (by id), then the films.
Cell data (the same arrays on every cell, NaN or -1 where not applicable):

=============  ===============================================================
``kind``       0 for a bubble cell, 1 for a film cell (:data:`BUBBLE`, :data:`FILM`)
``id``         the bubble id or the film id (stable mesh ids)
``area``       exact bubble area (arcs, not the sampled polygon)
``pressure``   bubble pressure ``gas / (gap * area)`` (Pa)
``n_sides``    number of films of the bubble
``length``     exact arc length of the film
``curvature``  signed film curvature (sign convention of :mod:`foammesh.arcs`)
=============  ===============================================================

Point data: ``vertex_id`` (the mesh vertex at a sample point, -1 between vertices).

meshio has no poly-line cell, so in :func:`to_meshio` (and the ``.vtu`` that
:func:`write_vtk` writes with it) a film is ``points_per_film - 1`` consecutive
``line`` cells that all carry the film's data; polygons are grouped in one
``polygon`` block per vertex count, as meshio requires. :func:`to_pyvista`
uses true ``VTK_POLYGON`` and ``VTK_POLY_LINE`` cells, one per bubble and per film.
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

if TYPE_CHECKING:
    import meshio
    import pyvista

    from .mesh import FoamMesh

#: ``kind`` of a bubble cell.
BUBBLE = 0
#: ``kind`` of a film cell.
FILM = 1


class _Sampled:
    """Shared sample points, bubble rings and film polylines of one mesh."""

    def __init__(self, mesh: FoamMesh, points_per_film: int) -> None:
        n = int(points_per_film)
        if n < 2:
            raise ValueError(f"points_per_film must be at least 2, got {points_per_film}")
        vids = mesh.vertex_ids()
        fids = mesh.film_ids()
        vmap = np.full(mesh.xy.shape[0], -1, dtype=np.int64)
        vmap[vids] = np.arange(vids.size)
        ends = mesh.film_ends()[fids]
        inner = n - 2
        # Film k's interior samples are points nv + k*inner .. nv + (k+1)*inner - 1.
        poly = np.empty((fids.size, n), dtype=np.int64)
        poly[:, 0] = vmap[ends[:, 0]]
        poly[:, -1] = vmap[ends[:, 1]]
        poly[:, 1:-1] = vids.size + np.arange(fids.size * inner).reshape(fids.size, inner)
        samples = _sample(mesh.xy[ends[:, 0]], mesh.xy[ends[:, 1]], mesh.height[fids], n)[:, 1:-1]
        xy = np.concatenate([mesh.xy[vids], samples.reshape(-1, 2)])
        self.points = np.column_stack([xy, np.zeros(len(xy))])
        self.vertex_id = np.concatenate([vids, np.full(len(xy) - vids.size, -1, dtype=np.int64)])
        self.film_ids = fids
        self.films = poly
        fpos = np.full(mesh.height.shape[0], -1, dtype=np.int64)
        fpos[fids] = np.arange(fids.size)
        # Bubble rings: for every half-edge of the bubble in cycle order, its
        # origin then the film's interior samples in the half-edge's direction.
        self.bubble_ids = mesh.bubble_ids()
        hes, counts = _cycle_order(mesh.he_next, mesh.b_halfedge, self.bubble_ids)
        rows = poly[fpos[hes >> 1]]
        rows = np.where((hes % 2 == 0)[:, None], rows[:, :-1], rows[:, :0:-1])
        self.ring_flat = rows.ravel()
        self.ring_size = counts * (n - 1)
        self.ring_start = np.concatenate([[0], np.cumsum(self.ring_size)[:-1]]).astype(np.int64)
        _, _, length, curv = mesh.film_arcs()
        self.length = length[fids]
        self.curvature = curv[fids]
        self.area = mesh.bubble_areas()[self.bubble_ids]
        self.pressure = mesh.bubble_pressures()[self.bubble_ids]
        self.n_sides = mesh.bubble_sides()[self.bubble_ids]

    def bubble_data(self) -> dict[str, np.ndarray]:
        nb = self.bubble_ids.size
        nan = np.full(nb, np.nan)
        return {
            "kind": np.full(nb, BUBBLE, dtype=np.int64),
            "id": self.bubble_ids.astype(np.int64),
            "area": self.area,
            "pressure": self.pressure,
            "n_sides": self.n_sides.astype(np.int64),
            "length": nan,
            "curvature": nan,
        }

    def film_data(self) -> dict[str, np.ndarray]:
        nf = self.film_ids.size
        nan = np.full(nf, np.nan)
        return {
            "kind": np.full(nf, FILM, dtype=np.int64),
            "id": self.film_ids.astype(np.int64),
            "area": nan,
            "pressure": nan,
            "n_sides": np.full(nf, -1, dtype=np.int64),
            "length": self.length,
            "curvature": self.curvature,
        }


def _sample(a: np.ndarray, b: np.ndarray, height: np.ndarray, n: int) -> np.ndarray:
    """``(nf, n, 2)`` points equally spaced in arc length, as :func:`foammesh.arcs.sample_arc`."""
    d = b - a
    c = np.hypot(d[:, 0], d[:, 1])
    theta = 2.0 * np.arctan2(2.0 * height, c)
    phi = np.arctan2(d[:, 1], d[:, 0])
    s = np.linspace(0.0, 1.0, n)[None, :]
    straight = np.abs(theta) < 1e-12
    st = np.where(straight, 1.0, np.sin(theta))[:, None]
    r = np.where(straight[:, None], c[:, None] * s, c[:, None] * np.sin(theta[:, None] * s) / st)
    ang = (phi - theta)[:, None] + theta[:, None] * s
    return a[:, None, :] + r[..., None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)


@njit(cache=True)
def _cycle_order(he_next, b_halfedge, bubbles):
    """Half-edges of the given bubbles, each cycle in order from ``b_halfedge``; and the cycle lengths."""
    nh = he_next.shape[0]
    out = np.empty(nh, dtype=np.int64)
    counts = np.zeros(bubbles.shape[0], dtype=np.int64)
    k = 0
    for i in range(bubbles.shape[0]):
        h0 = b_halfedge[bubbles[i]]
        h = h0
        while True:
            out[k] = h
            k += 1
            counts[i] += 1
            h = he_next[h]
            if h == h0:
                break
    return out[:k], counts


def to_meshio(mesh: FoamMesh, points_per_film: int = 16) -> meshio.Mesh:
    """The foam as a :class:`meshio.Mesh` (bubbles as polygons, films as line segments).

    Cell blocks: one ``polygon`` block per polygon size (bubbles sorted by
    size, then id), then one ``line`` block with ``points_per_film - 1``
    segments per film (films by id). Cell data as in the module docstring;
    arcs are sampled at ``points_per_film`` points each, so a sampled bubble
    polygon's area falls short of the exact ``area`` by the circular segments
    between samples.
    """
    import meshio

    s = _Sampled(mesh, points_per_film)
    sizes = s.ring_size
    order = np.lexsort((s.bubble_ids, sizes))
    bdata = {k: v[order] for k, v in s.bubble_data().items()}
    cells = []
    cell_data: dict[str, list[np.ndarray]] = {k: [] for k in bdata}
    for size in np.unique(sizes):
        sel = np.flatnonzero(sizes[order] == size)
        idx = s.ring_start[order[sel]][:, None] + np.arange(size)
        cells.append(meshio.CellBlock("polygon", s.ring_flat[idx]))
        for k, v in bdata.items():
            cell_data[k].append(v[sel])
    nseg = s.films.shape[1] - 1
    segs = np.stack([s.films[:, :-1], s.films[:, 1:]], axis=-1).reshape(-1, 2)
    if len(segs):
        cells.append(meshio.CellBlock("line", segs))
        for k, v in s.film_data().items():
            cell_data[k].append(np.repeat(v, nseg))
    return meshio.Mesh(s.points, cells, point_data={"vertex_id": s.vertex_id}, cell_data=cell_data)


def to_pyvista(mesh: FoamMesh, points_per_film: int = 16) -> pyvista.UnstructuredGrid:
    """The foam as a :class:`pyvista.UnstructuredGrid` with one cell per bubble and per film.

    Bubbles are ``VTK_POLYGON`` cells (by id), films ``VTK_POLY_LINE`` cells
    (by id) through ``points_per_film`` samples of the arc; cell data as in
    the module docstring.
    """
    import pyvista as pv

    s = _Sampled(mesh, points_per_film)
    nb = s.bubble_ids.size
    ring_conn = np.insert(s.ring_flat, s.ring_start, s.ring_size)
    n = s.films.shape[1]
    film_conn = np.column_stack([np.full(len(s.films), n), s.films]).ravel()
    conn = [ring_conn, film_conn]
    types = np.concatenate([np.full(nb, pv.CellType.POLYGON), np.full(len(s.films), pv.CellType.POLY_LINE)]).astype(
        np.uint8
    )
    grid = pv.UnstructuredGrid(np.concatenate(conn).astype(np.int64), types, s.points)
    bd, fd = s.bubble_data(), s.film_data()
    for k in bd:
        grid.cell_data[k] = np.concatenate([bd[k], fd[k]])
    grid.point_data["vertex_id"] = s.vertex_id
    return grid


def write_vtk(
    mesh: FoamMesh, path: str | os.PathLike[str], points_per_film: int = 16, compression: str | None = "zlib"
) -> Path:
    """Write the foam to a VTK XML unstructured grid (``.vtu``) that ParaView opens.

    The content is :func:`to_meshio`'s (bubbles as polygons, films as line
    segments, cell data ``kind``, ``id``, ``area``, ``pressure``, ``n_sides``,
    ``length``, ``curvature``), written by meshio in binary. The file is
    written under a temporary name and renamed, so ``path`` never holds a
    half-written file. Returns the path.
    """
    path = Path(path)
    if path.suffix.lower() != ".vtu":
        raise ValueError(f"write_vtk writes .vtu files; {path} has suffix {path.suffix!r}")
    return _write_vtu(to_meshio(mesh, points_per_film=points_per_film), path, compression)


def _write_vtu(m, path: Path, compression: str | None) -> Path:
    import meshio

    fd, tmp = tempfile.mkstemp(prefix=path.stem + ".", suffix=".tmp.vtu", dir=path.parent)
    os.close(fd)
    try:
        meshio.vtu.write(tmp, m, binary=True, compression=compression)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


class SeriesWriter:
    """A ParaView time series: one ``.vtu`` per frame and a ``.pvd`` collection.

    ``SeriesWriter("run/foam.pvd")`` writes frames ``run/foam_000000.vtu``,
    ``run/foam_000001.vtu``, ... beside the ``.pvd``, which refers to them by
    relative name. The ``.pvd`` is rewritten (atomically) after every frame, so
    at any moment it is a complete collection of the frames written so far.
    Times (s, or frame number) must be finite and increasing. Use as a context
    manager, or call :meth:`close`.

    With ``background=True`` the compression and the file writes run in one
    worker thread (zlib releases the GIL), in order, while the caller goes on; the
    foam is converted to a meshio mesh at once, so it may change right after
    :meth:`write` returns. :meth:`flush` waits for the pending frames, and an error
    in the worker is raised by the next :meth:`write`, :meth:`flush` or :meth:`close`.
    """

    def __init__(
        self,
        pvd_path: str | os.PathLike[str],
        points_per_film: int = 16,
        compression: str | None = "zlib",
        *,
        background: bool = False,
    ) -> None:
        self.path = Path(pvd_path)
        if self.path.suffix.lower() != ".pvd":
            raise ValueError(f"SeriesWriter writes a .pvd collection; {self.path} has suffix {self.path.suffix!r}")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.points_per_film = int(points_per_film)
        self.compression = compression
        self.frames: list[tuple[float, str]] = []
        self.closed = False
        self._pool = None
        self._pending: list = []
        if background:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="vtu")

    def write(self, mesh: FoamMesh, time: float) -> Path:
        """Write one frame at ``time`` and update the ``.pvd``; returns the ``.vtu`` path."""
        if self.closed:
            raise ValueError(f"SeriesWriter for {self.path} is closed")
        t = float(time)
        if not np.isfinite(t):
            raise ValueError(f"frame time must be finite, got {time!r}")
        if self.frames and t <= self.frames[-1][0]:
            raise ValueError(f"frame times must increase: {t} after {self.frames[-1][0]}")
        name = f"{self.path.stem}_{len(self.frames):06d}.vtu"
        vtu = self.path.parent / name
        m = to_meshio(mesh, points_per_film=self.points_per_film)
        self.frames.append((t, name))
        frames = list(self.frames)
        if self._pool is None:
            self._write_frame(m, vtu, frames)
            return vtu
        self._reap(wait=False)
        self._pending.append(self._pool.submit(self._write_frame, m, vtu, frames))
        return vtu

    def _write_frame(self, m, vtu: Path, frames: list[tuple[float, str]]) -> None:
        _write_vtu(m, vtu, self.compression)
        self._write_pvd(frames)

    def _reap(self, wait: bool) -> None:
        done = [f for f in self._pending if wait or f.done()]
        self._pending = [f for f in self._pending if f not in done]
        for f in done:
            f.result()  # raises the worker's error, if any

    def flush(self) -> None:
        """Wait until every frame given to :meth:`write` is on disk (a no-op without ``background``)."""
        if self._pending:
            self._reap(wait=True)

    def _write_pvd(self, frames: list[tuple[float, str]] | None = None) -> None:
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        for t, name in self.frames if frames is None else frames:
            ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part="0", file=name)
        ET.indent(root)
        fd, tmp = tempfile.mkstemp(prefix=self.path.name + ".", suffix=".tmp", dir=self.path.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                ET.ElementTree(root).write(fh, encoding="utf-8", xml_declaration=True)
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def close(self) -> None:
        """Finish the series (writes the ``.pvd`` even if no frame was written)."""
        if not self.closed:
            try:
                self.flush()
            finally:
                if self._pool is not None:
                    self._pool.shutdown(wait=True)
                self._write_pvd()
                self.closed = True

    def __enter__(self) -> SeriesWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
