"""``foam bench coarsen``: a Voronoi foam coarsened quasi-statically until a tenth of its bubbles remain.

The default foam is a free raft closed to the gas (``open_outside=False``): its total gas is
conserved and every bubble can vanish (edge ones by boundary T1s), the closest this code
comes to the periodic foams of the scaling-state literature (``--air`` lets it lose gas to
the atmosphere; ``--boundary pinned`` keeps a wall whose bubbles cannot vanish).

JSON keys: ``wall_s`` (the coarsening, after the first relaxation), ``t2_count``,
``bubbles_left``, ``mu2`` (side-number variance of the bubbles with no film on the
outside, at the end), ``von_neumann_rel_error`` (the largest ``|dA/dt - kappa (n - 6)| / kappa``
over the interior bubbles of the relaxed start, measured over one short gas step), and the
scaling-state figures: ``growth_over_kappa`` (slope of the mean area over the last half of
the run, in units of kappa), ``growth_r2`` (its linearity; both null, with the reason in
``growth_note``, when fewer than 3 frames fall in that half), ``mu2_series`` (per frame),
``steps``, ``step_fraction``, ``cpu_s`` (the coarsening's CPU time, all threads), ``cpu_per_step_s``,
``relax_s`` and ``relax_cpu_s`` (the first relaxation's wall and CPU seconds), ``gas_drift``,
``unconverged`` (step relaxations stopped at their iteration cap), ``stopped`` (``"max_wall"``
after ``--max-wall`` seconds, ``"interrupted"`` by Ctrl-C or SIGTERM, after the step at hand; a second
one stops at once: the figures are then those of the run so far) and ``progress`` (per recorded frame:
bubbles, steps, wall and CPU seconds since the coarsening began). ``--out DIR`` keeps the run for
``foam analyze DIR``.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import time
from typing import Any

import numpy as np

import foammesh as fm
from solvers.dynamics.coarsen import coarsen
from solvers.dynamics.params import Params
from solvers.dynamics.permeation import interior_bubbles, von_neumann_rate
from solvers.dynamics.relax import relax


def add_coarsen(subparsers: argparse._SubParsersAction) -> None:
    """Add ``coarsen`` to ``foam bench``."""
    p = subparsers.add_parser("coarsen", help="quasi-static coarsening to a tenth of the bubbles: wall time, mu2")
    p.add_argument("--bubbles", type=int, default=10_000, help="bubbles of the Voronoi foam at the start")
    p.add_argument("--left", type=float, default=0.1, help="stop when this fraction of the bubbles is left")
    p.add_argument("--boundary", choices=("free", "pinned"), default="free",
                   help="a free raft (any bubble can vanish) or a pinned container (wall bubbles cannot)")  # fmt: skip
    p.add_argument("--air", action="store_true",
                   help="let a free raft lose gas to the air (it evaporates in a few <A>/kappa)")  # fmt: skip
    p.add_argument("--lloyd", type=int, default=0, help="Lloyd steps of the Voronoi seeds (0: Poisson-Voronoi)")
    p.add_argument("--seed", type=int, default=0, help="foam seed")
    p.add_argument("--step-fraction", type=float, default=0.01, help="gas step in units of <A> / kappa")
    p.add_argument("--permeability", type=float, default=1e-3, help="film permeability (m/s)")
    p.add_argument("--relax-method", default=None, help="relax's method (default: relax's own)")
    p.add_argument("--no-predictor", action="store_true", help="relax from the gas step's geometry (the old path)")
    p.add_argument("--out", default=None, help="keep the run here (trajectory.h5, foam.pvd) for foam analyze")
    p.add_argument("--max-wall", type=float, default=None,
                   help="stop the coarsening after this many wall seconds and report the run so far")  # fmt: skip
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run_coarsen_bench)


def von_neumann_error(mesh: fm.FoamMesh, params: Params, relax_method: str | None) -> float:
    """Largest ``|dA/dt / kappa - (n - 6)|`` over the interior bubbles of a relaxed ``mesh`` (a copy is stepped)."""
    m = mesh.copy()
    kappa = von_neumann_rate(params)
    d = 0.002 * float(np.nanmean(m.bubble_areas())) / kappa
    tr = coarsen(m, params, d, record_every=d, progress=False, relax_method=relax_method)
    rate = (tr.bubble_area[-1] - tr.bubble_area[0]) / (tr.time[-1] - tr.time[0])
    sides = mesh.bubble_sides()
    same = interior_bubbles(mesh) & (m.bubble_sides() == sides) & np.isfinite(rate)
    return float(np.max(np.abs(rate[same] / kappa - (sides[same] - 6))))


def interior_mu2(mesh: fm.FoamMesh) -> float:
    """Side-number variance of the live bubbles with no film on the outside."""
    nb = mesh.n_bubble_slots
    he = np.flatnonzero(mesh.he_origin >= 0)
    edge = np.zeros(nb, dtype=bool)
    edge[mesh.he_bubble[he][(mesh.he_bubble[he] < nb) & (mesh.he_bubble[he ^ 1] >= nb)]] = True
    s = mesh.bubble_sides()[(mesh.b_halfedge[:nb] >= 0) & ~edge]
    return float(np.mean((s - s.mean()) ** 2))


def run_coarsen_bench(args: argparse.Namespace) -> int:
    """Coarsen to ``--left`` of the bubbles; print the figures, the last line one JSON object."""
    flag = _StopFlag()  # Ctrl-C or SIGTERM: the run ends after its step at hand and still reports its figures
    previous = {sig: signal.signal(sig, flag) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        return _bench(args, flag)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _bench(args: argparse.Namespace, flag: _StopFlag) -> int:
    mesh = fm.voronoi_foam(args.bubbles, seed=args.seed, boundary=args.boundary, shape="disk", lloyd=args.lloyd)
    params = Params(permeability=args.permeability)
    kw = {} if args.relax_method is None else {"method": args.relax_method}
    t0, c0 = time.perf_counter(), time.process_time()
    relax(mesh, params, **kw)
    relax_s, relax_cpu = time.perf_counter() - t0, time.process_time() - c0
    vn = von_neumann_error(mesh, params, args.relax_method)
    n0 = mesh.n_bubbles
    kappa = von_neumann_rate(params)
    a0 = float(np.nanmean(mesh.bubble_areas()))
    mu2_0 = interior_mu2(mesh)
    t0, c0 = time.perf_counter(), time.process_time()
    traj = coarsen(mesh, params, 1e3 * a0 / kappa, record_every=0.1 * a0 / kappa, out=args.out,
                   vtk=args.out is not None, progress=not args.no_progress, step_fraction=args.step_fraction,
                   relax_method=args.relax_method, stop_bubbles=int(np.ceil(args.left * n0)),
                   open_outside=bool(args.air), predictor=not args.no_predictor, max_wall=args.max_wall,
                   should_stop=flag.__bool__)  # fmt: skip
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    s = traj.meta["coarsen"]
    mean_area = np.array([np.nanmean(a) for a in traj.bubble_area])
    late = traj.time >= 0.5 * traj.time[-1]
    growth: float | None = None  # JSON null (not NaN, which is no JSON) when it cannot be fitted
    r2: float | None = None
    note = f"fewer than 3 recorded frames in the last half of the run ({int(late.sum())})"
    if late.sum() >= 3:
        growth = float(np.polyfit(traj.time[late], mean_area[late], 1)[0] / kappa)
        r2 = float(np.corrcoef(traj.time[late], mean_area[late])[0, 1] ** 2)
        note = ""
    out = {
        "bubbles": n0, "boundary": args.boundary, "air": bool(args.air), "load": os.getloadavg()[0],
        "wall_s": wall, "cpu_s": cpu, "cpu_per_step_s": cpu / max(s["steps"], 1), "relax_s": relax_s,
        "relax_cpu_s": relax_cpu,
        "steps": s["steps"],
        "t2_count": s["t2_count"], "t1_count": s["t1_count"], "bubbles_left": mesh.n_bubbles,
        "mu2_start": mu2_0, "mu2": interior_mu2(mesh), "von_neumann_rel_error": vn,
        "growth_over_kappa": growth, "growth_r2": r2, "growth_note": note, "time_s": float(traj.time[-1]),
        "time_over_a0_kappa": float(traj.time[-1] * kappa / a0), "gas_drift": s["gas_drift"],
        "failed_relaxations": s["failed_relaxations"], "frozen": s["frozen"], "refused": s["refused"],
        "unconverged": s["unconverged"], "step_fraction": args.step_fraction, "stopped": s["stopped"],
        "progress": {k: [round(x, 2) for x in v] for k, v in s["progress"].items()},
        "mu2_series": [round(interior_mu2_frame(traj, k), 4) for k in range(traj.n_frames)],
    }  # fmt: skip
    print(f"{n0} -> {mesh.n_bubbles} bubbles in {wall:.1f} s ({s['steps']} steps, {s['t2_count']} T2s); "
          f"mu2 {mu2_0:.3f} -> {out['mu2']:.3f}; d<A>/dt = "
          + (f"{growth:.3f} kappa (r2 {r2:.3f}); " if growth is not None and r2 is not None else f"- ({note}); ")
          + f"von Neumann error {vn:.2e} kappa")  # fmt: skip
    print(json.dumps(_nulls(out), allow_nan=False))
    return 0


def _nulls(x: Any) -> Any:
    """``x`` with every NaN or infinite float (in dicts and lists) as None: JSON has no NaN."""
    if isinstance(x, dict):
        return {k: _nulls(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_nulls(v) for v in x]
    return None if isinstance(x, float) and not np.isfinite(x) else x


class _StopFlag:
    """A signal handler that asks the run to stop after the step at hand (a second signal stops it at once)."""

    def __init__(self) -> None:
        self.raised = False

    def __call__(self, signum: int, frame: Any) -> None:
        if self.raised:
            raise KeyboardInterrupt
        self.raised = True

    def __bool__(self) -> bool:
        return self.raised


def interior_mu2_frame(traj: fm.Trajectory, k: int) -> float:
    """mu2 of frame ``k`` of a trajectory, over the bubbles with no film on the outside."""
    fb, _ = traj.films(k)
    nb = traj.bubble_ids.size
    sides = np.bincount(fb[fb >= 0], minlength=nb)
    edge = np.zeros(nb, dtype=bool)
    edge[fb[:, 0][fb[:, 1] < 0]] = True
    edge[fb[:, 1][fb[:, 0] < 0]] = True
    s = sides[(sides > 0) & ~edge]
    return float(np.mean((s - s.mean()) ** 2)) if s.size else float("nan")
