"""``foam bench cycles``: the paper's protocol (32 s ramp-hold) on a relaxed Voronoi foam.

The foam is a Voronoi disk with ``--lloyd`` Lloyd steps, or with ``--initial`` one of
:func:`solvers.dynamics.initial.initial_foam`'s kinds (``polydisperse``, ``coarsened``, ...);
the JSON line then also holds its short-film statistics (``initial_fraction`` below
``initial_lengths_diameters``, ``initial_area_cv``, ``initial_mu2``, see
:func:`solvers.dynamics.initial.short_film_fraction`).

The amplitude is one active-bubble volume (``--fraction``, default) or the paper's
displacement of the active bubble's boundary in mean bubble diameters (``--radius-change``,
see :class:`solvers.dynamics.drive.Drive`). Besides wall time and solver counters the JSON
line holds the T1 counts (``t1_count``, ``t1_reversible``, ``t1_irreversible``, and per
cycle: reversible, irreversible, inflation = phases 0-1, deflation = phases 2-3), the median
distance of the T1s from the active bubble in mean diameters, and the T2 count; per T1 its
distance (``t1_distance_diameters``) and class (``t1_is_reversible``), and per irreversible T1
its new film's shortest length at the deflated cycle ends after it
(``t1_irreversible_new_film_deflated_m``, :func:`deflated_new_films`). With
``--seeds K`` it runs seeds ``seed .. seed + K - 1`` and adds their per-seed figures and pooled
ratios (``seeds``).

The T1 threshold is ``--t1-length`` (m) or the Plateau borders' size at ``--liquid-fraction``
(:func:`solvers.dynamics.params.wet_t1_length`); the foam is built and relaxed with the run's
T1 lengths. ``--area-cv`` is the hand-made foam's spread of bubble areas.

The Voronoi foam is relaxed (untimed) by Newton's method (``--relax newton``, default) or by
the continuation (``--relax continuation``: the foams of the 10^3-bubble seed studies in
``docs/active_t1_study.rst``, which were made with it; the two reach different equilibria of
the same foam, differing in their T1s). ``relax_method`` in the JSON line says which
(``initial_foam`` for ``--initial``, whose kinds relax themselves).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from typing import Any

import numpy as np

import foammesh as fm
from foammesh.t1pairs import reversible_mask
from solvers.dynamics.drive import RampHold
from solvers.dynamics.initial import KINDS, initial_foam, short_film_fraction
from solvers.dynamics.params import LINEAR_SOLVERS, Params, wet_t1_length
from solvers.dynamics.relax import relax
from solvers.dynamics.simulation import Simulation, passive_volume_change

#: ``--relax``: :func:`solvers.dynamics.relax.relax`'s methods for the Voronoi foam before the cycles.
RELAX_METHODS = ("newton", "continuation")


def add_cycles(subparsers: argparse._SubParsersAction) -> None:
    """Add ``cycles`` to ``foam bench``."""
    p = subparsers.add_parser("cycles", help="overdamped cycles of the paper's protocol: wall time, steps, T1s")
    p.add_argument("--bubbles", type=int, default=1000, help="bubbles of the Voronoi disk")
    p.add_argument("--cycles", type=int, default=10, help="cycles of 32 s")
    amp = p.add_mutually_exclusive_group()
    amp.add_argument("--fraction", type=float, default=None,
                     help="amplitude as a fraction of the active bubble's volume (default 1)")  # fmt: skip
    amp.add_argument("--radius-change", type=float, default=None,
                     help="amplitude: growth of the active bubble's radius, in mean bubble diameters")  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="foam seed")
    p.add_argument("--seeds", type=int, default=1, help="run this many seeds from --seed and pool the T1 figures")
    p.add_argument("--period", type=float, default=32.0, help="cycle period (s); ramps take a quarter each")
    p.add_argument("--boundary", choices=("free", "pinned"), default="free",
                   help="a free cluster in atmosphere or a pinned container")  # fmt: skip
    p.add_argument("--lloyd", type=int, default=2, help="Lloyd steps of the Voronoi seeds (fewer: more disorder)")
    p.add_argument("--initial", choices=KINDS, default=None,
                   help="initial foam (solvers.dynamics.initial.initial_foam; overrides --lloyd): lloyd, voronoi, "
                        "polydisperse (log-normal areas, CV 0.8) or coarsened (aged by gas diffusion)")  # fmt: skip
    p.add_argument("--area-cv", type=float, default=0.8,
                   help="--initial polydisperse: coefficient of variation of the log-normal bubble areas")  # fmt: skip
    wet = p.add_mutually_exclusive_group()
    wet.add_argument("--t1-length", type=float, default=None, help="T1 threshold chord (m), default Params'")
    wet.add_argument("--liquid-fraction", type=float, default=None,
                     help="T1 threshold as the Plateau borders' size at this liquid fraction of 5 mm bubbles "
                          "(solvers.dynamics.params.wet_t1_length); the new film 3 times it unless given")  # fmt: skip
    p.add_argument("--t1-new-length", type=float, default=None, help="new film's chord after a T1 (m)")
    p.add_argument("--linear-solver", choices=LINEAR_SOLVERS, default="auto",
                   help="the implicit steps' linear solve (Params.linear_solver)")  # fmt: skip
    p.add_argument("--relax", choices=RELAX_METHODS, default="newton",
                   help="how the Voronoi foam is relaxed before the (timed) cycles: Newton's method (fast) or the "
                        "continuation (the seed studies' foams; 20x slower at 10^4 bubbles)")  # fmt: skip
    p.set_defaults(func=run_cycles)


def reversible_t1s(sim: Simulation) -> np.ndarray:
    """Boolean mask over ``sim.t1_log``: the T1s undone later (:func:`foammesh.t1pairs.reversible_mask`)."""
    log = sim.t1_log
    t1 = {"time": [r.time for r in log], "cycle": [r.cycle for r in log],
          "lost": [r.event.lost for r in log], "gained": [r.event.gained for r in log]}  # fmt: skip
    return np.asarray(reversible_mask(t1)[0], dtype=bool).reshape(len(log))


def t1_figures(sim: Simulation, n_cycles: int, center: np.ndarray, diameter: float) -> dict[str, Any]:
    """T1 counts of a finished run: total, reversible, irreversible, per cycle (also by half
    cycle), and the median distance (mean diameters ``diameter``, m) from ``center`` (m), the
    active bubble's starting centroid."""
    log = sim.t1_log
    rev = reversible_t1s(sim)
    cyc = np.array([r.cycle for r in log], dtype=np.int64)
    infl = np.array([r.phase in (0, 1) for r in log], dtype=bool)

    def per(mask: np.ndarray) -> list[int]:
        return [int(np.sum(mask & (cyc == c))) for c in range(n_cycles)]

    pos = np.array([r.event.position for r in log], dtype=float).reshape(-1, 2)
    dist = np.hypot(*(pos - center).T) / diameter
    return {
        "t1_count": len(log),
        "t1_reversible": int(rev.sum()),
        "t1_irreversible": int((~rev).sum()),
        "t1_per_cycle": per(np.ones(len(log), dtype=bool)),
        "t1_reversible_per_cycle": per(rev),
        "t1_irreversible_per_cycle": per(~rev),
        "t1_inflation_per_cycle": per(infl),
        "t1_deflation_per_cycle": per(~infl),
        "t1_median_distance_diameters": float(np.median(dist)) if len(dist) else None,
        "t1_distance_diameters": [round(float(x), 4) for x in dist],
        "t1_is_reversible": [bool(x) for x in rev],
        "t1_inflation_over_deflation": float(infl.sum() / (~infl).sum()) if (~infl).any() else None,
        "t2_count": len(sim.t2_log),
    }


def deflated_new_films(sim: Simulation, traj: Any, irreversible: np.ndarray) -> list[float | None]:
    """For each irreversible T1 of ``sim.t1_log`` (mask ``irreversible``), the shortest length (m) of
    the film between its two gained faces at the ends of the cycles after it (the relaxed, deflated
    state; ``traj`` frames at whole periods), None if they are not neighbours at any. A reverse T1
    needs that film shortened below ``t1_length``: this is how far the deflation left it from one."""
    period = sim.period
    ends = [k for k in range(traj.n_frames) if abs(traj.time[k] / period - round(traj.time[k] / period)) < 1e-9]
    frames = []
    for k in ends:
        fb, fl = traj.films(k)
        films = {(int(min(a, b)), int(max(a, b))): float(x) for (a, b), x in zip(fb, fl, strict=True)}
        frames.append((traj.time[k], films))
    nb = sim.mesh.n_bubble_slots
    out: list[float | None] = []
    for r, irr in zip(sim.t1_log, irreversible, strict=True):
        if not irr:
            continue
        a, b = (-1 if f >= nb else int(f) for f in r.event.gained)
        key = (min(a, b), max(a, b))
        seen = [films[key] for t, films in frames if t > r.time and key in films]
        out.append(min(seen) if seen else None)
    return out


def one_run(args: argparse.Namespace, seed: int) -> dict[str, Any]:
    """Relax one foam (untimed), drive it for ``args.cycles`` cycles (timed); the figures as a dict."""
    params = Params()
    if args.t1_length is not None:
        params.t1_length = args.t1_length
    if args.liquid_fraction is not None:
        params.t1_length = wet_t1_length(args.liquid_fraction, 5e-3, params.gap)
        params.t1_new_length = 3 * params.t1_length
    if args.t1_new_length is not None:
        params.t1_new_length = args.t1_new_length
    params.linear_solver = args.linear_solver
    params.validate()
    # The foam is relaxed with the run's T1 lengths: a threshold raised only for the cycles would flip
    # at its first step every film between the two thresholds (a relaxation, not the drive's T1s).
    t0 = time.perf_counter()
    relax_t1: int | None
    if args.initial is None:
        mesh = fm.voronoi_foam(args.bubbles, seed=seed, shape="disk", boundary=args.boundary, lloyd=args.lloyd)
        relax_t1 = relax(mesh, params, method=args.relax).t1_count
    else:
        mesh = initial_foam(args.bubbles, args.initial, seed=seed, boundary=args.boundary, area_cv=args.area_cv,
                            params=params)  # fmt: skip
        relax_t1 = None
    relax_s = time.perf_counter() - t0
    rc = args.radius_change
    frac = None if rc is not None else (args.fraction or 1.0)
    amp = {"radius_change": rc} if rc is not None else {"fraction": frac}
    sim = Simulation(mesh, params, RampHold(period=args.period, ramp_fraction=0.25), record_every=args.period / 8,
                     progress=True, fraction=frac, radius_change=rc)  # fmt: skip
    gas0 = mesh.gas.copy()
    mesh0 = mesh.copy()
    center = mesh.bubble_centroids()[sim.active[0]].copy()
    t0, c0 = time.perf_counter(), time.process_time()
    traj = sim.run(args.cycles)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    st = sim.evolver.stats
    t1 = t1_figures(sim, args.cycles, center, sim.drive.diameter)
    margins = deflated_new_films(sim, traj, ~np.array(t1["t1_is_reversible"], dtype=bool))
    passive = np.ones(gas0.size, dtype=bool)
    passive[sim.active] = False
    out = {
        "bubbles": mesh.n_bubbles,
        "cycles": args.cycles,
        "seed": seed,
        "boundary": args.boundary,
        "amplitude": amp,
        "active_dV_m3": float(sim.drive.dv[0]),
        "wall_s": wall,
        "cpu_s": cpu,
        "load_1min": os.getloadavg()[0],
        "linear_solver": args.linear_solver,
        "steps": st.steps,
        "rate_evals": st.rate_evals,
        "restarts": st.restarts,
        "jacobians": st.jacobians,
        "factorisations": st.factorisations,
        "factorisation_causes": dict(st.lu_causes),
        "rejected_steps": st.rejected,
        "fallbacks": st.fallbacks,
        "contact_t1s": st.contact_t1s,
        "zips": st.zips,
        "crossings_left": st.crossings_left,
        "solves": st.solves,
        "gmres_iterations": st.gmres_iterations,
        **t1,
        "t1_irreversible_new_film_deflated_m": margins,
        "t1_irreversible_new_film_deflated_median_over_t1_length": (
            float(np.median([m for m in margins if m is not None]) / params.t1_length)
            if any(m is not None for m in margins)
            else None
        ),
        "passive_gas_drift": float(np.max(np.abs(mesh.gas[passive] - gas0[passive]))),
        "passive_dV_over_V": passive_volume_change(traj, sim.active),
        "rtol": params.rtol,
        "atol_m": params.atol,
        "t1_length_m": params.t1_length,
        "t1_new_length_m": params.t1_new_length,
        "liquid_fraction": args.liquid_fraction,
        "relax_s": relax_s,
        "relax_t1": relax_t1,
        "relax_method": args.relax if args.initial is None else "initial_foam",
        "initial": args.initial or f"voronoi, {args.lloyd} Lloyd steps",
        "area_cv_target": args.area_cv if args.initial == "polydisperse" else None,
        **{f"initial_{k}": v for k, v in short_film_fraction(mesh0).items()},
    }
    print(f"{args.cycles} cycles on {mesh.n_bubbles} bubbles (seed {seed}): {wall:.1f} s wall, {st.steps} BDF steps "
          f"(rtol {params.rtol:g}, atol {params.atol:g} m), {out['t1_count']} T1s "
          f"({out['t1_reversible']} reversible), {out['t2_count']} T2s")  # fmt: skip
    return out


def pooled(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """Figures over seeds: per seed, the irreversible T1s of the last three cycles over those of
    the first, the reversible T1s of the last three cycles; pooled median distance and the
    inflation / deflation ratio."""
    late = [sum(r["t1_irreversible_per_cycle"][-3:]) / 3 for r in runs]
    first = [r["t1_irreversible_per_cycle"][0] for r in runs]
    infl = sum(sum(r["t1_inflation_per_cycle"]) for r in runs)
    defl = sum(sum(r["t1_deflation_per_cycle"]) for r in runs)
    med = [r["t1_median_distance_diameters"] for r in runs if r["t1_median_distance_diameters"] is not None]
    return {
        "n": len(runs),
        "irreversible_first_cycle": first,
        "irreversible_last3_mean_per_cycle": late,
        "late_over_first": [a / b if b else None for a, b in zip(late, first, strict=True)],
        "reversible_last3": [sum(r["t1_reversible_per_cycle"][-3:]) for r in runs],
        "median_distance_diameters_per_seed": med,
        "median_distance_diameters": float(np.median(med)) if med else None,
        "inflation_over_deflation": infl / defl if defl else None,
        "wall_s": [r["wall_s"] for r in runs],
    }


def run_cycles(args: argparse.Namespace) -> int:
    """Relax a foam (untimed), then time the cycles; the last line printed is one JSON object."""
    if args.bubbles < 10 or args.cycles < 1 or args.seeds < 1 or not args.period > 0:
        raise SystemExit(f"foam bench cycles: need --bubbles >= 10, --cycles >= 1, --seeds >= 1, --period > 0; got "
                         f"{args.bubbles}, {args.cycles}, {args.seeds}, {args.period}")  # fmt: skip
    runs = []
    for k in range(args.seeds):
        runs.append(one_run(args, args.seed + k))
        if args.seeds > 1:
            print(json.dumps(runs[-1]), flush=True)  # each seed's figures as they come; the pooled line last
    out = dict(runs[0])
    if args.seeds > 1:
        out["seeds"] = pooled(runs)
        out["runs"] = runs
    print(json.dumps(out))
    return 0
