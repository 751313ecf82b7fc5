"""``foam bench soak``: a long driven run's health, checked cycle by cycle.

The paper's protocol (32 s ramp-hold; amplitude the paper's, the active bubble's
radius grown by one mean bubble diameter, so T1s happen) on a relaxed free
Voronoi cluster for many cycles, with at the end of
every cycle: every coordinate, height and gas content finite; the line-tension
energy ``lambda g L`` (J) within ``--energy-band`` of the first cycle's; the passive
bubbles' gas unchanged (the drive moves only the active one's, and it is back to
its start at a cycle's end); the process's resident memory. The run directory
is copied at the middle cycle's checkpoint and resumed from the copy; the
resumed run's last state must equal the uninterrupted run's bit for bit (the copy
is ``OUT-mid`` beside the run directory ``OUT``); with ``--resume-alongside`` the
resumed half runs in a second process from the middle cycle on, beside the
uninterrupted run's second half (on 2 cores, the whole soak in about the time of
the uninterrupted run). Run by
hand (``foam bench soak --bubbles 10000 --cycles 100``); the checks run in the
suite on a small foam through :func:`soak`.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import resource
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import foammesh as fm
from solvers.dynamics.bench_cycles import RELAX_METHODS
from solvers.dynamics.drive import RampHold
from solvers.dynamics.params import Params
from solvers.dynamics.relax import relax
from solvers.dynamics.simulation import Simulation


def add_soak(subparsers: argparse._SubParsersAction) -> None:
    """Add ``soak`` to ``foam bench``."""
    p = subparsers.add_parser("soak", help="a long driven run: no NaN, bounded energy, conserved gas, exact resume, "
                              "flat memory")  # fmt: skip
    p.add_argument("--bubbles", type=int, default=10_000, help="bubbles of the free Voronoi disk")
    p.add_argument("--cycles", type=int, default=100, help="cycles of 32 s")
    p.add_argument("--seed", type=int, default=0, help="foam seed")
    p.add_argument("--radius-change", type=float, default=1.0,
                   help="amplitude: active bubble's radius growth, mean bubble diameters")  # fmt: skip
    p.add_argument("--energy-band", type=float, default=0.05,
                   help="largest relative change of the cycle-end line energy from the first cycle's")  # fmt: skip
    p.add_argument("--out", type=Path, default=None, help="run directory (default: a temporary one, removed)")
    p.add_argument("--no-resume-check", action="store_true", help="skip the resume from the middle cycle")
    p.add_argument("--resume-alongside", action="store_true",
                   help="run the resumed half in a second process beside the first run's second half")  # fmt: skip
    p.add_argument("--relax", choices=RELAX_METHODS, default="newton",
                   help="how the Voronoi foam is relaxed before the cycles (relax's method)")  # fmt: skip
    p.set_defaults(func=run_soak)


def rss_mb() -> float:
    """The process's resident memory now (MB; the peak where ``/proc`` is absent)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _state(mesh: fm.FoamMesh) -> dict[str, np.ndarray]:
    return {k: getattr(mesh, k).copy() for k in fm.FoamMesh.ARRAYS}


def _resumed(mid_dir: str | Path, cycles: int, progress: bool) -> tuple[dict[str, np.ndarray], int, float]:
    """Resume ``mid_dir`` for ``cycles`` cycles: its last state, its T1 count and the wall s it took."""
    t0 = time.perf_counter()
    again = Simulation.resume(mid_dir, progress=progress, vtk=False)
    again.run(cycles)
    again.close()
    return _state(again.mesh), again.evolver.t1_count, time.perf_counter() - t0


def _resume_half(mid_dir: str, cycles: int, result: str) -> None:
    """:func:`_resumed` in a process of its own, saved in ``result`` (.npz); it may run on any core, not
    only the ones its parent was bound to."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, range(os.cpu_count() or 1))
    state, t1_count, wall = _resumed(mid_dir, cycles, progress=False)
    arrays = state | {"t1_count": np.array(t1_count), "wall_s": np.array(wall)}
    np.savez(result, **arrays)  # type: ignore[arg-type]  # numpy's stubs read **arrays as allow_pickle


def soak(
    n_bubbles: int,
    n_cycles: int,
    out: Path,
    *,
    seed: int = 0,
    radius_change: float | None = 1.0,
    energy_band: float = 0.05,
    resume_check: bool = True,
    period: float = 32.0,
    progress: bool = True,
    relax_method: str = "newton",
    resume_alongside: bool = False,
    on_cycle: Callable[[dict[str, Any]], None] | None = None,
) -> dict[str, Any]:
    """Drive a relaxed free cluster of ``n_bubbles`` for ``n_cycles`` cycles in ``out`` (amplitude
    ``radius_change`` mean bubble diameters, see :class:`solvers.dynamics.drive.Drive`; None: one
    active-bubble volume; the foam relaxed by :func:`solvers.dynamics.relax.relax`'s ``relax_method``,
    ``"newton"`` or ``"continuation"``); the per-cycle
    figures (wall s and steps of the cycle, T1s and T2s so far, line energy J, largest relative
    drift of a passive bubble's gas, RSS MB), each also passed to ``on_cycle`` as it is made, and
    the checks' verdicts (``ok_*``). With ``resume_alongside`` the run resumed from the middle
    cycle runs in a second process while this one goes on (see the module docstring)."""
    if n_cycles < 2:
        raise ValueError(f"a soak needs at least 2 cycles (to resume from the middle), got {n_cycles}")
    mesh = fm.voronoi_foam(n_bubbles, seed=seed, shape="disk", boundary="free", lloyd=2)
    relax(mesh, method=relax_method)
    params = Params()
    sim = Simulation(mesh, params, RampHold(period=period, ramp_fraction=0.25), radius_change=radius_change,
                     fraction=1.0 if radius_change is None else None, out=out,
                     record_every=period / 4, vtk=False, progress=progress)  # fmt: skip
    nb = mesh.n_bubble_slots
    passive = mesh.b_halfedge[:nb] >= 0
    passive[sim.active] = False
    gas0 = mesh.gas[:nb][passive].copy()
    mid = n_cycles // 2
    mid_dir = out.with_name(out.name + "-mid")
    half_npz = out.with_name(out.name + "-resumed.npz")
    helper: list[Any] = []
    rows: list[dict[str, Any]] = []
    clock = [time.perf_counter(), 0]  # time and step count at the last cycle's end

    def line_energy(m: fm.FoamMesh) -> float:
        return float(params.tension * params.gap * m.total_film_length())

    def check(s: Simulation) -> None:
        m = s.mesh
        live_v, live_f = m.v_halfedge >= 0, m.he_origin[0::2] >= 0
        finite = bool(np.all(np.isfinite(m.xy[live_v])) and np.all(np.isfinite(m.height[live_f]))
                      and np.all(np.isfinite(m.gas[:nb][m.b_halfedge[:nb] >= 0])))  # fmt: skip
        now = time.perf_counter()
        st = s.evolver.stats
        drift = float(np.max(np.abs(m.gas[:nb][passive] / gas0 - 1.0)))
        rows.append({"cycle": s.cycles_done, "wall_s": now - clock[0], "steps": st.steps - clock[1],
                     "t1": len(s.t1_log), "t2": len(s.t2_log), "finite": finite, "line_energy_J": line_energy(m),
                     "passive_gas_drift": drift, "rss_mb": rss_mb()})  # fmt: skip
        clock[0], clock[1] = now, st.steps
        if on_cycle is not None:
            on_cycle(rows[-1])
        if s.cycles_done == mid and resume_check:
            s.writer._f.flush()  # type: ignore[union-attr]
            shutil.copytree(out, mid_dir, dirs_exist_ok=True)
            if resume_alongside:
                # spawn, not fork: the child must not inherit this process's threads and open HDF5 file
                proc = multiprocessing.get_context("spawn").Process(
                    target=_resume_half, args=(str(mid_dir), n_cycles - mid, str(half_npz))
                )
                proc.start()
                helper.append(proc)

    t0 = time.perf_counter()
    sim.run(n_cycles, on_cycle=check)
    wall = time.perf_counter() - t0
    sim.close()
    final = _state(sim.mesh)
    res: dict[str, Any] = {"bubbles": mesh.n_bubbles, "cycles": n_cycles, "relax_method": relax_method, "wall_s": wall,
                           "wall_per_cycle_s": wall / n_cycles, "steps": sim.evolver.stats.steps,
                           "t1_count": len(sim.t1_log), "t2_count": len(sim.t2_log), "per_cycle": rows}  # fmt: skip
    e = np.array([r["line_energy_J"] for r in rows])
    rss = np.array([r["rss_mb"] for r in rows])
    res["ok_finite"] = all(r["finite"] for r in rows)
    res["energy_range_rel"] = float(np.max(np.abs(e / e[0] - 1.0)))
    res["ok_energy_bounded"] = bool(np.all(np.isfinite(e)) and res["energy_range_rel"] <= energy_band)
    res["gas_drift_max"] = float(max(r["passive_gas_drift"] for r in rows))
    res["ok_gas_conserved"] = res["gas_drift_max"] <= 1e-12
    # Memory: the second half's growth against the first cycle's footprint (a leak grows with every cycle).
    res["rss_mb_first_mid_last"] = [float(rss[0]), float(rss[mid - 1]), float(rss[-1])]
    res["rss_growth_second_half_mb"] = float(rss[-1] - rss[mid - 1])
    res["ok_memory_flat"] = bool(rss[-1] - rss[mid - 1] <= max(0.05 * rss[mid - 1], 20.0))
    if resume_check:
        if helper:
            helper[0].join()
            if helper[0].exitcode != 0:
                raise RuntimeError(f"the run resumed from {mid_dir} failed (exit code {helper[0].exitcode})")
            with np.load(half_npz) as z:
                other = {k: z[k] for k in final}
                other_t1, res["resume_wall_s"] = int(z["t1_count"]), float(z["wall_s"])
        else:
            other, other_t1, res["resume_wall_s"] = _resumed(mid_dir, n_cycles - mid, progress)
        res["resume_alongside"] = bool(helper)
        diff = [k for k in final if not np.array_equal(final[k], other[k])]
        res["resume_differs_in"] = diff
        floats = [k for k in diff if final[k].dtype.kind == "f" and final[k].shape == other[k].shape]
        res["resume_max_abs_diff"] = max((float(np.nanmax(np.abs(final[k] - other[k]))) for k in floats), default=0.0)
        res["ok_resume_identical"] = not diff and other_t1 == sim.evolver.t1_count
    return res


def run_soak(args: argparse.Namespace) -> int:
    """``foam bench soak``: the per-cycle lines, the verdicts, and the last line one JSON object; 1 if a check fails."""
    tmp = None
    out = args.out
    if out is None:
        tmp = tempfile.mkdtemp(prefix="foam-soak-")
        out = Path(tmp) / "run"

    def line(r: dict[str, Any]) -> None:
        tqdm.write(f"cycle {r['cycle']:4d}: {r['wall_s']:7.1f} s, {r['steps']} steps, {r['t1']} T1s, "
                   f"E {r['line_energy_J']:.6e} J, gas drift {r['passive_gas_drift']:.1e}, "
                   f"RSS {r['rss_mb']:.0f} MB")  # fmt: skip
        sys.stdout.flush()

    try:
        res = soak(args.bubbles, args.cycles, Path(out), seed=args.seed, radius_change=args.radius_change,
                   energy_band=args.energy_band, resume_check=not args.no_resume_check,
                   relax_method=args.relax, resume_alongside=args.resume_alongside, on_cycle=line)  # fmt: skip
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    checks = {k: v for k, v in res.items() if k.startswith("ok_")}
    print("checks: " + ", ".join(f"{k[3:]} {'ok' if v else 'FAILED'}" for k, v in checks.items()))
    print(json.dumps(res))
    return 0 if all(checks.values()) else 1
