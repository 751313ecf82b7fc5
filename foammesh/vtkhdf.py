"""A ParaView time series in one VTKHDF file (``.vtkhdf``): each topology once, the moving points per frame.

The file is VTK's HDF5 format (a transient ``UnstructuredGrid``, VTKHDF
version 2.0: ``/VTKHDF`` and its ``Steps`` group), which ParaView 5.12 and
later (VTK 9.3 and later, ``vtkHDFReader``) open as one time series. The cells
and arrays are those of :func:`foammesh.vtk.to_pyvista`: one ``VTK_POLYGON``
per live bubble (by id), then one ``VTK_POLY_LINE`` per live film (by id)
through ``points_per_film`` samples of its arc, with the cell data ``kind``,
``id``, ``area``, ``pressure``, ``n_sides``, ``length``, ``curvature`` and the
point data ``vertex_id`` of :mod:`foammesh.vtk`.

Storage: a *part* in the VTKHDF sense is one topology (the cells, their
connectivity and the arrays fixed by it: ``kind``, ``id``, ``n_sides``,
``vertex_id``). A frame appends only its points and its per-frame cell arrays
(``area``, ``pressure``, ``length``, ``curvature``) and points at its part
through ``Steps/PartOffsets``, ``CellOffsets`` and ``ConnectivityIdOffsets``;
a frame whose topology differs from the previous frame's (a T1 re-wires four
films, a T2 removes a bubble) starts a new part. Every growing dataset is
chunked (one chunk a frame; the points' x, y and z apart) and compressed
(shuffle + gzip).

Precision: point coordinates are rounded to a grid of ``resolution`` (by
default the power of two at or below 1/4096 of the first frame's mean film
length: 0.5 µm for films of 3 mm, so a point is off by at most 1/8192 of a
film, less than a 16-point polyline's own distance from the arc, up to ~1/1000
of a film) and stored in single precision; the cell data ``area``, ``length``
and ``curvature`` in single precision and ``pressure`` in double (it is
atmospheric plus a few pascals). On a foam of 10^3 bubbles a frame takes
~190 kB, against ~1.5 MB for a zlib ``.vtu``. ``resolution=None,
precision="double"`` stores the sampled points exactly.
"""

from __future__ import annotations

import os
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np

from .vtk import _Sampled

if TYPE_CHECKING:
    from .mesh import FoamMesh

#: VTK cell type of a bubble (``VTK_POLYGON``) and of a film (``VTK_POLY_LINE``).
VTK_POLYGON, VTK_POLY_LINE = 7, 4
_STATIC_CELL = ("kind", "id", "n_sides")  # fixed by the topology: stored once per part
_FRAME_CELL = ("area", "pressure", "length", "curvature")  # stored per frame
_CELL = _STATIC_CELL + _FRAME_CELL
_RESOLUTION = "foammesh_point_resolution"  # a file attribute (outside /VTKHDF, which readers ignore)
_PART_ARRAYS = ("NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds")
_STEP_ARRAYS = ("Values", "PartOffsets", "NumberOfParts", "PointOffsets", "CellOffsets", "ConnectivityIdOffsets")


def _cell_dtype(name: str, dtype: np.dtype) -> np.dtype:
    """Storage type of a per-frame cell array: ``dtype``, but pressure always double (1e5 Pa + a few Pa)."""
    return np.dtype(np.float64) if name == "pressure" else dtype


class _Frame:
    """One frame's arrays in VTKHDF layout: the topology (for comparison) and the per-frame values."""

    def __init__(self, mesh: FoamMesh, points_per_film: int, dtype: np.dtype, resolution: float | None) -> None:
        s = _Sampled(mesh, points_per_film)
        nb, nf = s.bubble_ids.size, s.film_ids.size
        n = s.films.shape[1]
        self.types = np.concatenate([np.full(nb, VTK_POLYGON), np.full(nf, VTK_POLY_LINE)]).astype(np.uint8)
        sizes = np.concatenate([s.ring_size, np.full(nf, n)])
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.connectivity = np.concatenate([s.ring_flat, s.films.ravel()]).astype(np.int64)
        self.vertex_id = s.vertex_id.astype(np.int64)
        bd, fd = s.bubble_data(), s.film_data()
        self.cell = {k: np.concatenate([bd[k], fd[k]]) for k in bd}
        p = s.points if resolution is None else np.round(s.points / resolution) * resolution
        self.points = p.astype(dtype)

    def same_topology(self, other: _Frame | None) -> bool:
        """Whether ``other`` has the same cells, connectivity and ids (so it can share a part)."""
        if other is None:
            return False
        return all(np.array_equal(getattr(self, k), getattr(other, k))
                   for k in ("types", "offsets", "connectivity", "vertex_id")) and all(
            np.array_equal(self.cell[k], other.cell[k]) for k in _STATIC_CELL)  # fmt: skip


class VTKHDFWriter:
    """Write a foam's frames to one transient ``.vtkhdf`` file (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The ``.vtkhdf`` file; created (or overwritten), or continued with ``append=True``.
    points_per_film : int
        Samples per film arc, its two vertices included (at least 2).
    precision : {"single", "double"}
        Floating type of the point coordinates and of the cell data ``area``, ``length``
        and ``curvature`` (``pressure`` is always double).
    resolution : float, "auto" or None
        Grid (mesh units: m, or px) the point coordinates are rounded to; ``"auto"``
        (default): the largest power of two at most 1/4096 of the first frame's mean
        film length; None: no rounding. A continued file keeps its own.
    compression : int or None
        gzip level (0-9) of the growing datasets (with the shuffle filter); None for none.
    append : bool
        Continue an existing file written by this class (use :meth:`truncate` to drop
        frames after a checkpoint).

    Times (s, or frame number) must be finite and increasing. Every frame is
    flushed to disk before :meth:`write` returns, and ``Steps/NSteps`` is written
    last, so a file cut short holds every frame written before. Use as a context
    manager, or call :meth:`close`.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        points_per_film: int = 16,
        *,
        precision: str = "single",
        resolution: float | str | None = "auto",
        compression: int | None = 4,
        append: bool = False,
    ) -> None:
        import h5py

        self.path = Path(path)
        if self.path.suffix.lower() != ".vtkhdf":
            raise ValueError(f"VTKHDFWriter writes a .vtkhdf file; {self.path} has suffix {self.path.suffix!r}")
        if precision not in ("single", "double"):
            raise ValueError(f"precision must be 'single' or 'double', got {precision!r}")
        if compression is not None and not 0 <= int(compression) <= 9:
            raise ValueError(f"compression must be a gzip level 0-9 or None, got {compression!r}")
        self.points_per_film = int(points_per_film)
        if self.points_per_film < 2:
            raise ValueError(f"points_per_film must be at least 2, got {points_per_film}")
        self.dtype = np.dtype(np.float32 if precision == "single" else np.float64)
        if not (resolution is None or resolution == "auto" or (isinstance(resolution, float | int) and resolution > 0)):
            raise ValueError(f"resolution must be a positive length, 'auto' or None, got {resolution!r}")
        self._resolution = resolution
        self._filters: dict[str, Any] = {}
        if compression is not None:
            self._filters = {"compression": "gzip", "compression_opts": int(compression), "shuffle": True}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.closed = False
        self._last: _Frame | None = None
        if append and self.path.exists():
            self._f = h5py.File(self.path, "a")
            root = self._f.get("VTKHDF")
            if root is None or "Steps" not in root:
                self._f.close()
                raise ValueError(f"{self.path} is not a transient VTKHDF file this writer can continue")
            self._root = root
            self._resolution = self._f.attrs.get(_RESOLUTION, self._resolution)
            self._last = self._read_last_part()
        else:
            self._f = h5py.File(self.path, "w")
            self._create()

    # ------------------------------------------------------------ layout
    def _create(self) -> None:
        f = self._f
        root = f.create_group("VTKHDF")
        root.attrs["Version"] = np.array([2, 0], dtype=np.int64)
        root.attrs.create("Type", np.bytes_("UnstructuredGrid"))  # fixed-length ASCII, as VTK writes it
        self._root = root
        for name in _PART_ARRAYS:
            self._grow(name, (), np.int64, 64, filters=False)
        root.create_group("FieldData")
        steps = root.create_group("Steps")
        steps.attrs["NSteps"] = np.int64(0)
        self._grow("Steps/Values", (), np.float64, 1024, filters=False)
        for name in (*_STEP_ARRAYS[1:], "PointDataOffsets/vertex_id", *(f"CellDataOffsets/{c}" for c in _CELL)):
            self._grow(f"Steps/{name}", (), np.int64, 1024, filters=False)

    def _create_data(self, fr: _Frame) -> None:
        """The topology and frame datasets, chunked to the first frame's sizes (one chunk a frame or a part)."""
        cap = 1 << 20
        npt, nc, nconn = fr.points.shape[0], fr.types.size, fr.connectivity.size
        # Points in chunks of one column (x, y, z apart: ~12% smaller compressed, and z = 0 costs nothing).
        self._grow("Points", (3,), self.dtype, min(npt, cap), column=True)
        self._grow("Types", (), np.uint8, min(nc, cap))
        self._grow("Offsets", (), np.int64, min(nc + 1, cap))
        self._grow("Connectivity", (), np.int64, min(nconn, cap))
        self._grow("PointData/vertex_id", (), np.int64, min(npt, cap))
        for c in _CELL:
            self._grow(f"CellData/{c}", (), np.int64 if c in _STATIC_CELL else _cell_dtype(c, self.dtype), min(nc, cap))

    def _grow(
        self, name: str, shape: tuple[int, ...], dtype: Any, rows: int, filters: bool = True, column: bool = False
    ) -> None:
        """An empty dataset ``/VTKHDF/name`` growing along its first axis, in chunks of ``rows`` rows."""
        chunks = (max(1, rows), *((1,) * len(shape) if column else shape))
        self._root.create_dataset(name, shape=(0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=chunks,
                                  **(self._filters if filters else {}))  # fmt: skip

    def _append(self, name: str, data: np.ndarray | float | int) -> int:
        """Append ``data`` along the first axis of ``/VTKHDF/name``; returns the offset it starts at."""
        d = self._root[name]
        arr = np.asarray(data)
        arr = arr.reshape((-1, *d.shape[1:]))
        start = d.shape[0]
        d.resize((start + arr.shape[0], *d.shape[1:]))
        d[start:] = arr
        return start

    # ------------------------------------------------------------ frames
    @property
    def resolution(self) -> float | None:
        """The grid the points are rounded to (mesh units), None if they are not; set at the first frame."""
        r = self._resolution
        return None if r is None or r == "auto" or not np.isfinite(float(r)) else float(r)

    @property
    def n_frames(self) -> int:
        """Frames written so far."""
        return int(self._root["Steps"].attrs["NSteps"])

    @property
    def times(self) -> np.ndarray:
        """Times of the frames written so far."""
        return self._root["Steps/Values"][: self.n_frames]

    def write(self, mesh: FoamMesh, time: float) -> int:
        """Append ``mesh`` as the frame at ``time``; returns the frame's index."""
        if self.closed:
            raise ValueError(f"VTKHDFWriter for {self.path} is closed")
        t = float(time)
        if not np.isfinite(t):
            raise ValueError(f"frame time must be finite, got {time!r}")
        k = self.n_frames
        if k and t <= float(self._root["Steps/Values"][k - 1]):
            raise ValueError(f"frame times must increase: {t} after {float(self._root['Steps/Values'][k - 1])}")
        if self._resolution == "auto":
            lengths = mesh.film_lengths()[mesh.film_ids()]
            self._resolution = float(2.0 ** np.floor(np.log2(lengths.mean() / 4096))) if lengths.size else None
        fr = _Frame(mesh, self.points_per_film, self.dtype, self.resolution)
        root = self._root
        if "Points" not in root:
            self._create_data(fr)
            self._f.attrs[_RESOLUTION] = np.nan if self.resolution is None else self.resolution
        if not fr.same_topology(self._last):
            part = self._append("NumberOfPoints", fr.points.shape[0])
            self._append("NumberOfCells", fr.types.size)
            self._append("NumberOfConnectivityIds", fr.connectivity.size)
            cells = self._append("Types", fr.types)
            self._append("Offsets", fr.offsets)
            conn = self._append("Connectivity", fr.connectivity)
            vid = self._append("PointData/vertex_id", fr.vertex_id)
            static = {k: self._append(f"CellData/{k}", fr.cell[k]) for k in _STATIC_CELL}
            self._last = fr
            self._part = (part, cells, conn, vid, static)
        part, cells, conn, vid, static = self._part
        steps = "Steps/"
        self._append(steps + "Values", t)
        self._append(steps + "PartOffsets", part)
        self._append(steps + "NumberOfParts", 1)
        self._append(steps + "PointOffsets", self._append("Points", fr.points))
        self._append(steps + "CellOffsets", cells)
        self._append(steps + "ConnectivityIdOffsets", conn)
        self._append(steps + "PointDataOffsets/vertex_id", vid)
        for c in _STATIC_CELL:
            self._append(steps + f"CellDataOffsets/{c}", static[c])
        for c in _FRAME_CELL:
            self._append(steps + f"CellDataOffsets/{c}", self._append(f"CellData/{c}", fr.cell[c]))
        self._f.flush()
        root["Steps"].attrs["NSteps"] = np.int64(k + 1)
        self._f.flush()
        return k

    def _read_last_part(self) -> _Frame | None:
        """The topology of the last written frame's part, read back (to continue a file)."""
        root = self._root
        k = self.n_frames
        if k == 0:
            return None
        st = root["Steps"]
        part = int(st["PartOffsets"][k - 1])
        cells = int(st["CellOffsets"][k - 1])
        conn = int(st["ConnectivityIdOffsets"][k - 1])
        vid = int(st["PointDataOffsets/vertex_id"][k - 1])
        nc = int(root["NumberOfCells"][part])
        npt = int(root["NumberOfPoints"][part])
        nconn = int(root["NumberOfConnectivityIds"][part])
        fr = _Frame.__new__(_Frame)
        fr.types = root["Types"][cells : cells + nc]
        fr.offsets = root["Offsets"][cells + part : cells + part + nc + 1]
        fr.connectivity = root["Connectivity"][conn : conn + nconn]
        fr.vertex_id = root["PointData/vertex_id"][vid : vid + npt]
        static = {c: int(st[f"CellDataOffsets/{c}"][k - 1]) for c in _STATIC_CELL}
        fr.cell = {c: root[f"CellData/{c}"][o : o + nc] for c, o in static.items()}
        self._part = (part, cells, conn, vid, static)
        return fr

    def truncate(self, n_frames: int) -> None:
        """Drop the frames after the first ``n_frames`` (and the parts only they used), to resume a run."""
        n = int(n_frames)
        if not 0 <= n <= self.n_frames:
            raise ValueError(f"truncate: {n} frames asked, the file holds {self.n_frames}")
        root, st = self._root, self._root["Steps"]
        # Sizes the datasets had just after frame n - 1 (or empty).
        ends: dict[str, int] = {}
        if n:
            last = n - 1
            part = int(st["PartOffsets"][last])
            nc = int(root["NumberOfCells"][part])
            npt = int(root["NumberOfPoints"][part])
            cells = int(st["CellOffsets"][last])
            nconn = int(root["NumberOfConnectivityIds"][part])
            ends = {
                "Points": int(st["PointOffsets"][last]) + npt,
                "Types": cells + nc,
                "Offsets": cells + part + nc + 1,
                "PointData/vertex_id": int(st["PointDataOffsets/vertex_id"][last]) + npt,
                "Connectivity": int(st["ConnectivityIdOffsets"][last]) + nconn,
            }
            for p in _PART_ARRAYS:
                ends[p] = part + 1
            for c in _CELL:
                ends[f"CellData/{c}"] = int(st[f"CellDataOffsets/{c}"][last]) + nc
        for name in ("Points", "Types", "Offsets", "Connectivity", "PointData/vertex_id", *_PART_ARRAYS,
                     *(f"CellData/{c}" for c in _CELL)):  # fmt: skip
            if name in root:  # the data sets are made at the first frame
                root[name].resize((ends.get(name, 0), *root[name].shape[1:]))
        step_sets = [*_STEP_ARRAYS, "PointDataOffsets/vertex_id"]
        step_sets += [f"CellDataOffsets/{c}" for c in _CELL]
        for name in step_sets:
            st[name].resize((n,))
        st.attrs["NSteps"] = np.int64(n)
        self._f.flush()
        self._last = self._read_last_part()

    def flush(self) -> None:
        """A no-op (every frame is on disk when :meth:`write` returns); for the series-writer interface."""

    def close(self) -> None:
        """Close the file."""
        if not self.closed:
            self._f.close()
            self.closed = True

    def __enter__(self) -> VTKHDFWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
