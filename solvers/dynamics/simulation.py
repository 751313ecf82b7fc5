"""`Simulation`: a foam driven by a protocol, with automatic T1s, recording and checkpoints.

``Simulation(mesh, params, protocol, active=[b], fraction=0.5).run(10)`` advances
the overdamped foam (the implicit :class:`solvers.dynamics.evolve.Evolver`) cycle by
cycle. The integrator restarts at every kink of the protocol and carries its history
across T1s within a segment, so a run resumed from a checkpoint (written at the
end of each cycle) takes exactly the steps of an uninterrupted one. With ``out=DIR`` it writes
``DIR/trajectory.h5`` (:class:`foammesh.trajectory.TrajectoryWriter`), the
ParaView series ``DIR/foam.vtkhdf`` (one file, :class:`foammesh.vtkhdf.VTKHDFWriter`;
or, with ``vtk_format="pvd"``, ``DIR/foam.pvd`` + one ``.vtu`` per frame,
:class:`foammesh.vtk.SeriesWriter`) and ``DIR/checkpoint.npz``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm.auto import tqdm

from foammesh import FoamMesh, T1Event, T2Event
from foammesh.trajectory import Trajectory, TrajectoryWriter
from solvers.dynamics.drive import Drive, Protocol, RampHold, Sine
from solvers.dynamics.evolve import Evolver
from solvers.dynamics.gas_exchange import GasExchange
from solvers.dynamics.params import Params

#: Formats of the ParaView series a :class:`Simulation` writes (the first is the default).
VTK_FORMATS = ("vtkhdf", "pvd")


@dataclass
class T1Record:
    """One logged T1: time (s), cycle, phase label and the mesh's event."""

    time: float
    cycle: int
    phase: int
    event: T1Event


@dataclass
class T2Record:
    """One logged T2: time (s), cycle, phase label and the mesh's event."""

    time: float
    cycle: int
    phase: int
    event: T2Event


def central_bubble(mesh: FoamMesh) -> int:
    """Id of the live bubble whose centroid is nearest the foam's area-weighted centre."""
    c = mesh.bubble_centroids()
    a = mesh.bubble_areas()
    ok = np.isfinite(a)
    centre = (c[ok] * a[ok, None]).sum(0) / a[ok].sum()
    d = np.where(ok, np.hypot(*(c - centre).T), np.inf)
    return int(np.argmin(d))


def _protocol_spec(p: Protocol) -> dict[str, Any]:
    if isinstance(p, RampHold):
        return {"kind": "ramp_hold", "period": p.period, "ramp_fraction": p.ramp_fraction}
    if isinstance(p, Sine):
        return {"kind": "sine", "period": p.period}
    return {"kind": "custom", "period": p.period}


def protocol_from_spec(spec: dict[str, Any]) -> Protocol:
    """A protocol from its dict form (``kind`` = ``ramp_hold`` or ``sine``)."""
    d = dict(spec)
    kind = d.pop("kind", "ramp_hold")
    if kind == "ramp_hold":
        return RampHold(**d)
    if kind == "sine":
        return Sine(**d)
    raise ValueError(f"protocol kind {kind!r} cannot be rebuilt from a file (known: ramp_hold, sine)")


class Simulation:
    """A foam, parameters and a drive protocol, advanced cycle by cycle.

    Parameters
    ----------
    mesh : FoamMesh
        The foam (advanced in place); relax it first for a clean start.
    params : Params, optional
        Physical and numerical parameters (default: the paper's).
    protocol : RampHold, Sine or Custom, optional
        Time profile of the drive (default ``RampHold()``: 32 s, ramps of 8 s).
    active : sequence of int, optional
        Active bubble ids (default: the central bubble).
    volume, fraction, radius_change : float, optional
        Amplitude as a volume (m^3), as a fraction of each active bubble's
        volume, or as the growth of its equivalent radius in mean bubble diameters
        (see :class:`solvers.dynamics.drive.Drive`; default ``fraction=0.5``).
    out : str or Path, optional
        Output directory (trajectory, ParaView series, checkpoint); default: keep
        the frames in memory.
    record_every : float
        Interval (s) between recorded frames.
    vtk : bool
        Also write the ParaView series (with ``out``).
    vtk_format : {"vtkhdf", "pvd"}
        The series' format: ``"vtkhdf"`` (default) one ``foam.vtkhdf`` file (ParaView
        5.12 or later) that stores each topology once and the moving points per frame;
        ``"pvd"`` a ``foam.pvd`` collection of one ``.vtu`` per frame (any ParaView).
    progress : bool
        Show a tqdm bar over cycles.

    With ``params.permeability > 0`` the gas also diffuses through the films
    (:class:`solvers.dynamics.gas_exchange.GasExchange`, attribute ``exchange``: its
    ``outside`` is what a free cluster gave the air), active bubbles included.

    ``t1_log`` holds the T1s this object ran (after a resume, those since it);
    ``evolver.t1_count`` and ``evolver.t2_count`` count the whole run's T1s and T2s,
    across resumes (the checkpoint carries them).
    """

    def __init__(
        self,
        mesh: FoamMesh,
        params: Params | None = None,
        protocol: Protocol | None = None,
        *,
        active: list[int] | None = None,
        volume: float | None = None,
        fraction: float | None = None,
        radius_change: float | None = None,
        out: str | Path | None = None,
        record_every: float = 1.0,
        vtk: bool = True,
        vtk_format: str = "vtkhdf",
        progress: bool = True,
        _resume: dict[str, Any] | None = None,
    ) -> None:
        self.mesh = mesh
        self.params = params or Params()
        self.protocol = protocol or RampHold()
        self.active = [central_bubble(mesh)] if active is None else [int(b) for b in active]
        if volume is None and fraction is None and radius_change is None:
            fraction = 0.5
        if not record_every > 0:
            raise ValueError(f"record_every must be positive (s), got {record_every!r}")
        if vtk_format not in VTK_FORMATS:
            raise ValueError(f"vtk_format must be one of {', '.join(VTK_FORMATS)}, got {vtk_format!r}")
        self.vtk_format = vtk_format
        if _resume is not None:
            z = _resume["data"]
            self.drive = Drive.restored(self.protocol, self.active, z["drive_gas0"], z["drive_p0"], z["drive_v0"],
                                        z["drive_dv"], gamma=self.params.gamma)  # fmt: skip
        else:
            self.drive = Drive(mesh, self.protocol, self.active, volume=volume, fraction=fraction,
                               radius_change=radius_change, gamma=self.params.gamma)  # fmt: skip
        self.period = float(getattr(self.protocol, "period", 0.0))
        if self.period <= 0:
            raise ValueError("the protocol needs a period to run by cycles")
        self.record_every = float(record_every)
        self.progress = progress
        self.t = 0.0
        self.cycles_done = 0
        self.t1_log: list[T1Record] = []
        self.t2_log: list[T2Record] = []
        # A permeable foam's gas diffuses through the films (solvers.dynamics.gas_exchange); the drive rides on it.
        self.exchange = GasExchange(mesh, self.params, self.drive) if self.params.permeability > 0 else None
        gas_at = self.drive.gas_at if self.exchange is None else self.exchange.gas_at
        on_step = None if self.exchange is None else self.exchange.update
        self.evolver = Evolver(mesh, self.params, gas_at, on_t1=self._on_t1, on_t2=self._on_t2, on_step=on_step,
                               prescribed=self.active)  # fmt: skip
        self.out = None if out is None else Path(out)
        self._frames: list[tuple[float, FoamMesh]] = []
        self.writer: TrajectoryWriter | None = None
        self.series: Any = None
        if self.out is not None:
            self.out.mkdir(parents=True, exist_ok=True)
            meta = dict(units="m", y_axis="up", period=self.period, active_bubbles=self.active,
                        active_xy=mesh.bubble_centroids()[self.active[0]].tolist(), source="simulation",
                        params=self.params.to_dict(), protocol=_protocol_spec(self.protocol))  # fmt: skip
            self.writer = TrajectoryWriter(self.out / "trajectory.h5", meta, append=_resume is not None)
            if vtk and vtk_format == "vtkhdf":
                from foammesh.vtkhdf import VTKHDFWriter

                self.series = VTKHDFWriter(self.out / "foam.vtkhdf", append=_resume is not None)
            elif vtk:
                from foammesh.vtk import SeriesWriter

                # Compressing the frames in a worker thread overlaps it with the solver (~0.2 s a frame at 10^3).
                self.series = SeriesWriter(self.out / "foam.pvd", background=True)
        if _resume is not None:
            self._restore(_resume)
        else:
            self._record(0.0)

    # ------------------------------------------------------------ recording
    def _on_t1(self, ev: T1Event, t: float) -> None:
        rec = T1Record(t, self.drive.cycle(t), self.drive.phase(t), ev)
        self.t1_log.append(rec)
        if self.writer is not None:
            self.writer.add_t1(ev, time=t, cycle=rec.cycle, phase=rec.phase)

    def _on_t2(self, ev: T2Event, t: float) -> None:
        if self.exchange is not None:
            self.exchange.t2(ev, t)
        self.t2_log.append(T2Record(t, self.drive.cycle(t), self.drive.phase(t), ev))

    def _record(self, t: float) -> None:
        cyc, ph = self.drive.cycle(t), self.drive.phase(t)
        if self.writer is not None:
            self.writer.append(self.mesh, time=t, cycle=cyc, phase=ph)
            if self.series is not None:
                self.series.write(self.mesh, t)
        else:
            self._frames.append((t, self.mesh.copy()))

    # ----------------------------------------------------------------- run
    def run(self, n_cycles: int, on_cycle: Callable[[Simulation], None] | None = None) -> Trajectory:
        """Advance ``n_cycles`` more cycles; returns the whole trajectory recorded so far.

        ``on_cycle(sim)``, if given, is called at the end of every cycle, after its checkpoint.
        """
        bar = tqdm(total=n_cycles, unit="cycle", disable=not self.progress, desc="simulate")
        for _ in range(int(n_cycles)):
            t0 = self.t
            t1 = t0 + self.period
            cuts = [t0, *self.protocol.corners(t0, t1), t1]
            n_rec = int(np.floor((t1 - t0) / self.record_every + 1e-9))
            rec = [t0 + (k + 1) * self.record_every for k in range(n_rec)]
            for a, b in zip(cuts[:-1], cuts[1:], strict=True):
                self.evolver.advance(a, b, record_times=[r for r in rec if a < r <= b], on_record=self._record)
            self.t = t1
            self.cycles_done += 1
            if self.out is not None:
                self.checkpoint(self.out / "checkpoint.npz")
            if on_cycle is not None:
                on_cycle(self)
            bar.update(1)
            bar.set_postfix(t=f"{self.t:.0f}s", T1=self.evolver.t1_count)
        bar.close()
        return self.trajectory()

    def trajectory(self) -> Trajectory:
        """The frames recorded so far (read back from the HDF5 file when there is one)."""
        if self.writer is not None:
            self.writer._f.flush()
            return Trajectory.load(self.writer.path)
        times = [t for t, _ in self._frames]
        return Trajectory.from_meshes(
            [m for _, m in self._frames], times,
            cycle=[self.drive.cycle(t) for t in times], phase=[self.drive.phase(t) for t in times],
            t1_events=[(r.time, r.event) for r in self.t1_log],
            meta=dict(period=self.period, active_bubbles=self.active, source="simulation"),
        )  # fmt: skip

    def close(self) -> None:
        """Close the output files."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None
        if self.series is not None:
            self.series.close()
            self.series = None

    # ---------------------------------------------------------- checkpoints
    def checkpoint(self, path: str | Path) -> None:
        """Write the full state (mesh arrays, time, drive, counters) to ``path`` (.npz)."""
        if self.series is not None:
            self.series.flush()  # the checkpoint lists only frames that are on disk
        m = self.mesh
        meta = dict(
            t=self.t, cycles_done=self.cycles_done, gap=m.gap, p_ext=m.p_ext, boundary=m.boundary,
            params=self.params.to_dict(), protocol=_protocol_spec(self.protocol), active=self.active,
            record_every=self.record_every, t1_count=self.evolver.t1_count, t2_count=self.evolver.t2_count,
            t2=[[r.time, r.cycle, r.phase, r.event.bubble, r.event.vertex, list(r.event.removed_vertices),
                 list(r.event.removed_films), list(r.event.neighbors), r.event.position.tolist()] for r in self.t2_log],
            n_frames=self.writer.n_frames if self.writer else 0, n_t1=self.writer.n_t1 if self.writer else 0,
            vtk_format=self.vtk_format, vtk_frames=getattr(self.series, "frames", []),
            vtkhdf_frames=self.series.n_frames if self.vtk_format == "vtkhdf" and self.series is not None else 0,
        )  # fmt: skip
        arrays = {f"mesh_{n}": getattr(m, n) for n in FoamMesh.ARRAYS}
        arrays.update(
            drive_gas0=self.drive.gas0, drive_p0=self.drive.p0, drive_v0=self.drive.v0, drive_dv=self.drive.dv
        )
        if self.exchange is not None:
            arrays.update(self.exchange.state())
        tmp = Path(path).with_suffix(".tmp.npz")
        np.savez(tmp, meta=np.array(json.dumps(meta)), **arrays)
        tmp.replace(path)

    @classmethod
    def resume(cls, out: str | Path, *, progress: bool = True, vtk: bool = True) -> Simulation:
        """Continue the run in ``out`` from its last checkpoint (frames after it are dropped)."""
        out = Path(out)
        ck = out / "checkpoint.npz"
        if not ck.exists():
            raise FileNotFoundError(2, "no checkpoint to resume from", str(ck))
        with np.load(ck) as z:
            data = {k: z[k] for k in z.files}
        meta = json.loads(str(data["meta"]))
        mesh = FoamMesh(*(data[f"mesh_{n}"] for n in FoamMesh.ARRAYS), gap=meta["gap"], p_ext=meta["p_ext"],
                        boundary=meta["boundary"])  # fmt: skip
        proto = protocol_from_spec(meta["protocol"])
        sim = cls(mesh, Params.from_dict(meta["params"]), proto, active=meta["active"], volume=1.0, out=out,
                  record_every=meta["record_every"], vtk=vtk, vtk_format=meta.get("vtk_format", "pvd"),
                  progress=progress,
                  _resume={"meta": meta, "data": data})  # fmt: skip
        return sim

    def _restore(self, r: dict[str, Any]) -> None:
        meta = r["meta"]
        self.t = float(meta["t"])
        self.cycles_done = int(meta["cycles_done"])
        self.evolver.t1_count = int(meta["t1_count"])
        self.t2_log = [T2Record(float(t), int(c), int(ph), T2Event(int(b), int(v), tuple(rv), tuple(rf), tuple(nb),
                                                                      np.array(pos)))
                       for t, c, ph, b, v, rv, rf, nb, pos in meta.get("t2", [])]  # fmt: skip
        self.evolver.t2_count = int(meta.get("t2_count", len(self.t2_log)))
        if self.exchange is not None:
            self.exchange.restore(r["data"])
        if self.writer is not None:
            self.writer.truncate(meta["n_frames"], meta["n_t1"])
        if self.series is not None and self.vtk_format == "vtkhdf":
            self.series.truncate(meta["vtkhdf_frames"])
        elif self.series is not None:
            self.series.frames = [tuple(f) for f in meta["vtk_frames"]]


def passive_volume_change(traj: Trajectory, active: list[int]) -> float:
    """Largest peak-to-trough relative area change of a passive bubble over the trajectory."""
    a = traj.bubble_area
    keep = np.ones(a.shape[1], dtype=bool)
    keep[np.asarray(active, dtype=int)] = False
    a = a[:, keep]
    ok = np.all(np.isfinite(a), axis=0)
    a = a[:, ok]
    return float(np.max((a.max(0) - a.min(0)) / a.mean(0))) if a.size else float("nan")
