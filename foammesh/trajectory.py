"""Trajectories: a foam's frames recorded by stable id, shared by simulation and experiment.

One form serves the solver's recorder, the reconstruction of image sequences
and every measurement, so a measurement written once runs on both.

Fields (``nt`` frames; ids are the mesh's stable vertex and bubble ids)
------------------------------------------------------------------------
``time (nt,)`` s (or frame / fps); ``cycle (nt,)`` int, -1 unknown;
``phase (nt,)`` int8: 0 inflation, 1 hold after inflation, 2 deflation, 3 hold
after deflation, -1 unknown; ``vertex_ids (nvid,)``, ``vertex_xy (nt, nvid, 2)``
NaN where a vertex is absent; ``bubble_ids (nbid,)``, ``bubble_xy (nt, nbid, 2)``
exact centroids, ``bubble_area (nt, nbid)``, ``bubble_pressure (nt, nbid)`` (Pa,
NaN for experiments); ``total_film_length (nt,)``; films per frame, ragged:
``film_offsets (nt + 1,)``, ``film_bubbles (total, 2)`` bubble ids (-1 = the
outside), ``film_length (total,)``; T1 events ``t1``: dict of ``time, cycle,
phase, film (n,)``, ``lost (n, 2)``, ``gained (n, 2)`` (bubble ids, -1 = the
outside), ``xy (n, 2)``; ``meta``:
``units`` ("m"/"px"), ``y_axis`` ("up"/"down"; image rows grow downwards, which
swaps clockwise and counter-clockwise), ``period`` (s, 0 if none),
``active_bubbles`` (ids), ``active_xy`` (2,), ``source``.

The file is HDF5 (h5py) with one dataset per field, grown frame by frame, so a
run interrupted mid-way leaves every frame written so far readable.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from .errors import FoamFormatError
from .mesh import FoamMesh
from .topology import T1Event

FORMAT = "foammesh-trajectory"
VERSION = 1
PHASES = {"inflation": 0, "hold_inflated": 1, "deflation": 2, "hold_deflated": 3, "unknown": -1}
_T1_FIELDS = {"time": (), "cycle": (), "phase": (), "film": (), "lost": (2,), "gained": (2,), "xy": (2,)}
_T1_DTYPES = {"time": "f8", "cycle": "i8", "phase": "i1", "film": "i8", "lost": "i8", "gained": "i8", "xy": "f8"}
_DEFAULT_META = {"units": "m", "y_axis": "up", "period": 0.0, "active_bubbles": [], "active_xy": [np.nan, np.nan]}


def frame_record(mesh: FoamMesh) -> dict[str, np.ndarray]:
    """What one frame stores of ``mesh``, indexed by vertex and bubble slot."""
    nb = mesh.n_bubble_slots
    xy = mesh.xy.copy()
    xy[mesh.v_halfedge < 0] = np.nan
    fids = mesh.film_ids()
    faces = mesh.he_bubble.reshape(-1, 2)[fids]
    faces = np.where(faces >= nb, -1, faces)
    return {
        "vertex_xy": xy,
        "bubble_xy": mesh.bubble_centroids(),
        "bubble_area": mesh.bubble_areas(),
        "bubble_pressure": mesh.bubble_pressures(),
        "film_bubbles": faces,
        "film_length": mesh.film_lengths()[fids],
    }


@dataclass
class Trajectory:
    """A recorded foam, in memory (see the module docstring for the fields)."""

    time: np.ndarray
    cycle: np.ndarray
    phase: np.ndarray
    vertex_ids: np.ndarray
    vertex_xy: np.ndarray
    bubble_ids: np.ndarray
    bubble_xy: np.ndarray
    bubble_area: np.ndarray
    bubble_pressure: np.ndarray
    total_film_length: np.ndarray
    film_offsets: np.ndarray
    film_bubbles: np.ndarray
    film_length: np.ndarray
    t1: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return int(self.time.shape[0])

    def films(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``(film_bubbles, film_length)`` of frame ``k``."""
        s, e = self.film_offsets[k], self.film_offsets[k + 1]
        return self.film_bubbles[s:e], self.film_length[s:e]

    @classmethod
    def from_meshes(
        cls,
        meshes: Sequence[FoamMesh],
        times: Sequence[float] | np.ndarray,
        *,
        cycle: Sequence[int] | None = None,
        phase: Sequence[int] | None = None,
        t1_events: Sequence[tuple[float, T1Event]] | dict[str, np.ndarray] | None = None,
        meta: dict[str, Any] | None = None,
    ) -> Trajectory:
        """A trajectory from meshes whose ids already persist across frames.

        Meshes may have different numbers of vertex and bubble slots (an id
        first seen late is NaN before); ``t1_events`` is a list of
        ``(time, T1Event)`` or the ``t1`` dict of arrays itself.
        """
        if len(meshes) != len(times):
            raise ValueError(f"{len(meshes)} meshes but {len(times)} times")
        recs = [frame_record(m) for m in meshes]
        nt = len(recs)
        nvid = max(r["vertex_xy"].shape[0] for r in recs)
        nbid = max(r["bubble_area"].shape[0] for r in recs)
        out = _empty_frames(nt, nvid, nbid)
        for k, r in enumerate(recs):
            _put(out, k, r)
        lens = np.array([len(r["film_length"]) for r in recs], dtype=np.int64)
        t1: dict[str, np.ndarray]
        if isinstance(t1_events, dict):
            t1 = {k: np.asarray(v) for k, v in t1_events.items()}
        else:
            t1 = _t1_arrays([_t1_row(e, t, -1, -1) for t, e in (t1_events or [])])
            for key in ("lost", "gained"):
                t1[key] = np.where(t1[key] >= nbid, -1, t1[key])
        return cls(
            time=np.asarray(times, dtype=np.float64),
            cycle=np.full(nt, -1, dtype=np.int64) if cycle is None else np.asarray(cycle, dtype=np.int64),
            phase=np.full(nt, -1, dtype=np.int8) if phase is None else np.asarray(phase, dtype=np.int8),
            vertex_ids=np.arange(nvid),
            bubble_ids=np.arange(nbid),
            total_film_length=np.array([r["film_length"].sum() for r in recs]),
            film_offsets=np.r_[0, np.cumsum(lens)].astype(np.int64),
            film_bubbles=np.concatenate([r["film_bubbles"] for r in recs]).reshape(-1, 2).astype(np.int64),
            film_length=np.concatenate([r["film_length"] for r in recs]),
            t1=t1,
            meta={**_DEFAULT_META, **(meta or {})},
            **out,
        )

    def save(self, path: str | Path) -> None:
        """Write the trajectory as an HDF5 file that :meth:`load` reads back."""
        with TrajectoryWriter(
            path, meta=self.meta, n_vertices=len(self.vertex_ids), n_bubbles=len(self.bubble_ids)
        ) as w:
            for k in range(self.n_frames):
                fb, fl = self.films(k)
                rec = {
                    "vertex_xy": self.vertex_xy[k],
                    "bubble_xy": self.bubble_xy[k],
                    "bubble_area": self.bubble_area[k],
                    "bubble_pressure": self.bubble_pressure[k],
                    "film_bubbles": fb,
                    "film_length": fl,
                }
                w.append_record(rec, time=self.time[k], cycle=self.cycle[k], phase=self.phase[k])
            w.add_t1_arrays(self.t1)

    @classmethod
    def load(cls, path: str | Path) -> Trajectory:
        """Read a trajectory file; :class:`FoamFormatError` names a bad file."""
        import h5py

        path = Path(path)
        try:
            f = h5py.File(path, "r")
        except (OSError, ValueError) as e:
            raise FoamFormatError(f"{path}: not a readable HDF5 trajectory ({e})") from None
        with f:
            if f.attrs.get("format") != FORMAT:
                raise FoamFormatError(f"{path}: not a foammesh trajectory (format attribute missing)")
            if int(f.attrs.get("version", -1)) > VERSION:
                raise FoamFormatError(f"{path}: trajectory version {f.attrs['version']} is newer than {VERSION}")
            try:
                nt = int(f.attrs["n_frames"])
                data = {k: f[k][:nt] for k in _FRAME_KEYS}
                total = int(f["film_offsets"][nt])
                t1n = int(f.attrs["n_t1"])
                t1 = {k: f["t1"][k][:t1n] for k in _T1_FIELDS}
                return cls(
                    time=f["time"][:nt],
                    cycle=f["cycle"][:nt],
                    phase=f["phase"][:nt],
                    vertex_ids=f["vertex_ids"][:],
                    bubble_ids=f["bubble_ids"][:],
                    total_film_length=f["total_film_length"][:nt],
                    film_offsets=f["film_offsets"][: nt + 1],
                    film_bubbles=f["film_bubbles"][:total],
                    film_length=f["film_length"][:total],
                    t1=t1,
                    meta=json.loads(f.attrs["meta"]),
                    **data,
                )
            except KeyError as e:
                raise FoamFormatError(f"{path}: trajectory is missing {e}") from None


_FRAME_KEYS = ("vertex_xy", "bubble_xy", "bubble_area", "bubble_pressure")


def _empty_frames(nt: int, nvid: int, nbid: int) -> dict[str, np.ndarray]:
    return {
        "vertex_xy": np.full((nt, nvid, 2), np.nan),
        "bubble_xy": np.full((nt, nbid, 2), np.nan),
        "bubble_area": np.full((nt, nbid), np.nan),
        "bubble_pressure": np.full((nt, nbid), np.nan),
    }


def _put(out: dict[str, np.ndarray], k: int, rec: dict[str, np.ndarray]) -> None:
    for key in _FRAME_KEYS:
        n = rec[key].shape[0]
        out[key][k, :n] = rec[key]


def _t1_row(e: T1Event, time: float, cycle: int, phase: int) -> dict[str, Any]:
    return {
        "time": time,
        "cycle": cycle,
        "phase": phase,
        "film": e.film,
        "lost": e.lost,
        "gained": e.gained,
        "xy": np.asarray(e.position, dtype=float),
    }


def _t1_arrays(rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    return {
        k: np.array([r[k] for r in rows], dtype=_T1_DTYPES[k]).reshape((len(rows),) + shape)
        for k, shape in _T1_FIELDS.items()
    }


class TrajectoryWriter:
    """Write a trajectory frame by frame to HDF5 (h5py, resizable datasets).

    Parameters
    ----------
    path : str or Path
        The ``.h5`` file, created or overwritten (``append=True`` continues one).
    meta : dict
        See the module docstring; ``units``, ``y_axis``, ``period``,
        ``active_bubbles``, ``active_xy``, ``source``.
    n_vertices, n_bubbles : int, optional
        Number of vertex and bubble id slots; default from the first mesh.

    Frames and events are flushed on every :meth:`append`, and the frame
    count attribute is written last, so a reader never sees a half frame.
    """

    def __init__(
        self,
        path: str | Path,
        meta: dict[str, Any] | None = None,
        *,
        n_vertices: int | None = None,
        n_bubbles: int | None = None,
        append: bool = False,
    ) -> None:
        import h5py

        self.path = Path(path)
        self.meta = {**_DEFAULT_META, **(meta or {})}
        self._f = h5py.File(self.path, "a" if append else "w")
        if append and self._f.attrs.get("format") == FORMAT:
            self._nt = int(self._f.attrs["n_frames"])
            self._nt1 = int(self._f.attrs["n_t1"])
            self._nv = self._f["vertex_ids"].shape[0]
            self._nb = self._f["bubble_ids"].shape[0]
            self.meta = json.loads(self._f.attrs["meta"])
        else:
            self._nt = self._nt1 = 0
            self._nv, self._nb = n_vertices, n_bubbles
            self._f.attrs["format"] = FORMAT
            self._f.attrs["version"] = VERSION
            self._f.attrs["meta"] = json.dumps(_jsonable(self.meta))
            self._f.attrs["n_frames"] = 0
            self._f.attrs["n_t1"] = 0
            g = self._f.create_group("t1")
            for k, shape in _T1_FIELDS.items():
                g.create_dataset(k, shape=(0,) + shape, maxshape=(None,) + shape, dtype=_T1_DTYPES[k], chunks=True)
            if self._nv is not None and self._nb is not None:
                self._create(self._nv, self._nb)

    def truncate(self, n_frames: int, n_t1: int) -> None:
        """Forget frames after the first ``n_frames`` and events after ``n_t1`` (for resume)."""
        self._nt = min(self._nt, int(n_frames))
        self._nt1 = min(self._nt1, int(n_t1))
        self._f.attrs["n_frames"] = self._nt
        self._f.attrs["n_t1"] = self._nt1

    @property
    def n_frames(self) -> int:
        """Frames written so far."""
        return self._nt

    @property
    def n_t1(self) -> int:
        """T1 events written so far."""
        return self._nt1

    def _create(self, nv: int, nb: int) -> None:
        f = self._f
        f.create_dataset("vertex_ids", data=np.arange(nv))
        f.create_dataset("bubble_ids", data=np.arange(nb))
        for k, dt in (("time", "f8"), ("cycle", "i8"), ("phase", "i1"), ("total_film_length", "f8")):
            f.create_dataset(k, shape=(0,), maxshape=(None,), dtype=dt, chunks=(1024,))
        f.create_dataset("vertex_xy", shape=(0, nv, 2), maxshape=(None, nv, 2), dtype="f8", chunks=(1, nv, 2))
        f.create_dataset("bubble_xy", shape=(0, nb, 2), maxshape=(None, nb, 2), dtype="f8", chunks=(1, nb, 2))
        for k in ("bubble_area", "bubble_pressure"):
            f.create_dataset(k, shape=(0, nb), maxshape=(None, nb), dtype="f8", chunks=(1, nb))
        f.create_dataset("film_offsets", data=np.zeros(1, dtype=np.int64), maxshape=(None,), chunks=(1024,))
        f.create_dataset("film_bubbles", shape=(0, 2), maxshape=(None, 2), dtype="i8", chunks=(4096, 2))
        f.create_dataset("film_length", shape=(0,), maxshape=(None,), dtype="f8", chunks=(4096,))

    def append(self, mesh: FoamMesh, *, time: float, cycle: int = -1, phase: int = -1) -> None:
        """Record ``mesh`` as the next frame at ``time`` (s)."""
        self.append_record(frame_record(mesh), time=time, cycle=cycle, phase=phase)

    def append_record(self, rec: dict[str, np.ndarray], *, time: float, cycle: int = -1, phase: int = -1) -> None:
        """Record one frame given as :func:`frame_record` arrays."""
        f = self._f
        if "vertex_ids" not in f:
            self._nv, self._nb = rec["vertex_xy"].shape[0], rec["bubble_area"].shape[0]
            self._create(self._nv, self._nb)
        k = self._nt
        if rec["vertex_xy"].shape[0] > self._f["vertex_ids"].shape[0]:
            raise ValueError(f"{self.path}: frame {k} has more vertex slots than the trajectory")
        if rec["bubble_area"].shape[0] > self._f["bubble_ids"].shape[0]:
            raise ValueError(f"{self.path}: frame {k} has more bubble slots than the trajectory")
        for key, val in (("time", time), ("cycle", cycle), ("phase", phase)):
            f[key].resize((k + 1,))
            f[key][k] = val
        frame = _empty_frames(1, self._f["vertex_ids"].shape[0], self._f["bubble_ids"].shape[0])
        _put(frame, 0, rec)
        for key in _FRAME_KEYS:
            d = f[key]
            d.resize((k + 1,) + d.shape[1:])
            d[k] = frame[key][0]
        f["total_film_length"].resize((k + 1,))
        f["total_film_length"][k] = float(np.sum(rec["film_length"]))
        start = int(f["film_offsets"][k])
        n = len(rec["film_length"])
        f["film_bubbles"].resize((start + n, 2))
        f["film_bubbles"][start:] = np.asarray(rec["film_bubbles"]).reshape(-1, 2)
        f["film_length"].resize((start + n,))
        f["film_length"][start:] = rec["film_length"]
        f["film_offsets"].resize((k + 2,))
        f["film_offsets"][k + 1] = start + n
        self._nt = k + 1
        f.attrs["n_frames"] = self._nt
        f.flush()

    def add_t1(self, event: T1Event, *, time: float, cycle: int = -1, phase: int = -1) -> None:
        """Record one T1 event."""
        self.add_t1_arrays(_t1_arrays([_t1_row(event, time, cycle, phase)]))

    def add_t1_arrays(self, t1: dict[str, np.ndarray]) -> None:
        """Record several T1 events given as arrays (the ``t1`` field's form)."""
        n = len(t1.get("time", ()))
        if n == 0:
            return
        g = self._f["t1"]
        for k, shape in _T1_FIELDS.items():
            val = np.asarray(t1[k]).reshape((n,) + shape)
            if k in ("lost", "gained") and self._nb is not None:
                # Faces past the bubble slots are the outside: -1, as in film_bubbles.
                val = np.where(val >= self._nb, -1, val)
            g[k].resize((self._nt1 + n,) + shape)
            g[k][self._nt1 :] = val
        self._nt1 += n
        self._f.attrs["n_t1"] = self._nt1
        self._f.flush()

    def close(self) -> None:
        """Flush and close the file."""
        if self._f.id.valid:
            self._f.close()

    def __enter__(self) -> TrajectoryWriter:
        return self

    def __exit__(self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple | np.ndarray):
        return (
            [_jsonable(v) for v in np.asarray(x).tolist()] if isinstance(x, np.ndarray) else [_jsonable(v) for v in x]
        )
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x
